//! The egui layout, drawn by one system so the panels share one viewport: controls and metrics
//! on the left, plots at the bottom, the teaching view on the right (when a human is selected);
//! the scene gets what is left ([`super::scene_view::SceneViewport`]). Narrower windows
//! ([`PanelPlan`]) get a top bar of toggles and one side panel at a time.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

use super::UiState;
use super::palette;
use super::scene_view::SceneViewport;
use super::teaching::TeachingData;
use crate::live::view::{BAR_HEIGHT, PanelPlan, SceneView, Side};
use crate::live::{
    LiveCommand, LiveModels, LiveSeries, LiveSettings, MAX_LIVE_HUMANS, Playback, SPEED_RANGE,
};
use crate::scenario::ScenarioKind;
use crate::sim::{Episode, SimClock, SimConfig};

pub struct PanelsPlugin;

/// The panels' systems: what draws over the scene runs after them.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Layout;

impl Plugin for PanelsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(EguiPrimaryContextPass, (fonts_system, layout_system).chain().in_set(Layout));
    }
}

/// One font for all text (`store::page::font`).
fn fonts_system(mut contexts: EguiContexts, mut done: Local<bool>) -> Result {
    if *done {
        return Ok(());
    }
    let mut fonts = egui::FontDefinitions::empty();
    let name = "Ubuntu-Light".to_string();
    let bytes = crate::store::page::font().map_err(|e| format!("no font, so no text: {e}"))?;
    let data = egui::FontData::from_static(bytes);
    fonts.font_data.insert(name.clone(), std::sync::Arc::new(data));
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts.families.insert(family, vec![name.clone()]);
    }
    contexts.ctx_mut()?.set_fonts(fonts);
    *done = true;
    Ok(())
}

/// What the panels read of the session.
#[derive(bevy::ecs::system::SystemParam)]
pub struct Session<'w> {
    settings: Res<'w, LiveSettings>,
    models: Res<'w, LiveModels>,
    playback: ResMut<'w, Playback>,
    series: Res<'w, LiveSeries>,
    episode: Res<'w, Episode>,
    clock: Res<'w, SimClock>,
    sim: Res<'w, SimConfig>,
    compare: ResMut<'w, crate::live::compare::CompareMode>,
    replays: Res<'w, crate::live::Replays>,
    lesson: Res<'w, crate::live::OpenLesson>,
    timeline: Res<'w, crate::live::LiveTimeline>,
    links: ResMut<'w, super::share::LinkState>,
}

