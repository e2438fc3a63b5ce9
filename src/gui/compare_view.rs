//! Compare mode ([`crate::live::compare`]): the panes painted side by side (2) or as a grid (3-4)
//! in the scene's area, each human coloured on the fixed empowerment scale with its index and its
//! difference to the same human in the no-robot pane (or the first); one timeline under one play /
//! pause / step / speed control; the worst moments, a click away; the plot of each pane's mean and
//! the selected human's trace in every pane, with the timeline's cursor.

use bevy_egui::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

use super::UiState;
use super::palette;
use crate::empowerment::Measure;
use crate::live::compare::{Compare, PANES, PaneRobot};
use crate::live::timeline;
use crate::live::{LiveCommand, SPEED_RANGE};

/// One colour per pane (lines, titles).
pub fn pane_colour(pane: usize) -> egui::Color32 {
    palette::rgb8(crate::palette::pane_rgb8(pane))
}

fn robot_label(r: PaneRobot) -> &'static str {
    match r {
        PaneRobot::None => "no robot",
        PaneRobot::Policy(p) => crate::policy::registry::label(p),
    }
}

/// Every pane a user can choose, in the order they are offered: the built-in policies, the loaded
/// ONNX ones, no robot.
fn choices(onnx: &[crate::config::RobotPolicyKind]) -> Vec<PaneRobot> {
    let policies =
        crate::policy::registry::kinds().into_iter().chain(onnx.iter().copied()).map(PaneRobot::Policy);
    policies.chain([PaneRobot::None]).collect()
}

/// The compare section of the controls: choosing the panes and opening compare mode, or (when
/// open) its playback, timeline and worst moments.
pub fn controls(
    ui: &mut egui::Ui,
    session: Option<&mut Compare>,
    ui_state: &mut UiState,
    onnx: &[crate::config::RobotPolicyKind],
    measure: Measure,
) {
    ui.label(egui::RichText::new("Compare policies").strong());
    let Some(c) = session else {
        ui.label("2 to 4 panes on this scene, stepping together:");
        ui.horizontal_wrapped(|ui| {
            for r in choices(onnx) {
                let on = ui_state.compare_choice.contains(&r);
                if ui.selectable_label(on, robot_label(r)).clicked() {
                    if on {
                        ui_state.compare_choice.retain(|&c| c != r);
                    } else if ui_state.compare_choice.len() < PANES.1 {
                        ui_state.compare_choice.push(r);
                    }
                }
            }
        });
        let n = ui_state.compare_choice.len();
        let open = ui.add_enabled((PANES.0..=PANES.1).contains(&n), egui::Button::new("compare"));
        if open.on_disabled_hover_text("choose 2 to 4 panes").clicked() {
            ui_state.pending.push(LiveCommand::Compare(ui_state.compare_choice.clone()));
        }
        return;
    };
    ui.horizontal(|ui| {
        if ui.button("|<").on_hover_text("to the start").clicked() {
            c.seek(0);
        }
        if ui.button("<").on_hover_text("one step back").clicked() {
            c.playing = false;
            c.step_back();
        }
        let label = if c.playing { "pause" } else { "play" };
        if ui.button(label).clicked() {
            c.playing = !c.playing;
        }
        if ui.button(">").on_hover_text("one step forward").clicked() {
            c.playing = false;
            c.step_forward();
        }
        if ui.button("close").clicked() {
            ui_state.pending.push(LiveCommand::CloseCompare);
        }
    });
    ui.add(egui::Slider::new(&mut c.speed, SPEED_RANGE.0..=SPEED_RANGE.1).logarithmic(true).text("x speed"));
    let head = c.head();
    let mut k = c.cursor;
    let seconds = k as f64 * c.time_step;
    let slider = egui::Slider::new(&mut k, 0..=head.max(1)).text(format!("step ({seconds:.2} s)"));
    if ui.add(slider).changed() {
        c.playing = false;
        c.seek(k);
    }
    ui.checkbox(&mut ui_state.show_indices, "human numbers");
    ui.label(egui::RichText::new("Worst moments").strong());
    ui.label(format!("largest one-step drops of a human's {} (click: go there)", measure.info().menu));
    let moments = c.worst_moments(10, measure);
    if moments.is_empty() {
        ui.label("none yet");
    }
    let mut go = None;
    egui::Grid::new("moments").num_columns(4).striped(true).show(ui, |ui| {
        ui.label("t (s)");
        ui.label("pane, human");
        ui.label("drop");
        ui.label("to robot");
        ui.end_row();
        for m in &moments {
            if ui.link(format!("{:.2}", m.time)).clicked() {
                go = Some(*m);
            }
            ui.colored_label(
                pane_colour(m.pane),
                format!("{}, {}", robot_label(c.panes[m.pane].robot), m.human),
            );
            ui.label(format!("{:.2}", m.drop));
            ui.label(m.distance.map(|d| format!("{d:.2} m")).unwrap_or_else(|| "-".into()));
            ui.end_row();
        }
    });
    if let Some(m) = go {
        c.playing = false;
        c.seek(m.step);
        ui_state.selected_human = Some(m.human);
        ui_state.compare_pane = m.pane;
        ui_state.drawers.side = crate::live::view::Side::Teaching;
    }
}

