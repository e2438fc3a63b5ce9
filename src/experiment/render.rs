//! `empowernav render`: one episode as an animated GIF, one frame per state from the start to the
//! end, drawn as the visualiser draws the scene (humans on the empowerment colour scale with their
//! numbers, the robot blue or pale while invisible, goals, a red ring on discomfort) with the
//! scale's legend.

use std::path::Path;
use std::sync::Arc;

use plotters::prelude::*;

use super::stage_files::ExperimentError;
use crate::config::Config;
use crate::empowerment::Estimator;
use crate::empowerment::colours::{EMPOWERMENT_RANGE, ROBOT_HIDDEN_RGB8, ROBOT_RGB8, human_rgb8, rgb8};
use crate::policy::{LearnedModels, make_robot_policy};
use crate::scenario::Scene;
use crate::sim::Env;

/// Widths a GIF may have (pixels; square frames plus the legend strip).
pub const WIDTH_RANGE: (u32, u32) = (200, 800);

/// One state of the episode, as drawn.
struct Shot {
    time: f64,
    robot: [f64; 2],
    robot_velocity: [f64; 2],
    robot_radius: f64,
    humans: Vec<([f64; 2], f64)>,
    empowerment: Option<Vec<f32>>,
    discomforted: Vec<usize>,
}

/// What a render produced.
pub struct Rendered {
    pub gif: Vec<u8>,
    pub frames: usize,
    pub steps: usize,
    pub outcome: &'static str,
}

/// Runs `scene` under `config` (its policy and visibility) and draws every state.
pub fn render_episode(
    config: &Config,
    scene: &Scene,
    models: &LearnedModels,
    estimator: Option<Arc<Estimator>>,
    width: u32,
) -> Result<Rendered, ExperimentError> {
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
        return Err(ExperimentError::Input(format!(
            "--width {width} is out of range: allowed {}..={} pixels",
            WIDTH_RANGE.0, WIDTH_RANGE.1
        )));
    }
    let mut env = Env::with_estimator(config.clone(), estimator);
    let visible = config.robot.visible;
    let observation = env.reset(scene, make_robot_policy(config.robot.policy, config, models), visible);
    let shot = |o: &crate::sim::env::Observation| Shot {
        time: o.time,
        robot: [o.robot.position.x, o.robot.position.y],
        robot_velocity: [o.robot.velocity.x, o.robot.velocity.y],
        robot_radius: o.robot.radius,
        humans: o.humans.iter().map(|h| ([h.position.x, h.position.y], h.radius)).collect(),
        empowerment: None,
        discomforted: Vec::new(),
    };
    let mut shots = vec![shot(&observation)];
    loop {
        let step = env.step();
        // The step scored the state it started from and measured the gaps over it.
        let values = env.scoring().values.clone();
        let last = shots.last_mut().expect("the first state is there");
        last.empowerment = (!values.is_empty()).then_some(values);
        last.discomforted = step
            .gaps
            .iter()
            .enumerate()
            .filter(|(_, g)| **g < config.env.discomfort_dist)
            .map(|(i, _)| i)
            .collect();
        shots.push(shot(&step.observation));
        if step.done {
            break;
        }
    }
    // The last state is not scored: it keeps the colours of the one before.
    if shots.len() >= 2 {
        let before = shots[shots.len() - 2].empowerment.clone();
        shots.last_mut().expect("two states").empowerment = before;
    }
    let extent = std::iter::once(&scene.robot)
        .chain(&scene.humans)
        .flat_map(|a| [a.position[0], a.position[1], a.goal[0], a.goal[1]])
        .fold(1.0f64, |m, v| m.max(v.abs()))
        + 1.0;
    let goals: Vec<[f64; 2]> = scene.humans.iter().map(|h| h.goal).collect();
    let height = width + LEGEND;
    let delay = (config.env.time_step * 100.0).round().clamp(2.0, 65535.0) as u16;
    let mut gif = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut gif, width as u16, height as u16, &[])
            .map_err(|e| ExperimentError::Io(format!("GIF: {e}")))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| ExperimentError::Io(format!("GIF: {e}")))?;
        let mut rgb = vec![255u8; (width * height * 3) as usize];
        for s in &shots {
            draw(&mut rgb, width, height, s, scene.robot.goal, &goals, extent, visible)?;
            let mut frame = gif::Frame::from_rgb_speed(width as u16, height as u16, &rgb, 10);
            frame.delay = delay;
            encoder.write_frame(&frame).map_err(|e| ExperimentError::Io(format!("GIF: {e}")))?;
        }
    }
    let outcome = env.outcome().map_or("running", |o| o.name());
    Ok(Rendered { gif, frames: shots.len(), steps: shots.len() - 1, outcome })
}

/// Pixels under the scene for the legend and the clock.
const LEGEND: u32 = 56;