fn layout_system(
    mut contexts: EguiContexts,
    mut session: Session,
    mut ui_state: ResMut<UiState>,
    mut viewport: ResMut<SceneViewport>,
    mut view: ResMut<SceneView>,
    teaching: TeachingData,
    mut case: Local<u32>,
) -> Result {
    let ctx = contexts.ctx_mut()?.clone();
    let screen = ctx.viewport_rect();
    let mut root = egui::Ui::new(
        ctx.clone(),
        "layout".into(),
        egui::UiBuilder::new().layer_id(egui::LayerId::background()).max_rect(screen),
    );
    let plan =
        PanelPlan::of(screen.width(), screen.height(), ui_state.drawers, ui_state.selected_human.is_some());
    if plan.bar {
        egui::Panel::top("bar").exact_size(BAR_HEIGHT).show(&mut root, |ui| {
            ui.horizontal_centered(|ui| bar(ui, &mut ui_state, &plan, &mut view));
        });
    }
    if let Some(width) = plan.controls {
        let panel = egui::Panel::left("controls").default_size(width);
        // A drawer on a narrow screen has its planned width; side by side, the user may resize.
        let panel = if plan.bar { panel.exact_size(width) } else { panel.resizable(true) };
        panel.show(&mut root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                // Compare mode's controls come first while it is open (it is what the scene shows).
                if session.compare.0.is_some() {
                    let measure = session.settings.measure;
                    super::compare_view::controls(
                        ui,
                        session.compare.0.as_mut(),
                        &mut ui_state,
                        &[],
                        measure,
                    );
                    ui.separator();
                }
                controls(ui, &mut session, &mut ui_state, &mut view, &mut case);
                ui.separator();
                let (edited, seed) = (session.settings.scene.is_some(), session.settings.seed);
                let Session { links, playback, .. } = &mut session;
                super::share::controls(ui, &mut ui_state, links, playback, edited, seed);
                ui.separator();
                if session.compare.0.is_none() {
                    let onnx = session.models.onnx_policies();
                    super::compare_view::controls(ui, None, &mut ui_state, &onnx, session.settings.measure);
                    ui.separator();
                }
                let models_dir = ui_state.models_dir.clone();
                super::results_view::controls(ui, &session.replays, &mut ui_state, &models_dir);
            });
        });
    }
    if let Some(height) = plan.plots {
        // At least a quarter of the window, and a split the user can drag higher.
        let panel =
            egui::Panel::bottom("plots").default_size(height).min_size((0.25 * screen.height()).min(height));
        let panel = if plan.bar { panel.exact_size(height) } else { panel.resizable(true) };
        panel.show(&mut root, |ui| match &session.compare.0 {
            Some(compare) => {
                ui_state.hovered_in_plot = super::compare_view::plot(
                    ui,
                    compare,
                    ui_state.selected_human,
                    ui_state.hovered(),
                    session.settings.measure,
                );
            }
            None => {
                ui_state.hovered_in_plot = super::plots::draw(
                    ui,
                    &session.series,
                    session.settings.measure,
                    session.sim.config.env.time_step,
                    ui_state.selected_human,
                    ui_state.hovered(),
                    session.timeline.scrubbed().map(|f| f.time),
                );
            }
        });
    }
    if let (Some(width), Some(human)) = (plan.teaching, ui_state.selected_human) {
        let mut close = false;
        let panel = egui::Panel::right("teaching").default_size(width);
        let panel = if plan.bar { panel.exact_size(width) } else { panel.resizable(true) };
        panel.show(&mut root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                let comparing = session.compare.0.is_some();
                close = super::teaching::draw(ui, human, &teaching, &mut ui_state, comparing);
            });
        });
        if close {
            ui_state.selected_human = None;
            ui_state.drawers.side = Side::Auto;
        }
    }
    let area = root.available_rect_before_wrap();
    if let Some(compare) = &session.compare.0 {
        super::compare_view::panes(&mut root, area, compare, &mut ui_state, session.settings.measure);
    }
    viewport.0 = Some(area).map(|r| Rect::new(r.min.x, r.min.y, r.max.x, r.max.y));
    Ok(())
}

/// The top bar of narrower windows: toggles for the side panel and the plot, and the view's reset.
fn bar(ui: &mut egui::Ui, ui_state: &mut UiState, plan: &PanelPlan, view: &mut SceneView) {
    let drawers = &mut ui_state.drawers;
    if ui.selectable_label(plan.controls.is_some(), "Controls").clicked() {
        drawers.side = if plan.controls.is_some() { Side::Closed } else { Side::Controls };
    }
    if let Some(human) = ui_state.selected_human
        && ui.selectable_label(plan.teaching.is_some(), format!("Human {human}")).clicked()
    {
        drawers.side = if plan.teaching.is_some() { Side::Closed } else { Side::Teaching };
    }
    if ui.selectable_label(plan.plots.is_some(), "Plot").clicked() {
        drawers.plots = !drawers.plots;
    }
    if *view != SceneView::default() && ui.button("Fit scene").clicked() {
        *view = SceneView::default();
    }
}

