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
    world.resource::<compare::CompareMode>().0.as_ref().map(|s| pane.min(s.compare.panes.len() - 1))
}

/// The episode as a GIF, one frame per kept step from the start; in compare mode, pane `pane`.
pub fn episode_gif_of(world: &World, pane: usize, width: u32) -> Result<(Vec<u8>, usize), PictureError> {
    let time_step = world.resource::<SimConfig>().config.env.time_step;
    let visible = world.resource::<LiveSettings>().visible;
    let discomfort_dist = world.resource::<SimConfig>().config.env.discomfort_dist;
    if let Some(p) = pane_of(world, pane) {
        let mode = world.resource::<compare::CompareMode>();
        let c = &mode.0.as_ref().expect("compare mode is open").compare;
        let shots: Vec<Shot> = c.panes[p].frames[..=c.cursor.min(c.panes[p].frames.len() - 1)]
            .iter()
            .map(|f| Shot {
                time: f.time,
                robot: f.robot,
                humans: f.humans.clone(),
                empowerment: match &f.empowerment {
                    Some(v) => v.iter().copied().map(Some).collect(),
                    None => vec![None; f.humans.len()],
                },
                discomforted: f
                    .gaps
                    .iter()
                    .flatten()
                    .enumerate()
                    .filter(|(_, g)| **g < discomfort_dist)
                    .map(|(i, _)| i)
                    .collect(),
            })
            .collect();
        let n = shots.len();
        // Compare panes keep the paper estimator's values.
        let scale = crate::palette::ColourScale::PAPER;
        return Ok((episode_gif(&c.scene, &shots, visible, time_step, width, scale)?, n));
    }
    let timeline = world.resource::<LiveTimeline>();
    let scene = timeline.scene.as_ref().ok_or(PictureError::Empty("no episode is loaded"))?;
    let shots: Vec<Shot> = timeline
        .frames
        .iter()
        .map(|f| Shot {
            time: f.time,
            robot: Some(f.robot),
            humans: f.humans.clone(),
            empowerment: f.empowerment.clone(),
            discomforted: f.discomforted.clone(),
        })
        .collect();
    let n = shots.len();
    let scale = world.resource::<super::LiveSettings>().measure.scale();
    Ok((episode_gif(scene, &shots, visible, time_step, width, scale)?, n))
}

/// The plot as the window shows it: each human and the mean (in compare mode, pane `pane`'s).
pub fn plot_of(world: &World, pane: usize) -> EmpowermentPlot {
    let settings = world.resource::<LiveSettings>();
    if let Some(p) = pane_of(world, pane) {
        let mode = world.resource::<compare::CompareMode>();
        let c = &mode.0.as_ref().expect("compare mode is open").compare;
        let humans = c.panes[p].frames.first().map_or(0, |f| f.humans.len());
        // Scored steps only: the last state of an ended pane has no values.
        let scored = c.panes[p].frames.iter().take_while(|f| f.empowerment.is_some()).count();
        return EmpowermentPlot {
            title: format!("{} pane, seed {}", c.panes[p].robot.name(), c.scene.seed),
            times: c.panes[p].frames[..scored].iter().map(|f| f.time).collect(),
            humans: (0..humans)
                .map(|h| c.human_series(p, h)[..scored].iter().map(|&v| v as f32).collect())
                .collect(),
            mean: c.mean_series(p)[..scored].to_vec(),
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