fn colour([r, g, b]: [u8; 3]) -> RGBColor {
    RGBColor(r, g, b)
}

#[allow(clippy::too_many_arguments)]
fn draw(
    rgb: &mut [u8],
    width: u32,
    height: u32,
    s: &Shot,
    robot_goal: [f64; 2],
    goals: &[[f64; 2]],
    extent: f64,
    visible: bool,
) -> Result<(), ExperimentError> {
    super::figures::register_font();
    let failed = |e: String| ExperimentError::Io(format!("drawing a GIF frame: {e}"));
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    root.fill(&RGBColor(245, 245, 240)).map_err(|e| failed(format!("{e:?}")))?;
    let w = width as f64;
    let px = |p: [f64; 2]| -> (i32, i32) {
        (((p[0] / extent + 1.0) * w / 2.0) as i32, ((1.0 - p[1] / extent) * w / 2.0) as i32)
    };
    let metres = |m: f64| ((m / extent) * w / 2.0).max(2.0) as i32;
    // Goals: the humans' as small grey dots, the robot's as a red star-like cross.
    for g in goals {
        root.draw(&Circle::new(px(*g), 3, RGBColor(170, 170, 170).filled()))
            .map_err(|e| failed(format!("{e:?}")))?;
    }
    let (gx, gy) = px(robot_goal);
    for (a, b) in [((-6, -6), (6, 6)), ((-6, 6), (6, -6))] {
        root.draw(&PathElement::new(vec![(gx + a.0, gy + a.1), (gx + b.0, gy + b.1)], RED.stroke_width(3)))
            .map_err(|e| failed(format!("{e:?}")))?;
    }
    for (i, (p, r)) in s.humans.iter().enumerate() {
        let c = match &s.empowerment {
            Some(v) => colour(rgb8(v[i])),
            None => RGBColor(170, 170, 170),
        };
        let (x, y) = px(*p);
        root.draw(&Circle::new((x, y), metres(*r), c.filled())).map_err(|e| failed(format!("{e:?}")))?;
        if s.discomforted.contains(&i) {
            root.draw(&Circle::new((x, y), metres(*r) + 3, RGBColor(220, 30, 30).stroke_width(3)))
                .map_err(|e| failed(format!("{e:?}")))?;
        }
        root.draw(&Text::new(
            i.to_string(),
            (x + metres(*r), y - metres(*r) - 12),
            (super::figures::FONT, 14).into_font().color(&colour(human_rgb8(i))),
        ))
        .map_err(|e| failed(format!("{e:?}")))?;
    }
    let (x, y) = px(s.robot);
    let robot = colour(if visible { ROBOT_RGB8 } else { ROBOT_HIDDEN_RGB8 });
    root.draw(&Circle::new((x, y), metres(s.robot_radius), robot.filled()))
        .map_err(|e| failed(format!("{e:?}")))?;
    let speed = (s.robot_velocity[0].powi(2) + s.robot_velocity[1].powi(2)).sqrt();
    if speed > 1e-6 {
        let tip = px([
            s.robot[0] + s.robot_velocity[0] / speed * s.robot_radius,
            s.robot[1] + s.robot_velocity[1] / speed * s.robot_radius,
        ]);
        root.draw(&PathElement::new(vec![(x, y), tip], RED.stroke_width(3)))
            .map_err(|e| failed(format!("{e:?}")))?;
    }
    // The legend: the colour scale and its ends, and the clock.
    let top = width as i32 + 8;
    let bar = (width as i32 - 40).max(40);
    for k in 0..bar {
        let v = EMPOWERMENT_RANGE.0 + (EMPOWERMENT_RANGE.1 - EMPOWERMENT_RANGE.0) * k as f32 / bar as f32;
        root.draw(&Rectangle::new([(20 + k, top), (21 + k, top + 14)], colour(rgb8(v)).filled()))
            .map_err(|e| failed(format!("{e:?}")))?;
    }
    let (lo, hi) = EMPOWERMENT_RANGE;
    for (t, at) in [
        (format!("empowerment {lo:.0} nats (boxed in)"), (20, top + 18)),
        (format!("{hi:.0}+ (free)   t = {:.2} s", s.time), (width as i32 / 2 + 20, top + 18)),
    ] {
        root.draw(&Text::new(t, at, (super::figures::FONT, 13).into_font().color(&BLACK)))
            .map_err(|e| failed(format!("{e:?}")))?;
    }
    root.present().map_err(|e| failed(format!("{e:?}")))?;
    Ok(())
}

/// Writes `rendered`'s GIF to `out` atomically.
pub fn write_gif(out: &Path, rendered: &Rendered) -> Result<(), ExperimentError> {
    Ok(crate::store::write_atomic(out, &rendered.gif)?)
}