fn controls(
    ui: &mut egui::Ui,
    s: &mut Session,
    ui_state: &mut UiState,
    view: &mut SceneView,
    case: &mut u32,
) {
    ui.heading("EmpowerNav");
    ui.label("A robot crosses a crowd; each human is coloured by their empowerment.");
    measure_selector(ui, s, ui_state);
    lesson_controls(ui, s, ui_state);
    ui.separator();

    policy_controls(ui, s, ui_state);

    ui.separator();
    scene_controls(ui, s, ui_state, case);

    ui.separator();
    playback_controls(ui, s, ui_state, view);

    ui.separator();
    episode_numbers(ui, s);

    ui.separator();
    legend(ui, s.settings.measure);
    ui.checkbox(&mut ui_state.show_indices, "human numbers (in their plot colours)");
    ui.label(
        "Click or tap a human to see its options (the teaching view). Drag to pan; wheel or pinch to zoom.",
    );
    ui.label(format!("{} humans, {} steps", s.sim.config.scenario.humans, s.clock.step));
}

fn send(ui_state: &mut UiState, c: LiveCommand) {
    ui_state.pending.push(c);
}

/// The open lesson's text, and the list of lessons.
fn lesson_controls(ui: &mut egui::Ui, s: &Session, ui_state: &mut UiState) {
    if let Some(n) = s.lesson.0
        && let Ok(lesson) = crate::live::lessons::lesson(n)
    {
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new(format!("Lesson {n}: {}", lesson.title)).strong());
            if ui.small_button("close").clicked() {
                send(ui_state, LiveCommand::CloseLesson);
            }
        });
        ui.label(lesson.text);
        ui.label(format!("(link: ?lesson={n}, or `empowernav gui --lesson {n}`)"));
    }
    ui.label(egui::RichText::new("Lessons").strong());
    for (i, lesson) in crate::live::lessons::lessons().iter().enumerate() {
        let label = format!("{}. {}", i + 1, lesson.title);
        if ui.selectable_label(s.lesson.0 == Some(i + 1), label).clicked() {
            send(ui_state, LiveCommand::Lesson(i + 1));
        }
    }
}

/// The robot's policy (each disabled one says why), the user's own ONNX policy.
fn policy_controls(ui: &mut egui::Ui, s: &Session, ui_state: &mut UiState) {
    ui.label(egui::RichText::new("Robot policy").strong());
    ui.horizontal_wrapped(|ui| {
        for policy in crate::policy::registry::kinds().into_iter().chain(s.models.onnx_policies()) {
            // A model the page fetches when chosen (the browser) is not a reason to disable.
            let fetchable = crate::live::downloads::fetchable(&s.models, policy);
            let problem = crate::live::downloads::standing_problem(&s.models, policy);
            let button = ui.add_enabled(
                problem.is_none(),
                egui::Button::selectable(s.settings.policy == policy, crate::policy::registry::label(policy)),
            );
            let button = match problem {
                Some(p) => button.on_disabled_hover_text(p),
                None if fetchable => button.on_hover_text("downloads its model, then switches"),
                None => button.on_hover_text("switches now, mid-episode"),
            };
            if button.clicked() && s.settings.policy != policy {
                send(ui_state, LiveCommand::SetPolicy(policy));
            }
        }
    });
    for policy in crate::policy::registry::kinds() {
        if let Some(p) = crate::live::downloads::standing_problem(&s.models, policy) {
            let label = crate::policy::registry::label(policy);
            ui.colored_label(egui::Color32::DARK_RED, format!("{label} disabled: {p}"));
        }
    }
    super::own_policy::controls(ui, ui_state);
    if let Some(p) = &s.models.empowerment_problem {
        ui.colored_label(egui::Color32::DARK_RED, p);
    }
}

