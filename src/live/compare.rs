//! Compare mode without rendering: 2 to 4 panes, each a robot policy or no robot (the baseline
//! world), on one scene, stepped in lockstep; every step of every pane is kept, so a timeline can
//! scrub back and forth, and the worst moments (a human's largest one-step empowerment drops) can be
//! found. The panes' worlds always run at the head of the timeline: scrubbing moves a cursor over
//! what was kept, and playing on from a scrubbed step replays the kept steps before simulating new
//! ones, so it shows exactly what an uninterrupted run shows.

use super::measure::Measuring;
use super::timeline::{self, Frame, Moment};
use crate::config::{Config, RobotPolicyKind};
use crate::empowerment::Measure;
use crate::policy::make_robot_policy;
use crate::scenario::Scene;
use crate::sim::Env;

/// Fewest and most panes.
pub const PANES: (usize, usize) = (2, 4);

/// What drives a pane's robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaneRobot {
    Policy(RobotPolicyKind),
    /// No robot at all: the crowd alone (absent, not only invisible).
    None,
}

impl PaneRobot {
    pub fn name(self) -> &'static str {
        match self {
            Self::Policy(p) => p.name(),
            Self::None => "none",
        }
    }

    /// A policy's name (`orca`, `sarl`, `onnx:mine`: one the registry knows) or `none`.
    pub fn parse(s: &str) -> Option<Self> {
        if s == "none" {
            return Some(Self::None);
        }
        crate::policy::registry::parse(s).map(Self::Policy)
    }

    /// `--compare orca,sarl,none`: 2 to 4 distinct panes.
    pub fn parse_list(s: &str) -> Result<Vec<Self>, String> {
        let kinds = crate::policy::registry::kinds();
        let names = kinds.iter().map(|k| k.name()).chain(["none"]).collect::<Vec<_>>().join(", ");
        let mut panes = Vec::new();
        for part in s.split(',').map(str::trim) {
            let pane =
                Self::parse(part).ok_or_else(|| format!("--compare {s}: `{part}` is not one of {names}"))?;
            if panes.contains(&pane) {
                return Err(format!("--compare {s}: `{part}` is named twice; each pane once"));
            }
            panes.push(pane);
        }
        if !(PANES.0..=PANES.1).contains(&panes.len()) {
            return Err(format!(
                "--compare {s}: {} panes; allowed {}..={} of {names}, comma-separated",
                panes.len(),
                PANES.0,
                PANES.1
            ));
        }
        Ok(panes)
    }
}

/// A pane: its world and what it showed so far.
pub struct Pane {
    pub robot: PaneRobot,
    env: Env,
    /// One frame per step, from the start.
    pub frames: Vec<Frame>,
}

impl Pane {
    /// The frame shown at step `k` (a pane that has ended holds its last frame).
    pub fn frame(&self, k: usize) -> &Frame {
        &self.frames[k.min(self.frames.len() - 1)]
    }

    pub fn is_done(&self) -> bool {
        self.frames.last().is_some_and(|f| f.outcome.is_some())
    }
}

/// Why compare mode cannot open.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error("{0}")]
    Panes(String),
    #[error("{policy} is unavailable: {problem}")]
    Unavailable { policy: &'static str, problem: String },
}

/// Compare mode: the panes, their shared timeline's cursor, and its one play / pause / speed
/// control.
pub struct Compare {
    pub panes: Vec<Pane>,
    pub scene: Scene,
    pub time_step: f64,
    /// The step shown (<= the head, the last kept step).
    pub cursor: usize,
    pub playing: bool,
    /// x real time, in [`super::SPEED_RANGE`].
    pub speed: f64,
    clock: super::StepClock,
    measuring: Measuring,
}

impl Compare {
    /// Opens `robots` on `scene` under `config` (its visibility, its crowd). Each pane's world
    /// measures its humans as the live view does: every measure `models` has, and the exact
    /// references.
    pub fn new(
        config: &Config,
        robots: &[PaneRobot],
        scene: &Scene,
        models: &super::LiveModels,
    ) -> Result<Self, CompareError> {
        if !(PANES.0..=PANES.1).contains(&robots.len()) {
            return Err(CompareError::Panes(format!(
                "{} panes; allowed {}..={}",
                robots.len(),
                PANES.0,
                PANES.1
            )));
        }
        let estimator = models.paper(!scene.obstacles.is_empty()).cloned();
        let scorers = crate::sim::Scorers { estimator, exact: true };
        let mut panes = Vec::new();
        for &robot in robots {
            let mut env = match robot {
                PaneRobot::None => Env::without_robot(config.clone(), scorers.clone()),
                PaneRobot::Policy(_) => Env::with_estimator(config.clone(), scorers.clone()),
            };
            let policy = match robot {
                PaneRobot::None => Box::new(crate::policy::Absent) as Box<dyn crate::policy::RobotPolicy>,
                PaneRobot::Policy(p) => {
                    let mut c = config.clone();
                    c.robot.policy = p;
                    make_robot_policy(p, &c, &models.models)
                        .map_err(|problem| CompareError::Unavailable { policy: p.name(), problem })?
                }
            };
            let visible = robot != PaneRobot::None && config.robot.visible;
            // The panes' humans are estimated together, in one forward pass (`simulate`).
            env.defer_estimates();
            let observation = env.reset(scene, policy, visible);
            let frame = Frame::unscored(&observation, robot != PaneRobot::None, None);
            panes.push(Pane { robot, env, frames: vec![frame] });
        }
        let mut compare = Self {
            panes,
            scene: scene.clone(),
            time_step: config.env.time_step,
            cursor: 0,
            playing: true,
            speed: 1.0,
            clock: Default::default(),
            measuring: Measuring { stochastic: models.stochastic.clone() },
        };
        // A step's values are known once the step after it has run: keep one step ahead.
        compare.simulate();
        Ok(compare)
    }

