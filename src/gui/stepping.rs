//! Real time -> simulation steps: queued commands first, then [`crate::live::advance`].

use bevy::prelude::*;

use super::UiState;

pub struct SteppingPlugin;

/// The stepping system's set: the views run after it, so they show this frame's state.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Stepping;

impl Plugin for SteppingPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<SimulationTime>().add_systems(Update, step_system.in_set(Stepping));
    }
}

/// Wall time spent in the simulation and scoring (no rendering), summed since the last report.
#[derive(Resource, Default)]
pub struct SimulationTime {
    pub seconds: f64,
    pub frames: u32,
}

/// The most wall time one frame may account for.
const MAX_FRAME_SECONDS: f64 = 0.25;

/// Applies the panels' commands (a refusal becomes the UI's message), then advances the clock.
fn step_system(world: &mut World, mut said: Local<Option<String>>) {
    // bevy's Instant also works in the browser (std's panics there).
    let start = bevy::platform::time::Instant::now();
    // A command or the opening that waited for a model the page was downloading goes first.
    let ready = crate::live::downloads::poll(world);
    if !world.resource::<crate::live::downloads::Downloads>().busy()
        && let Some(super::WaitingOpening(opening, models_dir)) =
            world.remove_resource::<super::WaitingOpening>()
    {
        world.resource_mut::<UiState>().message = None;
        super::open(world, opening, models_dir);
    }
    let mut pending = std::mem::take(&mut world.resource_mut::<UiState>().pending);
    pending.splice(0..0, ready);
    for command in pending {
        // A lesson selects the human it is about and opens its teaching view.
        let lesson = match command {
            crate::live::LiveCommand::Lesson(n) => crate::live::lessons::lesson(n).ok(),
            _ => None,
        };
        let reset = command.restarts();
        let result = crate::live::apply(world, command);
        let mut ui = world.resource_mut::<UiState>();
        match result {
            Ok(()) => {
                ui.message = None;
                if reset {
                    ui.selected_human = None;
                }
                if let Some(l) = lesson {
                    ui.selected_human = Some(l.watch);
                    ui.compare_pane = 0;
                    ui.drawers.side = crate::live::view::Side::Teaching;
                }
            }
            Err(refused) => ui.message = Some(refused.to_string()),
        }
    }
    // A stalled frame (start-up, a dragged window) must not make the scene jump ahead.
    let dt = f64::from(world.resource::<Time>().delta_secs()).min(MAX_FRAME_SECONDS);
    // Compare mode plays its panes; the live session waits, paused.
    match world.resource_mut::<crate::live::compare::CompareMode>().0.as_mut() {
        Some(session) => session.advance(dt),
        None => crate::live::advance(world, dt),
    }
    let mut time = world.resource_mut::<SimulationTime>();
    time.seconds += start.elapsed().as_secs_f64();
    time.frames += 1;
    // Each new message is logged too (the browser test reads the console).
    let message = &world.resource::<UiState>().message;
    if *message != *said {
        if let Some(m) = message {
            info!("empowernav message: {m}");
        }
        *said = message.clone();
    }
}