/// Crowd size, scenario, visibility, seed and CrowdNav case.
fn scene_controls(ui: &mut egui::Ui, s: &Session, ui_state: &mut UiState, case: &mut u32) {
    let mut humans = s.settings.humans;
    if ui.add(egui::Slider::new(&mut humans, 0..=MAX_LIVE_HUMANS).text("humans")).changed() {
        send(ui_state, LiveCommand::SetHumans(humans));
    }
    egui::ComboBox::from_label("scenario").selected_text(s.settings.scenario.short_name()).show_ui(
        ui,
        |ui| {
            for kind in ScenarioKind::ALL {
                if ui.selectable_label(s.settings.scenario == kind, kind.short_name()).clicked()
                    && s.settings.scenario != kind
                {
                    send(ui_state, LiveCommand::SetScenario(kind));
                }
            }
        },
    );
    let mut visible = s.settings.visible;
    if ui.checkbox(&mut visible, "robot visible to humans").changed() {
        send(ui_state, LiveCommand::SetVisible(visible));
    }
    let mut seed = s.settings.seed;
    ui.horizontal(|ui| {
        ui.label("seed");
        if ui.add(egui::DragValue::new(&mut seed)).changed() {
            send(ui_state, LiveCommand::SetSeed(seed));
        }
    });
    ui.horizontal(|ui| {
        ui.label("CrowdNav test case");
        ui.add(egui::DragValue::new(case).range(0..=999));
        if ui.button("load").clicked() {
            send(ui_state, LiveCommand::CrowdNavCase(*case));
        }
    });
}