/// The panes' rectangles in `area`: 2 side by side, 3-4 as a 2 x 2 grid (a tall area stacks 2).
pub fn pane_rects(area: egui::Rect, n: usize) -> Vec<egui::Rect> {
    let (cols, rows) = match n {
        0 | 1 => (1, 1),
        2 if area.height() > area.width() * 1.2 => (1, 2),
        2 => (2, 1),
        _ => (2, 2),
    };
    let (w, h) = (area.width() / cols as f32, area.height() / rows as f32);
    (0..n)
        .map(|i| {
            let (c, r) = (i % cols, i / cols);
            egui::Rect::from_min_size(area.min + egui::vec2(c as f32 * w, r as f32 * h), egui::vec2(w, h))
                .shrink(3.0)
        })
        .collect()
}

/// Paints every pane into `area`; a click on a human selects it in all of them.
pub fn panes(ui: &mut egui::Ui, area: egui::Rect, c: &Compare, ui_state: &mut UiState, measure: Measure) {
    let painter = ui.painter_at(area);
    painter.rect_filled(area, 0.0, egui::Color32::from_gray(245));
    let reference = c.reference();
    let k = c.cursor;
    let hovered = ui_state.hovered();
    if !ui.rect_contains_pointer(area) {
        ui_state.hovered_in_scene = None;
    }
    // One scale for every pane and step: the scene's extent (goals and start points) plus margin.
    let extent = c
        .scene
        .humans
        .iter()
        .chain(std::iter::once(&c.scene.robot))
        .flat_map(|a| [a.position[0].abs(), a.position[1].abs(), a.goal[0].abs(), a.goal[1].abs()])
        .fold(1.0f64, f64::max)
        + 1.0;
    for (p, rect) in pane_rects(area, c.panes.len()).into_iter().enumerate() {
        let pane = &c.panes[p];
        let frame = pane.frame(k);
        painter.rect_filled(rect, 4.0, egui::Color32::WHITE);
        painter.rect_stroke(rect, 4.0, egui::Stroke::new(2.0, pane_colour(p)), egui::StrokeKind::Inside);
        let title = format!(
            "{}{}{}",
            robot_label(pane.robot),
            if p == reference { " (reference)" } else { "" },
            match (frame.outcome, pane.robot) {
                (Some(_), PaneRobot::None) => ": to the time limit".to_string(),
                (Some(o), _) => format!(": {}", o.name()),
                (None, _) => String::new(),
            }
        );
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            title,
            egui::FontId::proportional(15.0),
            pane_colour(p),
        );
        let inner = rect.shrink2(egui::vec2(8.0, 14.0)).translate(egui::vec2(0.0, 8.0));
        let scale = (inner.width().min(inner.height()) as f64 / (2.0 * extent)) as f32;
        let to_screen =
            |x: [f64; 2]| inner.center() + egui::vec2(x[0] as f32 * scale, -(x[1] as f32) * scale);
        // Walls under everything, cut to the pane (a hallway runs past its edges).
        let walls = painter.with_clip_rect(rect);
        let wall = palette::rgb8(crate::palette::WALL_RGB8);
        let width = (crate::palette::WALL_WIDTH as f32 * scale).max(1.5);
        for polygon in &c.scene.obstacles {
            for (a, b) in crate::walls::polygon_edges(polygon) {
                walls.line_segment([to_screen(a), to_screen(b)], (width, wall));
            }
        }
        // Goals: the robot's star-less cross, the humans' small dots.
        let g = c.scene.robot.goal;
        let gp = to_screen(g);
        painter
            .line_segment([gp - egui::vec2(5.0, 5.0), gp + egui::vec2(5.0, 5.0)], (2.0, egui::Color32::RED));
        painter.line_segment(
            [gp - egui::vec2(5.0, -5.0), gp + egui::vec2(5.0, -5.0)],
            (2.0, egui::Color32::RED),
        );
        let response = ui.interact(rect, ui.id().with(("pane", p)), egui::Sense::click());
        // An ended episode's last state is not scored: its humans keep their last colour.
        let scored = timeline::scored_at(&pane.frames, k);
        let shown = ShownPane { painter: &painter, to_screen: &to_screen, scale, hovered, measure };
        draw_humans(&shown, c, p, frame, scored, ui_state);
        if let Some(r) = frame.robot {
            let centre = to_screen(r.position);
            let radius = (r.radius as f32 * scale).max(3.0);
            painter.circle_filled(centre, radius, palette::robot_colour());
            let heading = egui::vec2(r.velocity[0] as f32, -(r.velocity[1] as f32)) * scale * 0.5;
            painter.line_segment([centre, centre + heading], (2.0, egui::Color32::from_rgb(10, 50, 120)));
        }
        let nearest = |at: egui::Pos2| {
            frame
                .humans
                .iter()
                .enumerate()
                .map(|(i, h)| (i, (to_screen(h.position) - at).length() / scale - h.radius as f32))
                .filter(|(_, d)| *d < 0.3)
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        // Hovering a human highlights its line in the plot.
        if let Some(at) = response.hover_pos() {
            ui_state.hovered_in_scene = nearest(at).map(|(i, _)| i);
        }
        if let Some(click) = response.interact_pointer_pos().filter(|_| response.clicked()) {
            let nearest = nearest(click);
            ui_state.selected_human = nearest.map(|(i, _)| i);
            ui_state.compare_pane = p;
            if nearest.is_some() {
                ui_state.drawers.side = crate::live::view::Side::Teaching;
            }
        }
    }
}

