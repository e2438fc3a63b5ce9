//! The teaching view: click or tap a human (`pointer`) to see what empowerment is made of for it: its occupancy map
//! z (what it sees), a handful of actions drawn from its source policy w(a | z) (what it could
//! do), and the transition network's predicted next map T(z, a) for each (where each would lead).

use bevy::prelude::*;
use bevy_egui::egui;

use super::UiState;
use super::palette;
use crate::empowerment::MapFrame;
use crate::live::{LiveModels, LiveSeries};
use crate::rng::NoiseRng;
use crate::sim::Scoring;

/// Actions sampled for the view.
const OPTIONS: usize = 5;

pub struct TeachingPlugin;

impl Plugin for TeachingPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<TeachingOptions>()
            .add_systems(Update, options_system.after(super::stepping::Stepping));
    }
}

/// The selected human's options at the current step (recomputed when either changes).
#[derive(Resource, Clone, Debug, Default)]
pub struct TeachingOptions {
    /// (human, step, scene seed, compare pane, measure shown).
    pub key: Option<(usize, usize, u32, Option<usize>, crate::empowerment::Measure)>,
    pub map: Vec<f32>,
    pub empowerment: Option<f32>,
    pub options: Vec<([f32; 2], Vec<f32>)>,
    pub cells_x: usize,
    pub cells_y: usize,
    pub frame: Option<MapFrame>,
    /// The exact references' options of the human (its start, v_pref, each action's end), where
    /// the shown step has a crowd (the live view, not compare mode).
    pub exact: Option<([f64; 2], f64, crate::empowerment::exact::Options)>,
}

/// What the teaching view reads.
#[derive(bevy::ecs::system::SystemParam)]
pub struct TeachingData<'w> {
    options: Res<'w, TeachingOptions>,
    control: Res<'w, crate::live::Control>,
    settings: Res<'w, crate::live::LiveSettings>,
}

/// The live session's state the options are sampled from.
#[derive(bevy::ecs::system::SystemParam)]
struct LiveState<'w> {
    scoring: Res<'w, Scoring>,
    models: Res<'w, LiveModels>,
    series: Res<'w, LiveSeries>,
    sim: Res<'w, crate::sim::SimConfig>,
}

/// Samples the selected human's options once per step.
fn options_system(
    ui_state: Res<UiState>,
    live: LiveState,
    compare: Res<crate::live::compare::CompareMode>,
    timeline: Res<crate::live::LiveTimeline>,
    settings: Res<crate::live::LiveSettings>,
    mut view: ResMut<TeachingOptions>,
) {
    let LiveState { scoring, models, series, sim, .. } = live;
    let Some(human) = ui_state.selected_human else { return };
    // The step shown: in compare mode the chosen pane's, else the live timeline's; either shows
    // its last scored state (a running episode's head is scored by the step after it).
    let (pane, seed, frames, shown) = match compare.0.as_ref() {
        Some(c) => {
            let p = ui_state.compare_pane.min(c.panes.len() - 1);
            (Some(p), c.scene.seed, &c.panes[p].frames, c.cursor)
        }
        None => (None, series.seed, &timeline.frames, timeline.shown()),
    };
    let k = crate::live::timeline::scored_index(frames, shown);
    // Before the first scored step the key still names the human, so a new selection redraws.
    let key = Some((human, k.unwrap_or(usize::MAX), seed, pane, settings.measure));
    if view.key == key {
        return;
    }
    let frame = k.map(|k| &frames[k]);
    // The estimator that scored the frame (the walls model on a scene with walls) and its map.
    let walled = frame.and_then(|f| f.crowd.as_ref()).is_some_and(|c| !c.walls.is_empty());
    let estimator = models.paper(walled);
    let map = estimator.map_or(&scoring.map, |e| &e.config.map);
    let len = map.len();
    let none: (&[f32], &[f32]) = (&[], &[]);
    let (maps, v_max) = frame.and_then(|f| f.maps.as_ref()).map_or(none, |(m, v)| (&m[..], &v[..]));
    let step = k.unwrap_or(0);
    let mut next = TeachingOptions {
        key,
        empowerment: frame.and_then(|f| f.value(human, settings.measure)),
        cells_x: map.cells_x,
        cells_y: map.cells_y,
        frame: Some(map.frame),
        ..default()
    };
    // The exact options: held actions from the crowd of the step shown.
    let crowd = frame.and_then(|f| f.crowd.as_ref());
    if let Some(crowd) = crowd.filter(|c| human < c.humans.len()) {
        let mut scorer = crate::empowerment::ExactScorer::new(&sim.config, map.clone());
        let me = crowd.humans[human];
        next.exact = Some((me.position, me.v_pref, scorer.options(&crowd.view(), human)));
    }
    if let (Some(estimator), Some(z)) = (estimator, maps.get(human * len..(human + 1) * len)) {
        let v_max = v_max.get(human).copied().unwrap_or(1.0);
        // Seeded by scene, step and human: the same options every time this moment is shown.
        let mut rng = NoiseRng::new(u64::from(seed) << 32 ^ (step as u64) << 8 ^ human as u64);
        next.options = estimator.options(z, v_max, OPTIONS, &mut rng);
        next.map = z.to_vec();
    }
    *view = next;
}

