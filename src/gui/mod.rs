//! The visualiser (feature `gui`): the live session ([`crate::live`]) drawn with bevy, controlled
//! and plotted with egui. It owns no simulation state: the scene view reads the simulation's
//! entities, the panels edit [`crate::live::LiveSettings`] through commands.
//!
//! - `stepping`: real time -> simulation steps, commands applied
//! - `scene_view`: camera, agents as circles, goals, trails, heading, discomfort flashes
//! - `panels`: controls, episode metrics, colour legend, notes
//! - `plots`: empowerment per human and their mean, discomfort events
//! - `pointer`: tap / click a human to select it, drag to pan, wheel / pinch to zoom
//! - `teaching`: a clicked human's occupancy map, sampled actions and predicted next maps
//! - `share`: edit the scene, scene files, links (the browser's address), GIF and plot export
//! - `capture`: `--screenshot` after N frames (tests), frame-time reports

mod capture;
mod compare_view;
mod drive;
mod own_policy;
mod palette;
mod panels;
mod plots;
mod pointer;
mod results_view;
mod scene_view;
mod share;
mod stepping;
mod teaching;
#[cfg(target_arch = "wasm32")]
mod web_page;

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::EguiPlugin;

use crate::live::{LiveModels, LivePlugin};

pub use capture::CaptureRequest;

/// How the visualiser starts.
#[derive(Clone, Debug, Default)]
pub struct GuiOptions {
    /// Folder with `empowerment/`, `sarl/`, `sac/` (missing ones disable what needs them).
    pub models_dir: PathBuf,
    /// Save a screenshot after this many frames, then exit (tests).
    pub capture: Option<CaptureRequest>,
    /// What the window opens on (checked by the caller).
    pub opening: crate::live::Opening,
}

/// UI-only state: what is selected, the last refusal, commands waiting for the next frame.
#[derive(Resource)]
pub struct UiState {
    pub selected_human: Option<usize>,
    /// Which panels the user has opened (narrower windows show one side panel at a time).
    pub drawers: crate::live::view::Drawers,
    pub message: Option<String>,
    pub pending: Vec<crate::live::LiveCommand>,
    /// The panes compare mode opens with.
    pub compare_choice: Vec<crate::live::compare::PaneRobot>,
    /// Each human's number beside it (compare mode).
    pub show_indices: bool,
    /// The compare pane whose human the teaching view shows (the last clicked).
    pub compare_pane: usize,
    /// The human under the pointer in the scene or a compare pane (its lines are highlighted).
    pub hovered_in_scene: Option<usize>,
    /// The human whose line in the plot is under the pointer (it is highlighted in the scene).
    pub hovered_in_plot: Option<usize>,
    /// The models folder the visualiser loaded (a results folder's models are checked against it).
    pub models_dir: PathBuf,
    /// "Edit scene" is on: the pointer drags bodies and goals, a click adds a human.
    pub editing: bool,
    /// In edit mode, what a drag on empty floor draws (none: it pans).
    pub wall_shape: Option<crate::live::edit::WallShape>,
    /// The wall a click in edit mode selected (Delete removes it; drawn red).
    pub selected_wall: Option<usize>,
    /// The results panel's own state.
    pub results: ResultsPanel,
    /// The share panel's.
    pub share: SharePanel,
    /// The own-policy controls'.
    pub own_policy: OwnPolicyPanel,
}

/// The results panel: the "Open results" field and how its table is sorted (column, ascending).
pub struct ResultsPanel {
    pub dir: String,
    pub sort: (ResultsColumn, bool),
}

/// The share panel: the saves, loads and links it asked for (done by `share`), its fields, and
/// what the last request did.
pub struct SharePanel {
    pub requests: Vec<share::ShareRequest>,
    /// The scene file field (desktop) and the pasted scene text.
    pub scene_path: String,
    pub scene_text: String,
    /// Saved files' name (desktop): NAME.gif, NAME-plot.png, NAME-plot.svg, NAME.json.
    pub export_name: String,
    pub done: Option<String>,
}

/// "Load ONNX policy..." (desktop): the file's path, and whether loading it was asked for.
pub struct OwnPolicyPanel {
    pub path: String,
    pub load: bool,
}