    /// The last step that can be shown: every pane's values there are known (the world runs one
    /// step ahead of it until every episode has ended).
    pub fn head(&self) -> usize {
        let last = self.panes.iter().map(|p| p.frames.len() - 1).max().unwrap_or(0);
        if self.is_done() { last } else { last.saturating_sub(1) }
    }

    /// Every pane's episode has ended.
    pub fn is_done(&self) -> bool {
        self.panes.iter().all(Pane::is_done)
    }

    /// Advances every pane still running by one step (lockstep), keeping the frames.
    fn simulate(&mut self) {
        let steps: Vec<Option<crate::sim::env::Step>> =
            self.panes.iter_mut().map(|pane| (!pane.is_done()).then(|| pane.env.step())).collect();
        let mut stepped: Vec<&mut Env> =
            self.panes.iter_mut().zip(&steps).filter(|(_, s)| s.is_some()).map(|(p, _)| &mut p.env).collect();
        crate::sim::env::estimate_together(&mut stepped);
        for (pane, step) in self.panes.iter_mut().zip(steps) {
            let Some(step) = step else { continue };
            let (gaps, done, observation) = (step.gaps, step.done, step.observation);
            let k = pane.frames.len();
            let last = pane.frames.last_mut().expect("a pane has its first frame");
            // The step scored the state it started from and measured the gaps over it.
            last.score(pane.env.world(), &self.measuring, self.scene.seed, k, &gaps);
            let outcome = if done { pane.env.outcome() } else { None };
            pane.frames.push(Frame::unscored(&observation, pane.robot != PaneRobot::None, outcome));
        }
    }

    /// One step forward: the next kept step if the cursor is behind the head, else a new one.
    /// False once every episode has ended and the cursor is at the head.
    pub fn step_forward(&mut self) -> bool {
        if self.cursor < self.head() {
            self.cursor += 1;
            return true;
        }
        if self.is_done() {
            return false;
        }
        self.simulate();
        self.cursor = self.head();
        true
    }

    /// One step back (none before the start).
    pub fn step_back(&mut self) {
        self.cursor = self.cursor.saturating_sub(1);
    }

    /// Moves the cursor to step `k`, simulating up to it if it lies ahead (or to the end).
    pub fn seek(&mut self, k: usize) {
        while self.head() < k && !self.is_done() {
            self.simulate();
        }
        self.cursor = k.min(self.head());
    }

    /// The pane humans are compared with: the no-robot pane, else the first.
    pub fn reference(&self) -> usize {
        self.panes.iter().position(|p| p.robot == PaneRobot::None).unwrap_or(0)
    }

    /// Human `human`'s value of `m` in `pane` at step `k` minus the reference pane's (negative:
    /// fewer options than there); none for the reference pane itself or where either is not known.
    pub fn difference(&self, pane: usize, human: usize, k: usize, m: Measure) -> Option<f32> {
        let reference = self.reference();
        if pane == reference {
            return None;
        }
        let value = |p: usize| self.panes[p].frames.get(k)?.value(human, m);
        Some(value(pane)? - value(reference)?)
    }

    /// The `n` largest one-step drops of a human's value of `m` over every pane's kept steps
    /// (largest first; ties in pane, human, step order).
    pub fn worst_moments(&self, n: usize, m: Measure) -> Vec<Moment> {
        let panes = self.panes.iter().enumerate();
        timeline::rank_moments(panes.flat_map(|(p, pane)| timeline::drops(p, &pane.frames, m)).collect(), n)
    }

    /// Advances the cursor by `real_seconds` of wall time at the playback speed (new steps are
    /// simulated once the cursor reaches the head); stops playing at the end.
    pub fn advance(&mut self, real_seconds: f64) {
        if !self.playing {
            return;
        }
        self.speed = self.speed.clamp(super::SPEED_RANGE.0, super::SPEED_RANGE.1);
        let mut clock = std::mem::take(&mut self.clock);
        self.playing = clock.play(real_seconds, self.speed, self.time_step, || self.step_forward());
        self.clock = clock;
    }
}

/// Compare mode, when open (beside the live session, which pauses meanwhile): a plain resource,
/// as each pane's `Env` holds its own `World` and is `Send`.
#[derive(bevy::prelude::Resource, Default)]
pub struct CompareMode(pub Option<Compare>);