/// How one pane is drawn: its painter, its scene-to-screen map and scale, the hovered human.
struct ShownPane<'a> {
    painter: &'a egui::Painter,
    to_screen: &'a dyn Fn([f64; 2]) -> egui::Pos2,
    scale: f32,
    hovered: Option<usize>,
    measure: Measure,
}

/// A pane's humans at the shown step: coloured by their last scored value, the selection ringed,
/// the difference to the reference pane beside each, and their numbers where asked for.
fn draw_humans(
    shown: &ShownPane,
    c: &Compare,
    p: usize,
    frame: &timeline::Frame,
    scored: Option<&timeline::Frame>,
    ui_state: &UiState,
) {
    let ShownPane { painter, to_screen, scale, hovered, measure } = *shown;
    for (i, h) in frame.humans.iter().enumerate() {
        let centre = to_screen(h.position);
        let radius = (h.radius as f32 * scale).max(3.0);
        let value = scored.and_then(|f| f.value(i, measure));
        let fill =
            value.map(|v| palette::rgb8(measure.scale().rgb8(v))).unwrap_or(egui::Color32::from_gray(170));
        painter.circle_filled(centre, radius, fill);
        if ui_state.selected_human == Some(i) {
            painter.circle_stroke(centre, radius + 3.0, (2.5, egui::Color32::BLACK));
        } else if hovered == Some(i) {
            painter.circle_stroke(centre, radius + 3.0, (2.0, palette::human_colour(i)));
        }
        // The difference to the reference pane: red when this human has fewer options here.
        if let Some(d) = c.difference(p, i, c.cursor, measure) {
            let colour =
                if d < 0.0 { palette::discomfort_colour() } else { palette::rgb8(crate::palette::FREE_RGB8) };
            if d < -0.05 {
                painter.circle_stroke(centre, radius + 1.5, (2.0, colour));
            }
            painter.text(
                centre + egui::vec2(radius + 2.0, radius),
                egui::Align2::LEFT_TOP,
                format!("{d:+.2}"),
                egui::FontId::proportional(11.0),
                colour,
            );
        }
        if ui_state.show_indices {
            painter.text(
                centre + egui::vec2(radius + 2.0, -radius),
                egui::Align2::LEFT_BOTTOM,
                i.to_string(),
                egui::FontId::proportional(12.0),
                palette::human_colour(i),
            );
        }
    }
}

