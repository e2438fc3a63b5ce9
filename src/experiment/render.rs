//! `empowernav render`: one episode simulated headless and drawn as an animated GIF by
//! [`crate::picture::episode`], one frame per state from the start to the end (the visualiser's
//! "Save GIF" draws its kept steps with the same code).

use std::path::Path;
use std::sync::Arc;

use super::error::ExperimentError;
use crate::config::Config;
use crate::empowerment::Estimator;
pub use crate::picture::episode::WIDTH_RANGE;
use crate::picture::episode::{Body, Shot, episode_gif};
use crate::policy::{LearnedModels, make_robot_policy};
use crate::scenario::Scene;
use crate::sim::Env;

/// What a render produced.
pub struct Rendered {
    pub gif: Vec<u8>,
    pub frames: usize,
    pub steps: usize,
    pub outcome: &'static str,
}

/// Runs `scene` under `config` (its policy and visibility) and draws every state, the humans
/// coloured by `measure` on its own scale.
pub fn render_episode(
    config: &Config,
    scene: &Scene,
    models: &LearnedModels,
    estimator: Option<Arc<Estimator>>,
    width: u32,
    measure: crate::empowerment::Measure,
) -> Result<Rendered, ExperimentError> {
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
        return Err(ExperimentError::Input(format!(
            "--width {width} is out of range: allowed {}..={} pixels",
            WIDTH_RANGE.0, WIDTH_RANGE.1
        )));
    }
    let exact = measure.is_exact();
    let mut env = Env::with_estimator(config.clone(), crate::sim::Scorers { estimator, exact });
    let visible = config.robot.visible;
    let robot = make_robot_policy(config.robot.policy, config, models).map_err(ExperimentError::Model)?;
    let observation = env.reset(scene, robot, visible);
    let shot = |o: &crate::sim::env::Observation| Shot {
        time: o.time,
        robot: Some(Body::new(o.robot.position, o.robot.velocity, o.robot.radius)),
        humans: o.humans.iter().map(|h| Body::new(h.position, h.velocity, h.radius)).collect(),
        empowerment: vec![None; o.humans.len()],
        discomforted: Vec::new(),
    };
    let mut shots = vec![shot(&observation)];
    loop {
        let step = env.step();
        // The step scored the state it started from and measured the gaps over it.
        let scoring = env.scoring();
        let values = scoring.values_of(measure).unwrap_or_default();
        let last = shots.last_mut().expect("the first state is there");
        if !values.is_empty() {
            last.empowerment = values.into_iter().map(Some).collect();
        }
        last.discomforted = step
            .gaps
            .iter()
            .enumerate()
            .filter(|(_, g)| **g < config.env.discomfort_dist)
            .map(|(i, _)| i)
            .collect();
        shots.push(shot(&step.observation));
        if let Some(f) = env.policy_failure() {
            return Err(ExperimentError::Eval(super::eval::EvalError::Policy {
                policy: config.robot.policy.name().into(),
                case: 0,
                seed: scene.seed,
                step: f.step,
                why: f.why.clone(),
            }));
        }
        if step.done {
            break;
        }
    }
    // The last state is not scored: it keeps the colours of the one before.
    if shots.len() >= 2 {
        let before = shots[shots.len() - 2].empowerment.clone();
        shots.last_mut().expect("two states").empowerment = before;
    }
    let gif = episode_gif(scene, &shots, visible, config.env.time_step, width, measure.scale())
        .map_err(|e| ExperimentError::Io(e.to_string()))?;
    let outcome = env.outcome().map_or("running", |o| o.name());
    Ok(Rendered { gif, frames: shots.len(), steps: shots.len() - 1, outcome })
}

/// Writes `rendered`'s GIF to `out` atomically.
pub fn write_gif(out: &Path, rendered: &Rendered) -> Result<(), ExperimentError> {
    Ok(crate::store::write_atomic(out, &rendered.gif)?)
}
