//! "Save GIF", "Save plot": the live episode (or a compare pane) from its start to the step kept
//! last, drawn by [`crate::picture`], and the plot as the window shows it.

use bevy::prelude::*;

use super::{LiveSeries, LiveSettings, LiveTimeline, compare};
use crate::picture::PictureError;
use crate::picture::episode::{Shot, episode_gif};
use crate::picture::plot::EmpowermentPlot;
use crate::sim::SimConfig;

/// The width "Save GIF" draws at (pixels).
pub const GIF_WIDTH: u32 = 600;

/// What is exported: the live episode, or pane `p` of compare mode.
fn pane_of(world: &World, pane: usize) -> Option<usize> {
    world.resource::<compare::CompareMode>().0.as_ref().map(|c| pane.min(c.panes.len() - 1))
}

/// The episode as a GIF, one frame per kept step from the start, coloured by the shown measure;
/// in compare mode, pane `pane` up to the step shown.
pub fn episode_gif_of(world: &World, pane: usize, width: u32) -> Result<(Vec<u8>, usize), PictureError> {
    let config = &world.resource::<SimConfig>().config;
    let (time_step, discomfort_dist) = (config.env.time_step, config.env.discomfort_dist);
    let settings = world.resource::<LiveSettings>();
    let mode = world.resource::<compare::CompareMode>();
    let timeline = world.resource::<LiveTimeline>();
    let (scene, frames) = match (pane_of(world, pane), mode.0.as_ref()) {
        (Some(p), Some(c)) => (&c.scene, &c.panes[p].frames[..=c.cursor.min(c.panes[p].frames.len() - 1)]),
        _ => (
            timeline.scene.as_ref().ok_or(PictureError::Empty("no episode is loaded"))?,
            &timeline.frames[..],
        ),
    };
    let m = settings.measure;
    let shots: Vec<Shot> = frames
        .iter()
        .enumerate()
        .map(|(k, f)| Shot {
            time: f.time,
            robot: f.robot,
            humans: f.humans.clone(),
            // An ended episode's last state keeps the colours of the last scored one.
            empowerment: super::timeline::scored_at(frames, k)
                .map_or(vec![None; f.humans.len()], |s| s.values_of(m)),
            discomforted: f.discomforted(discomfort_dist),
        })
        .collect();
    let n = shots.len();
    Ok((episode_gif(scene, &shots, settings.visible, time_step, width, m.scale())?, n))
}

/// The plot as the window shows it: each human and the mean (in compare mode, pane `pane`'s).
pub fn plot_of(world: &World, pane: usize) -> EmpowermentPlot {
    let settings = world.resource::<LiveSettings>();
    if let Some(p) = pane_of(world, pane) {
        let mode = world.resource::<compare::CompareMode>();
        let c = mode.0.as_ref().expect("compare mode is open");
        let frames = &c.panes[p].frames;
        let humans = frames.first().map_or(0, |f| f.humans.len());
        // Scored steps only: the last state of an ended pane has no values.
        let frames = &frames[..frames.iter().take_while(|f| f.is_scored()).count()];
        let m = settings.measure;
        return EmpowermentPlot {
            title: format!("{} pane, seed {}", c.panes[p].robot.name(), c.scene.seed),
            times: frames.iter().map(|f| f.time).collect(),
            humans: (0..humans)
                .map(|h| super::timeline::human_series(frames, h, m).iter().map(|&v| v as f32).collect())
                .collect(),
            mean: super::timeline::mean_series(frames, m),
            discomfort: Vec::new(),
        };
    }
    let series = world.resource::<LiveSeries>();
    let scene = if settings.scene.is_some() {
        "a hand-made scene".to_string()
    } else {
        format!("seed {}", series.seed)
    };
    EmpowermentPlot {
        title: format!("{}, {} humans, {scene}", settings.policy.name(), settings.humans),
        times: series.times.clone(),
        humans: series.empowerment.clone(),
        mean: series.mean(),
        discomfort: series.discomfort.clone(),
    }
}