/// The plot in compare mode: each pane's mean over its humans (thick) and the selected human's
/// trace in every pane (thin), one colour per pane, a cursor at the shown step; the y-axis stays
/// fixed on the empowerment scale while scrubbing.
/// Returns the human whose trace is under the pointer.
pub fn plot(
    ui: &mut egui::Ui,
    c: &Compare,
    selected: Option<usize>,
    hovered: Option<usize>,
    measure: Measure,
) -> Option<usize> {
    ui.label(egui::RichText::new(format!("{} over time, per pane", measure.info().menu)).strong());
    let height = (ui.available_height() - 4.0).max(80.0);
    let (lo, hi) = measure.scale().range;
    let response = Plot::new("compare")
        .legend(Legend::default())
        .height(height)
        .x_axis_label("time (s)")
        .y_axis_label("nats")
        .include_y(f64::from(lo))
        .include_y(f64::from(hi))
        .allow_scroll(false)
        .show(ui, |plot| {
            for (p, pane) in c.panes.iter().enumerate() {
                let points = |v: Vec<f64>| -> Vec<[f64; 2]> {
                    v.into_iter()
                        .enumerate()
                        .filter(|(_, y)| y.is_finite())
                        .map(|(k, y)| [k as f64 * c.time_step, y])
                        .collect()
                };
                let name = format!("{} (mean)", robot_label(pane.robot));
                plot.line(
                    Line::new(name, PlotPoints::from(points(timeline::mean_series(&pane.frames, measure))))
                        .color(pane_colour(p))
                        .width(3.0),
                );
                for (h, width) in [(selected, 1.2), (hovered.filter(|h| Some(*h) != selected), 2.5)] {
                    if let Some(h) = h {
                        let name = format!("{}: human {h}", robot_label(pane.robot));
                        let line = Line::new(
                            name,
                            PlotPoints::from(points(timeline::human_series(&pane.frames, h, measure))),
                        );
                        plot.line(line.color(pane_colour(p)).width(width).id(egui::Id::new(("trace", p, h))));
                    }
                }
            }
            plot.vline(VLine::new("now", c.cursor as f64 * c.time_step).color(egui::Color32::GRAY));
        });
    let item = response.hovered_plot_item?;
    (0..c.panes.len())
        .flat_map(|p| [selected, hovered].into_iter().flatten().map(move |h| (p, h)))
        .find_map(|(p, h)| (egui::Id::new(("trace", p, h)) == item).then_some(h))
}