/// Play, step, speed, the timeline and the episode's worst moments; messages for the user.
fn playback_controls(ui: &mut egui::Ui, s: &mut Session, ui_state: &mut UiState, view: &mut SceneView) {
    ui.horizontal(|ui| {
        let label = if s.playback.playing { "pause" } else { "play" };
        if ui.button(label).clicked() {
            s.playback.playing = !s.playback.playing;
        }
        if ui.button("step").clicked() {
            send(ui_state, LiveCommand::Step);
        }
        if ui.button("reset").clicked() {
            send(ui_state, LiveCommand::Reset);
        }
        if ui.add_enabled(*view != SceneView::default(), egui::Button::new("fit scene")).clicked() {
            *view = SceneView::default();
        }
    });
    ui.add(
        egui::Slider::new(&mut s.playback.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
            .logarithmic(true)
            .text("x speed"),
    );
    // The timeline: every step of this episode is kept; scrubbing shows it again.
    ui.horizontal(|ui| {
        if ui.button("<").on_hover_text("one step back").clicked() {
            send(ui_state, LiveCommand::StepBack);
        }
        let last = s.timeline.frames.len().saturating_sub(1);
        let mut k = s.timeline.shown();
        let seconds = s.timeline.frames.get(k).map_or(0.0, |f| f.time);
        let slider = egui::Slider::new(&mut k, 0..=last.max(1)).text(format!("step ({seconds:.2} s)"));
        if ui.add(slider).changed() {
            send(ui_state, LiveCommand::Seek(k));
        }
        if s.timeline.cursor.is_some()
            && ui.button("now").on_hover_text("back to the simulation's step").clicked()
        {
            send(ui_state, LiveCommand::Seek(usize::MAX));
        }
    });
    // This episode's worst moments: a click goes there and opens that human's teaching view.
    let moments = s.timeline.worst_moments(5, s.settings.measure);
    if !moments.is_empty() {
        ui.label("worst moments (largest one-step drops of a human's empowerment):");
        ui.horizontal_wrapped(|ui| {
            for m in moments {
                let label = format!("t {:.2} s, human {}: -{:.2}", m.time, m.human, m.drop);
                let distance = m.distance.map(|d| format!("{d:.2} m from the robot")).unwrap_or_default();
                if ui.link(label).on_hover_text(distance).clicked() {
                    send(ui_state, LiveCommand::Seek(m.step));
                    ui_state.selected_human = Some(m.human);
                    ui_state.drawers.side = Side::Teaching;
                }
            }
        });
    }
    ui.checkbox(&mut s.playback.auto_next, "next seed when an episode ends");
    if let Some(message) = &ui_state.message {
        ui.colored_label(egui::Color32::DARK_RED, message);
    } else if let Some(done) = &ui_state.share.done {
        ui.colored_label(egui::Color32::DARK_GREEN, done);
    }
    if let Some(note) = &s.series.note {
        ui.colored_label(palette::rgb8(crate::palette::NOTICE_RGB8), note);
    }
}

/// This episode's outcome and numbers.
fn episode_numbers(ui: &mut egui::Ui, s: &Session) {
    ui.label(egui::RichText::new("This episode").strong());
    let outcome = s.episode.outcome.map(|o| o.name()).unwrap_or("running");
    let min_gap = s.episode.metrics.min_gap;
    egui::Grid::new("metrics").num_columns(2).show(ui, |ui| {
        ui.label("outcome");
        ui.label(outcome);
        ui.end_row();
        ui.label("time");
        ui.label(format!("{:.2} s", s.clock.global_time));
        ui.end_row();
        ui.label("min distance");
        ui.label(if min_gap.is_finite() { format!("{min_gap:.2} m") } else { "-".into() });
        ui.end_row();
        ui.label("Mean Empowerment (E_hat)")
            .on_hover_text("the paper's metric, on the paper's estimator, whatever measure is shown");
        ui.label(s.series.mean_empowerment.map(|m| format!("{m:.3} nats")).unwrap_or_else(|| "-".into()));
        ui.end_row();
        ui.label("discomfort events");
        ui.label(s.series.discomfort.len().to_string());
        ui.end_row();
        ui.label("scene");
        ui.label(match &s.settings.scene {
            Some(_) => format!("hand-made (edited; from seed {})", s.series.seed),
            None => format!("seed {}", s.series.seed),
        });
        ui.end_row();
    });
}

/// Which measure colours the humans and drives the plot (the stochastic estimator where its model
/// is loaded), and what it gives a lone human.
fn measure_selector(ui: &mut egui::Ui, s: &Session, ui_state: &mut UiState) {
    use crate::empowerment::{Measure, measures::Source};
    ui.label(egui::RichText::new("Measure shown").strong());
    ui.horizontal_wrapped(|ui| {
        for m in Measure::ALL {
            let missing = match m.info().source {
                Source::PaperEstimator => s.models.estimator.is_none(),
                Source::StochasticEstimator => s.models.stochastic.is_none(),
                Source::Exact(_) => false,
            };
            let button =
                ui.add_enabled(!missing, egui::Button::selectable(s.settings.measure == m, m.info().menu));
            let button = button.on_disabled_hover_text("its model is not loaded");
            if button.clicked() && s.settings.measure != m {
                ui_state.pending.push(LiveCommand::SetMeasure(m));
            }
        }
    });
    ui.label(format!("A lone human on open floor gets {}.", s.settings.measure.info().alone));
    // The same notice the CLI prints: an estimator outside the humans it was trained on.
    let estimator = match s.settings.measure.info().source {
        Source::PaperEstimator => {
            s.models.paper(s.timeline.scene.as_ref().is_some_and(|scene| !scene.obstacles.is_empty()))
        }
        Source::StochasticEstimator => s.models.stochastic.as_ref(),
        Source::Exact(_) => None,
    };
    if let Some(why) = estimator.and_then(|e| e.domain().leaves(&s.sim.config, s.settings.scene.as_ref())) {
        ui.colored_label(
            palette::rgb8(crate::palette::NOTICE_RGB8),
            format!("Outside the estimator's training domain ({why}): its E_hat extrapolates."),
        );
    }
}

/// The colour scale of the humans, with its ticks.
fn legend(ui: &mut egui::Ui, measure: crate::empowerment::Measure) {
    ui.label(egui::RichText::new(format!("{} (nats)", measure.info().menu)).strong());
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width().min(240.0), 16.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let n = 48;
    for k in 0..n {
        let t0 = k as f32 / n as f32;
        let x0 = rect.left() + rect.width() * t0;
        let x1 = rect.left() + rect.width() * (k + 1) as f32 / n as f32;
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1 + 0.5, rect.bottom())),
            0.0,
            palette::egui_colour(palette::scale(t0)),
        );
    }
    ui.horizontal(|ui| {
        let (lo, hi) = measure.scale().range;
        ui.label(format!("{lo:.1} (no options)"));
        ui.add_space(40.0);
        ui.label(format!("{hi:.1}+ (many)"));
    });
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(palette::discomfort_colour(), "red ring");
        ui.label("= discomfort (robot too close)");
    });
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(super::palette::robot_colour(), "blue");
        ui.label("= robot (pale: invisible to humans), red star = its goal");
    });
}
