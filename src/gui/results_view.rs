//! Replays: a results folder's episodes in a sortable table (policy, case, outcome, time, Mean
//! Empowerment, discomfort, empowerment cost), the episodes whose humans lost most per policy,
//! and any row opened in the live view, re-simulated ([`crate::live::replay`]).

use bevy_egui::egui;

use super::{ResultsColumn, UiState};
use crate::live::replay::ReplayRow;
use crate::live::{LiveCommand, Replays};

fn value(r: &ReplayRow, c: ResultsColumn) -> f64 {
    match c {
        // The built-ins in menu order, ONNX policies after them.
        ResultsColumn::Policy => {
            let all = crate::policy::registry::kinds();
            all.iter().position(|&p| p == r.policy).unwrap_or(all.len()) as f64
        }
        ResultsColumn::Case => r.case as f64,
        // Best first: success, then timeout, then collision.
        ResultsColumn::Outcome => match r.outcome.as_str() {
            "success" => 0.0,
            "timeout" => 1.0,
            _ => 2.0,
        },
        ResultsColumn::Time => r.time_s(),
        ResultsColumn::MeanEmpowerment => r.mean_empowerment_value(),
        ResultsColumn::Discomfort => r.discomfort_rate,
        ResultsColumn::Cost => r.empowerment_cost.unwrap_or(f64::NAN),
    }
}

/// The results section of the controls.
pub fn controls(ui: &mut egui::Ui, replays: &Replays, ui_state: &mut UiState, models_dir: &std::path::Path) {
    egui::CollapsingHeader::new(egui::RichText::new("Results: replay an episode").strong())
        .default_open(replays.folder.is_some())
        .show(ui, |ui| {
            if ui
                .button("the paper's experiment: worst episodes")
                .on_hover_text("per policy and setting, the episodes whose humans lost most to the robot")
                .clicked()
            {
                ui_state.pending.push(LiveCommand::OpenPaperEpisodes);
            }
            #[cfg(target_arch = "wasm32")]
            let _ = models_dir;
            #[cfg(not(target_arch = "wasm32"))]
            ui.horizontal(|ui| {
                ui.add(egui::TextEdit::singleline(&mut ui_state.results.dir).desired_width(150.0))
                    .on_hover_text("an `eval --out` or `experiment --out` folder");
                if ui.button("open results").clicked() {
                    ui_state.pending.push(LiveCommand::OpenResults {
                        dir: ui_state.results.dir.clone().into(),
                        models_dir: models_dir.to_path_buf(),
                    });
                }
            });
            let Some(folder) = &replays.folder else {
                ui.label("no results folder open");
                return;
            };
            ui.label(format!("{}: {} episodes", folder.dir.display(), folder.rows.len()));
            // The episodes whose humans lost most, per policy and setting.
            ui.label(egui::RichText::new("Where the humans lost most").strong());
            let mut groups: Vec<(crate::config::RobotPolicyKind, bool)> = Vec::new();
            for r in &folder.rows {
                if !groups.contains(&(r.policy, r.visible)) {
                    groups.push((r.policy, r.visible));
                }
            }
            for (policy, visible) in groups {
                let (i, r) = folder
                    .rows
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| r.policy == policy && r.visible == visible)
                    .max_by(|a, b| {
                        // The largest cost where the folder has it, else the lowest Mean Empowerment.
                        let key = |r: &ReplayRow| r.empowerment_cost.unwrap_or(-r.mean_empowerment_value());
                        key(a.1).total_cmp(&key(b.1)).then(b.1.case.cmp(&a.1.case))
                    })
                    .expect("a group has rows");
                let what = match r.empowerment_cost {
                    Some(c) => format!("cost {c:+.3} nats"),
                    None => format!("Mean Empowerment {:.3}", r.mean_empowerment_value()),
                };
                let setting = if visible { "visible" } else { "invisible" };
                if ui.link(format!("{} ({setting}) case {}: {what}", policy.name(), r.case)).clicked() {
                    ui_state.pending.push(LiveCommand::Replay(i));
                }
            }
            ui.label(egui::RichText::new("Every episode (click a heading to sort, a row to open)").strong());
            let (column, ascending) = ui_state.results.sort;
            let mut order: Vec<usize> = (0..folder.rows.len()).collect();
            order.sort_by(|&a, &b| {
                let (x, y) = (value(&folder.rows[a], column), value(&folder.rows[b], column));
                let o = x.total_cmp(&y).then(a.cmp(&b));
                if ascending { o } else { o.reverse() }
            });
            let headings = [
                (ResultsColumn::Policy, "policy"),
                (ResultsColumn::Case, "case"),
                (ResultsColumn::Outcome, "outcome"),
                (ResultsColumn::Time, "time"),
                (ResultsColumn::MeanEmpowerment, "Mean E."),
                (ResultsColumn::Discomfort, "discomf."),
                (ResultsColumn::Cost, "cost"),
            ];
            egui::Grid::new("results-head").num_columns(headings.len()).show(ui, |ui| {
                for (c, name) in headings {
                    let arrow = if c == column { if ascending { " ^" } else { " v" } } else { "" };
                    if ui.button(format!("{name}{arrow}")).clicked() {
                        ui_state.results.sort = (c, if c == column { !ascending } else { true });
                    }
                }
            });
            let row_height = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
            egui::ScrollArea::vertical().id_salt("results").max_height(220.0).show_rows(
                ui,
                row_height,
                order.len(),
                |ui, range| {
                    egui::Grid::new("results").num_columns(headings.len()).striped(true).show(ui, |ui| {
                        for &i in &order[range] {
                            let r = &folder.rows[i];
                            let open = replays.open == Some(i);
                            let setting = if r.visible { "+v" } else { "" };
                            if ui.selectable_label(open, format!("{}{setting}", r.policy.name())).clicked() {
                                ui_state.pending.push(LiveCommand::Replay(i));
                            }
                            ui.label(r.case.to_string());
                            ui.label(&r.outcome);
                            ui.label(format!("{:.2}", r.time_s()));
                            ui.label(format!("{:.3}", r.mean_empowerment_value()));
                            ui.label(format!("{:.3}", r.discomfort_rate));
                            ui.label(
                                r.empowerment_cost.map(|c| format!("{c:+.3}")).unwrap_or_else(|| "-".into()),
                            );
                            ui.end_row();
                        }
                    });
                },
            );
        });
}