/// What being a human feels like with `free` of its `n` ways open, in a sentence.
pub fn feeling(free: usize, n: usize) -> String {
    let share = free as f32 / n.max(1) as f32;
    let how = if share >= 0.8 {
        "You have many ways to go: whatever you choose leads somewhere different."
    } else if share >= 0.4 {
        "You have some room: some of your ways are cut short by the people around you."
    } else {
        "You are boxed in: most ways you could go run into someone."
    };
    format!("{free} of your {n} ways are still open. {how}")
}

/// Draws the view; returns true when the user closes it.
pub fn draw(
    ui: &mut egui::Ui,
    human: usize,
    data: &TeachingData,
    ui_state: &mut UiState,
    comparing: bool,
) -> bool {
    let view = &*data.options;
    let mut close = false;
    ui.horizontal(|ui| {
        ui.heading(format!("Human {human}"));
        close = ui.button("close").clicked();
    });
    // Be the human: drive it with WASD / arrows, or hold the pointer where it should go.
    if !comparing {
        let driving = data.control.human == Some(human);
        ui.horizontal_wrapped(|ui| {
            if driving {
                if ui.button("release (Esc)").on_hover_text("back to its own policy (ORCA)").clicked() {
                    ui_state.pending.push(crate::live::LiveCommand::Control(None));
                }
                ui.label("you are this human: WASD / arrow keys, or hold the pointer where you want to go");
            } else if ui
                .button("be this human")
                .on_hover_text("drive it yourself; the others react to you")
                .clicked()
            {
                ui_state.pending.push(crate::live::LiveCommand::Control(Some(human)));
            }
        });
        if driving && let Some((_, _, options)) = &view.exact {
            let free = options.free.iter().filter(|&&f| f).count();
            ui.label(egui::RichText::new(feeling(free, options.free.len())).strong());
        }
    }
    match view.empowerment {
        Some(e) => ui.label(format!("{} now: {e:.2} nats", data.settings.measure.info().menu)),
        None => ui.label("not scored yet (or this measure's model is not loaded)"),
    };
    if let Some((_, v_pref, options)) = &view.exact {
        ui.separator();
        draw_exact(ui, *v_pref, options);
    }
    if view.map.is_empty() {
        ui.label("Its map appears once the estimator has scored a step.");
        return close;
    }
    ui.separator();
    let frame = match view.frame {
        Some(MapFrame::Heading) => "x along its heading",
        _ => "north up",
    };
    ui.label(egui::RichText::new(format!("What it sees: its occupancy map z ({frame})")).strong());
    ui.label("dark cell: someone there; arrow: how they move");
    draw_map(ui, view, &view.map, 150.0, None);
    ui.separator();
    ui.label(egui::RichText::new("What it could do: actions from its source policy").strong());
    draw_actions(ui, &view.options);
    ui.label(egui::RichText::new("Where each leads: predicted next maps T(z, a)").strong());
    ui.label("grey level: predicted chance the cell is occupied");
    ui.horizontal_wrapped(|ui| {
        for (i, (_, next)) in view.options.iter().enumerate() {
            draw_map(ui, view, next, 90.0, Some(option_colour(i)));
        }
    });
    ui.label(
        "If these predictions differ a lot from one action to another, the person's choice matters: \
         high empowerment. If they all look alike, it does not.",
    );
    ui.separator();
    egui::CollapsingHeader::new("What is empowerment?").default_open(true).show(ui, |ui| {
        ui.label(data.settings.measure.info().explanation);
    });
    close
}

fn option_colour(i: usize) -> egui::Color32 {
    palette::human_colour(i + 3)
}