impl UiState {
    /// Shows what a request of the panel did (saved, loaded, copied) or why it was refused; both
    /// are logged (the browser test reads the log).
    pub fn report(&mut self, request: &str, outcome: Result<String, String>) {
        match outcome {
            Ok(done) => {
                info!("empowernav {done}");
                self.message = None;
                self.share.done = Some(done);
            }
            Err(e) => {
                warn!("empowernav {request} failed: {e}");
                self.message = Some(e);
            }
        }
    }

    /// The human pointed at, in the plot or in the scene.
    pub fn hovered(&self) -> Option<usize> {
        self.hovered_in_plot.or(self.hovered_in_scene)
    }
}

/// The columns of the results table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ResultsColumn {
    Policy,
    #[default]
    Case,
    Outcome,
    Time,
    MeanEmpowerment,
    Discomfort,
    Cost,
}

impl Default for UiState {
    fn default() -> Self {
        use crate::config::RobotPolicyKind;
        use crate::live::compare::PaneRobot;
        Self {
            selected_human: None,
            drawers: Default::default(),
            message: None,
            pending: Vec::new(),
            compare_choice: vec![
                PaneRobot::Policy(RobotPolicyKind::Orca),
                PaneRobot::Policy(RobotPolicyKind::SARL),
                PaneRobot::None,
            ],
            show_indices: true,
            compare_pane: 0,
            hovered_in_scene: None,
            hovered_in_plot: None,
            models_dir: "assets/models".into(),
            editing: false,
            wall_shape: None,
            selected_wall: None,
            results: ResultsPanel { dir: "results/paper".into(), sort: (ResultsColumn::Case, true) },
            share: SharePanel {
                requests: Vec::new(),
                scene_path: "scene.json".into(),
                scene_text: String::new(),
                export_name: "empowernav-episode".into(),
                done: None,
            },
            own_policy: OwnPolicyPanel { path: "models/mine.onnx".into(), load: false },
        }
    }
}

/// Runs the visualiser until its window closes.
pub fn run(options: GuiOptions) {
    // The browser has no files: its build carries the shipped models inside.
    #[cfg(target_arch = "wasm32")]
    let mut models = LiveModels::embedded();
    #[cfg(not(target_arch = "wasm32"))]
    let mut models = LiveModels::load(&options.models_dir);
    let opening = options.opening;
    models.models.add_onnx_of(&opening.onnx);
    let window = Window {
        title: "EmpowerNav: human empowerment around a navigating robot".into(),
        resolution: (1400, 860).into(),
        // In the browser: draw into web/index.html's canvas and follow its size.
        canvas: Some("#empowernav".into()),
        fit_canvas_to_parent: true,
        ..default()
    };
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin { primary_window: Some(window), ..default() }))
        .insert_resource(bevy::render::error_handler::RenderErrorHandler(render_error_policy))
        .add_plugins(EguiPlugin::default())
        .add_plugins(LivePlugin { models })
        .add_plugins(GuiPlugin { capture: options.capture });
    let mut ui_state = app.world_mut().resource_mut::<UiState>();
    ui_state.selected_human = opening.select;
    ui_state.models_dir = options.models_dir.clone();
    if opening.select.is_some() {
        ui_state.drawers.side = crate::live::view::Side::Teaching;
    }
    // The first episode, as the headless app starts it.
    crate::live::apply(app.world_mut(), crate::live::LiveCommand::Reset).expect("the default scene loads");
    // The browser fetches a learned policy's model when a view needs it: an opening that shows
    // one opens once it is in (the default scene plays meanwhile).
    let models_dir = options.models_dir.clone();
    if crate::live::downloads::request(app.world_mut(), &opening.policies()) {
        app.world_mut().resource_mut::<UiState>().message =
            Some("downloading the models this view needs...".into());
        app.insert_resource(WaitingOpening(opening, models_dir));
    } else {
        open(app.world_mut(), opening, models_dir);
    }
    app.run();
}

/// An opening that waits for the models it needs ([`crate::live::downloads`]); the stepping
/// system opens it once none is pending.
#[derive(Resource)]
pub struct WaitingOpening(pub crate::live::opening::Opening, pub std::path::PathBuf);

