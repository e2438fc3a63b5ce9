//! `--screenshot PATH --frames N`: the app saves its own window after N frames and exits (the
//! desktop test); it logs its first frame, then every 60 frames or 2 s, whichever comes first, the
//! frame count and the mean frame time (the browser test waits for these lines: under software
//! WebGL, about 1 frame a second, 60 frames would keep it waiting a minute for each).

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};

/// Where and when to take the screenshot.
#[derive(Clone, Debug)]
pub struct CaptureRequest {
    pub path: PathBuf,
    pub frames: u32,
    /// Resize the window to this (logical pixels) half-way, to test that the layout follows.
    pub resize_to: Option<(u32, u32)>,
}

pub struct CapturePlugin {
    pub request: Option<CaptureRequest>,
}

/// Frames so far and when the last report was made.
#[derive(Resource, Default)]
struct FrameCounter {
    frames: u32,
    since_report: f64,
    frames_since_report: u32,
    requested: bool,
    waited: u32,
}

#[derive(Resource)]
struct Request(CaptureRequest);

impl Plugin for CapturePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<FrameCounter>().add_systems(Last, count_system);
        if let Some(request) = &self.request {
            app.insert_resource(Request(request.clone()))
                .add_systems(First, resize_system)
                .add_systems(Last, capture_system.after(count_system));
        }
    }
}

fn count_system(
    mut counter: ResMut<FrameCounter>,
    time: Res<Time>,
    clock: Res<crate::sim::SimClock>,
    mut simulation: ResMut<super::stepping::SimulationTime>,
    compare: Res<crate::live::compare::CompareMode>,
) {
    counter.frames += 1;
    counter.frames_since_report += 1;
    counter.since_report += f64::from(time.delta_secs());
    if counter.frames == 1 {
        // The browser test times the page from navigation to this line.
        info!("empowernav first frame (simulation step {})", clock.step);
    }
    if counter.frames_since_report >= 60 || counter.since_report >= 2.0 {
        info!(
            "empowernav frame {} (mean frame {:.1} ms, of it simulation + scoring {:.2} ms), simulation step {}",
            counter.frames,
            counter.since_report / f64::from(counter.frames_since_report) * 1e3,
            simulation.seconds / f64::from(simulation.frames.max(1)) * 1e3,
            clock.step
        );
        if let Some(s) = &compare.0 {
            // The browser test follows compare mode by this line.
            info!("empowernav compare: {} panes, step {}", s.panes.len(), s.cursor);
        }
        counter.since_report = 0.0;
        counter.frames_since_report = 0;
        *simulation = Default::default();
    }
}

/// Half-way, the requested resize: at the start of a frame, as the OS's resizes arrive, so the
/// frame's layout and viewports see the new size.
fn resize_system(
    counter: Res<FrameCounter>,
    request: Res<Request>,
    mut window: Single<&mut Window, With<bevy::window::PrimaryWindow>>,
) {
    if let Some((w, h)) = request.0.resize_to
        && counter.frames == request.0.frames / 2
    {
        window.resolution.set(w as f32, h as f32);
    }
}

/// Requests the screenshot at frame N, then exits once the file is written.
fn capture_system(
    mut commands: Commands,
    mut counter: ResMut<FrameCounter>,
    request: Res<Request>,
    mut exit: MessageWriter<AppExit>,
) {
    let request = &request.0;
    if counter.frames < request.frames {
        return;
    }
    if !counter.requested {
        counter.requested = true;
        let _ = std::fs::remove_file(&request.path);
        commands.spawn(Screenshot::primary_window()).observe(save_to_disk(request.path.clone()));
        return;
    }
    counter.waited += 1;
    if request.path.is_file() && std::fs::metadata(&request.path).map(|m| m.len() > 0).unwrap_or(false) {
        // One more frame for the writer to finish.
        if counter.waited > 3 {
            info!("empowernav screenshot saved to {}", request.path.display());
            exit.write(AppExit::Success);
        }
    } else if counter.waited > 600 {
        error!("empowernav screenshot was not written to {}", request.path.display());
        exit.write(AppExit::error());
    }
}