/// A map's occupancy (grey level) and velocities (arrows), the human at the centre.
fn draw_map(
    ui: &mut egui::Ui,
    view: &TeachingOptions,
    map: &[f32],
    size: f32,
    border: Option<egui::Color32>,
) {
    let (cx, cy) = (view.cells_x.max(1), view.cells_y.max(1));
    let cells = cx * cy;
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(size, size * cy as f32 / cx as f32), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let cell = rect.width() / cx as f32;
    for row in 0..cy {
        for col in 0..cx {
            let k = row * cx + col;
            let occupied = map.get(k).copied().unwrap_or(0.0).clamp(0.0, 1.0);
            let grey = (235.0 - 180.0 * occupied) as u8;
            // Row 0 is the bottom of the map (y up), the top of the screen is the last row.
            let min = egui::pos2(rect.left() + col as f32 * cell, rect.top() + (cy - 1 - row) as f32 * cell);
            let r = egui::Rect::from_min_size(min, egui::vec2(cell, cell));
            painter.rect_filled(r.shrink(1.0), 2.0, egui::Color32::from_gray(grey));
            if occupied > 0.5 {
                let v = egui::vec2(
                    map.get(cells + k).copied().unwrap_or(0.0),
                    -map.get(2 * cells + k).copied().unwrap_or(0.0),
                );
                if v.length() > 1e-3 {
                    painter.arrow(
                        r.center(),
                        v * cell * 0.4,
                        egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 200, 60)),
                    );
                }
            }
        }
    }
    painter.circle_filled(rect.center(), cell * 0.15, palette::rgb8(crate::palette::SELF_RGB8));
    if let Some(c) = border {
        painter.rect_stroke(rect, 2.0, egui::Stroke::new(3.0, c), egui::StrokeKind::Inside);
    }
}

/// The sampled actions as arrows from the human (one colour each, matching the maps below).
fn draw_actions(ui: &mut egui::Ui, options: &[([f32; 2], Vec<f32>)]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(150.0, 150.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let scale = rect.width() * 0.4;
    painter.circle_stroke(rect.center(), scale, egui::Stroke::new(1.0, egui::Color32::GRAY));
    painter.circle_filled(rect.center(), 5.0, palette::rgb8(crate::palette::SELF_RGB8));
    for (i, (a, _)) in options.iter().enumerate() {
        let v = egui::vec2(a[0], -a[1]) * scale;
        painter.arrow(rect.center(), v, egui::Stroke::new(3.0, option_colour(i)));
    }
    ui.label("circle: walking at its preferred speed");
}

/// The human's exact options: where each of its held actions ends (relative to where it stands),
/// the blocked ones marked, with the counts behind reach, options_free and map_exact. In "be the
/// human" it follows you step by step.
fn draw_exact(ui: &mut egui::Ui, v_pref: f64, options: &crate::empowerment::exact::Options) {
    let n = options.ends.len();
    let free = options.free.iter().filter(|&&f| f).count();
    ui.label(egui::RichText::new(format!("Its {n} ways to move for the next second (exact)")).strong());
    let (rect, _) = ui.allocate_exact_size(egui::vec2(170.0, 170.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    // The farthest an action can go is v_pref x the horizon; scale that to the frame.
    let start = options.ends.first().copied().unwrap_or([0.0, 0.0]);
    let reach = options.ends.iter().map(|e| ((e[0] - start[0]).powi(2) + (e[1] - start[1]).powi(2)).sqrt());
    let far = reach.fold(v_pref.max(1e-3), f64::max);
    let scale = rect.width() as f64 * 0.42 / far;
    painter.circle_filled(rect.center(), 5.0, palette::rgb8(crate::palette::SELF_RGB8));
    for (end, &ok) in options.ends.iter().zip(&options.free) {
        let at = rect.center()
            + egui::vec2(((end[0] - start[0]) * scale) as f32, (-(end[1] - start[1]) * scale) as f32);
        if ok {
            painter.circle_filled(at, 3.5, palette::rgb8(crate::palette::FREE_RGB8));
        } else {
            let red = egui::Stroke::new(2.0, palette::discomfort_colour());
            painter.line_segment([at - egui::vec2(4.0, 4.0), at + egui::vec2(4.0, 4.0)], red);
            painter.line_segment([at - egui::vec2(4.0, -4.0), at + egui::vec2(4.0, -4.0)], red);
        }
    }
    ui.label(format!(
        "green: runs free ({free} of {n} ways still open); red x: cut short where it would touch someone"
    ));
    ui.label(format!(
        "{} distinct end cells (0.1 m): reach = ln {} = {:.2} nats",
        options.cells,
        options.cells,
        (options.cells as f64).ln()
    ));
    ui.label(format!(
        "{} distinct next maps: map_exact = ln {} = {:.2} nats",
        options.maps,
        options.maps,
        (options.maps as f64).ln()
    ));
}