/// Opens what the session was started on (`gui`'s flags, or the browser's address), after the
/// first episode: a seed, a policy, a replay, a lesson, a human taken over, a scene, compare
/// panes, then a link's view.
pub fn open(world: &mut World, opening: crate::live::opening::Opening, models_dir: std::path::PathBuf) {
    if let Some(seed) = opening.seed {
        crate::live::apply(world, crate::live::LiveCommand::SetSeed(seed)).expect("a seed always loads");
    }
    if let Some(policy) = opening.policy
        && opening.replay.is_none()
        && let Err(e) = crate::live::apply(world, crate::live::LiveCommand::SetPolicy(policy))
    {
        world.resource_mut::<UiState>().message = Some(e.to_string());
    }
    if let Some((dir, row)) = opening.replay {
        world.resource_mut::<UiState>().results.dir = dir.display().to_string();
        let opened = crate::live::apply(world, crate::live::LiveCommand::OpenResults { dir, models_dir })
            .and_then(|()| crate::live::apply(world, crate::live::LiveCommand::Replay(row)));
        if let Err(e) = opened {
            world.resource_mut::<UiState>().message = Some(e.to_string());
        }
    }
    if let Some(n) = opening.lesson {
        world.resource_mut::<UiState>().pending.push(crate::live::LiveCommand::Lesson(n));
    }
    if let Some(human) = opening.control
        && let Err(e) = crate::live::apply(world, crate::live::LiveCommand::Control(Some(human)))
    {
        world.resource_mut::<UiState>().message = Some(e.to_string());
    }
    if let Some(scene) = opening.scene
        && let Err(e) = crate::live::apply(world, crate::live::LiveCommand::LoadScene(scene))
    {
        world.resource_mut::<UiState>().message = Some(e.to_string());
    }
    if let Some(panes) = opening.compare
        && let Err(e) = crate::live::apply(world, crate::live::LiveCommand::Compare(panes))
    {
        world.resource_mut::<UiState>().message = Some(e.to_string());
    }
    let mut notices = opening.link_notices;
    if let Some(link) = &opening.link {
        notices.extend(crate::live::link::open_link(world, link));
        // A lesson's link opens as the lesson does from the panel: its human watched.
        if let Some(lesson) = link.lesson.and_then(|n| crate::live::lessons::lesson(n).ok()) {
            let mut ui = world.resource_mut::<UiState>();
            ui.selected_human = Some(lesson.watch);
            ui.compare_pane = 0;
            ui.drawers.side = crate::live::view::Side::Teaching;
        }
    }
    for n in &notices {
        info!("empowernav link notice: {n}");
    }
    if opening.link.is_some() {
        info!("empowernav link opened {}", crate::live::link::Link::of_world(world).query());
    }
    world.resource_mut::<share::LinkState>().notices = notices;
}

/// What a rendering error does: a window that just shrank can be drawn once more with the
/// previous frame's egui panels, whose scissor rectangles then lie outside the new surface (wgpu
/// rejects the frame; bevy's default quits the app). That frame is dropped and the next one, laid
/// out for the new size, draws. Any other error quits, as bevy's default does.
fn render_error_policy(
    error: &bevy::render::error_handler::RenderError,
    main_world: &mut World,
    _: &mut World,
) -> bevy::render::error_handler::RenderErrorPolicy {
    use bevy::render::error_handler::RenderErrorPolicy;
    if error.description.contains("set_scissor_rect")
        && error.description.contains("not contained in the render target")
    {
        info!("a frame drawn for the window's previous size was dropped");
        return RenderErrorPolicy::Ignore;
    }
    error!("quitting after a rendering error: {}", error.description);
    main_world.write_message(bevy::app::AppExit::error());
    RenderErrorPolicy::StopRendering
}

/// Every GUI concern, one plugin each.
pub struct GuiPlugin {
    pub capture: Option<CaptureRequest>,
}

impl Plugin for GuiPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<UiState>().add_plugins((
            stepping::SteppingPlugin,
            drive::DrivePlugin,
            scene_view::SceneViewPlugin,
            panels::PanelsPlugin,
            plots::PlotsPlugin,
            pointer::PointerPlugin,
            share::SharePlugin,
            own_policy::OwnPolicyPlugin,
            teaching::TeachingPlugin,
            capture::CapturePlugin { request: self.capture.clone() },
        ));
    }
}
