//! Compare mode without rendering: 2 to 4 panes, each a robot policy or no robot (the baseline
//! world), on one scene, stepped in lockstep; every step of every pane is kept, so a timeline can
//! scrub back and forth, and the worst moments (a human's largest one-step empowerment drops) can be
//! found. The panes' worlds always run at the head of the timeline: scrubbing moves a cursor over
//! what was kept, and playing on from a scrubbed step replays the kept steps before simulating new
//! ones, so it shows exactly what an uninterrupted run shows.

use std::sync::Arc;

use crate::config::{Config, RobotPolicyKind};
use crate::empowerment::Estimator;
use crate::metrics::Outcome;
use crate::policy::{LearnedModels, make_robot_policy};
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

/// One agent as drawn at one step (the picture module's, so a kept step draws into a GIF).
pub type AgentFrame = crate::picture::episode::Body;

/// One pane at one step: the state at `time`, each human's E_hat of that state (none once the
/// episode has ended: the last state is not scored) and its gap to the robot over the next step.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub time: f64,
    /// None in the no-robot pane.
    pub robot: Option<AgentFrame>,
    pub humans: Vec<AgentFrame>,
    pub empowerment: Option<Vec<f32>>,
    pub gaps: Option<Vec<f64>>,
    /// Each human's occupancy map of that state (`[humans, map len]`) and v_max, for the
    /// teaching view.
    pub maps: Option<(Vec<f32>, Vec<f32>)>,
    /// Set on the pane's last frame.
    pub outcome: Option<Outcome>,
}

impl Frame {
    /// The state `o` shows, before the step from it scores it (`with_robot`: false in the no-robot
    /// pane).
    fn unscored(o: &crate::sim::env::Observation, with_robot: bool, outcome: Option<Outcome>) -> Self {
        let (robot, humans) = bodies_of(o);
        Self {
            time: o.time,
            robot: with_robot.then_some(robot),
            humans,
            empowerment: None,
            gaps: None,
            maps: None,
            outcome,
        }
    }
}

/// The robot's and the humans' bodies in an observation, as frames keep them.
pub fn bodies_of(o: &crate::sim::env::Observation) -> (AgentFrame, Vec<AgentFrame>) {
    let body = |p: bevy::math::DVec2, v: bevy::math::DVec2, r: f64| AgentFrame::new(p, v, r);
    let humans = o.humans.iter().map(|h| body(h.position, h.velocity, h.radius)).collect();
    (body(o.robot.position, o.robot.velocity, o.robot.radius), humans)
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

/// A largest one-step drop of one human's empowerment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moment {
    pub pane: usize,
    pub human: usize,
    /// The step whose value is lower than the step before's.
    pub step: usize,
    pub time: f64,
    /// E_hat(step - 1) - E_hat(step), nats (> 0).
    pub drop: f32,
    /// The human's distance to the robot's body at that step (none in the no-robot pane).
    pub distance: Option<f64>,
}

/// The `n` largest drops of `moments`, largest first (ties in pane, human, step order): the one
/// ranking of compare mode's and the live view's worst moments.
pub fn rank_moments(mut moments: Vec<Moment>, n: usize) -> Vec<Moment> {
    moments.sort_by(|a, b| {
        b.drop.total_cmp(&a.drop).then((a.pane, a.human, a.step).cmp(&(b.pane, b.human, b.step)))
    });
    moments.truncate(n);
    moments
}

/// A human's distance to the robot's body (m).
/// A kept step of a timeline, as the worst moments read it (the live view's and compare mode's).
pub trait KeptStep {
    fn time(&self) -> f64;
    /// Human `h`'s shown value at this step (none where not scored).
    fn value(&self, h: usize) -> Option<f32>;
    fn humans(&self) -> &[AgentFrame];
    /// The robot here (none in the no-robot pane).
    fn robot(&self) -> Option<&AgentFrame>;
}

impl KeptStep for Frame {
    fn time(&self) -> f64 {
        self.time
    }

    fn value(&self, h: usize) -> Option<f32> {
        self.empowerment.as_ref()?.get(h).copied()
    }

    fn humans(&self) -> &[AgentFrame] {
        &self.humans
    }

    fn robot(&self) -> Option<&AgentFrame> {
        self.robot.as_ref()
    }
}

/// Every one-step drop of a human's value over one pane's kept steps, unranked.
pub fn drops<F: KeptStep>(pane: usize, frames: &[F]) -> Vec<Moment> {
    let mut moments = Vec::new();
    for (k, pair) in frames.windows(2).enumerate() {
        let (before, now) = (&pair[0], &pair[1]);
        for h in 0..now.humans().len() {
            if let (Some(b), Some(a)) = (before.value(h), now.value(h))
                && b > a
            {
                let distance = now.robot().map(|r| distance_to(r, &now.humans()[h]));
                moments.push(Moment { pane, human: h, step: k + 1, time: now.time(), drop: b - a, distance });
            }
        }
    }
    moments
}

pub fn distance_to(robot: &AgentFrame, human: &AgentFrame) -> f64 {
    let (x, r) = (human.position, robot.position);
    ((x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2)).sqrt() - robot.radius - human.radius
}

/// Why compare mode cannot open.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error("{0}")]
    Panes(String),
    #[error("{policy} is unavailable: {problem}")]
    Unavailable { policy: &'static str, problem: String },
}

/// The panes, their shared timeline and its cursor.
pub struct Compare {
    pub panes: Vec<Pane>,
    pub scene: Scene,
    pub time_step: f64,
    /// The step shown (<= the head, the last kept step).
    pub cursor: usize,
}

impl Compare {
    /// Opens `robots` on `scene` under `config` (its visibility, its crowd). Each pane's world
    /// scores its humans with `estimator`.
    pub fn new(
        config: &Config,
        robots: &[PaneRobot],
        scene: &Scene,
        models: &LearnedModels,
        estimator: Option<Arc<Estimator>>,
    ) -> Result<Self, CompareError> {
        if !(PANES.0..=PANES.1).contains(&robots.len()) {
            return Err(CompareError::Panes(format!(
                "{} panes; allowed {}..={}",
                robots.len(),
                PANES.0,
                PANES.1
            )));
        }
        let mut panes = Vec::new();
        for &robot in robots {
            let mut env = match robot {
                PaneRobot::None => Env::without_robot(config.clone(), estimator.clone()),
                PaneRobot::Policy(_) => Env::with_estimator(config.clone(), estimator.clone()),
            };
            let policy = match robot {
                PaneRobot::None => Box::new(crate::policy::Absent) as Box<dyn crate::policy::RobotPolicy>,
                PaneRobot::Policy(p) => {
                    let mut c = config.clone();
                    c.robot.policy = p;
                    make_robot_policy(p, &c, models)
                        .map_err(|problem| CompareError::Unavailable { policy: p.name(), problem })?
                }
            };
            let visible = robot != PaneRobot::None && config.robot.visible;
            let observation = env.reset(scene, policy, visible);
            let frame = Frame::unscored(&observation, robot != PaneRobot::None, None);
            panes.push(Pane { robot, env, frames: vec![frame] });
        }
        let mut compare = Self { panes, scene: scene.clone(), time_step: config.env.time_step, cursor: 0 };
        // A step's E_hat is known once the step after it has run: keep one step ahead.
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
        for pane in &mut self.panes {
            if pane.is_done() {
                continue;
            }
            let step = pane.env.step();
            let scoring = pane.env.scoring();
            let values = scoring.values.clone();
            let maps = (!scoring.maps.is_empty()).then(|| (scoring.maps.clone(), scoring.v_max.clone()));
            let last = pane.frames.last_mut().expect("a pane has its first frame");
            // The step scored the state it started from and measured the gaps over it.
            last.empowerment = (!values.is_empty()).then_some(values);
            last.maps = maps;
            last.gaps = Some(step.gaps.clone());
            let outcome = if step.done { pane.env.outcome() } else { None };
            pane.frames.push(Frame::unscored(&step.observation, pane.robot != PaneRobot::None, outcome));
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

    /// Human `human`'s E_hat in `pane` at step `k` minus the reference pane's (negative: fewer
    /// options than there); none for the reference pane itself or where either is not scored.
    pub fn difference(&self, pane: usize, human: usize, k: usize) -> Option<f32> {
        let reference = self.reference();
        if pane == reference {
            return None;
        }
        let value = |p: usize| -> Option<f32> {
            self.panes[p].frames.get(k)?.empowerment.as_ref()?.get(human).copied()
        };
        Some(value(pane)? - value(reference)?)
    }

    /// The `n` largest one-step drops of a human's E_hat over every pane's kept steps (largest
    /// first; ties in pane, human, step order).
    pub fn worst_moments(&self, n: usize) -> Vec<Moment> {
        let moments = self.panes.iter().enumerate().flat_map(|(p, pane)| drops(p, &pane.frames)).collect();
        rank_moments(moments, n)
    }

    /// Each pane's mean E_hat over its humans at each kept step (NaN where not scored).
    pub fn mean_series(&self, pane: usize) -> Vec<f64> {
        self.panes[pane]
            .frames
            .iter()
            .map(|f| match &f.empowerment {
                Some(v) if !v.is_empty() => v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64,
                _ => f64::NAN,
            })
            .collect()
    }

    /// One human's E_hat at each kept step of `pane` (NaN where not scored).
    pub fn human_series(&self, pane: usize, human: usize) -> Vec<f64> {
        self.panes[pane]
            .frames
            .iter()
            .map(|f| f.empowerment.as_ref().and_then(|v| v.get(human)).map_or(f64::NAN, |&x| f64::from(x)))
            .collect()
    }
}

/// Compare mode as the visualiser runs it: the panes and their one play / pause / speed control.
pub struct CompareSession {
    pub compare: Compare,
    pub playing: bool,
    /// x real time, in [`super::SPEED_RANGE`].
    pub speed: f64,
    clock: super::StepClock,
}

impl CompareSession {
    pub fn new(compare: Compare) -> Self {
        Self { compare, playing: true, speed: 1.0, clock: Default::default() }
    }

    /// Advances the cursor by `real_seconds` of wall time at the playback speed (new steps are
    /// simulated once the cursor reaches the head); stops playing at the end.
    pub fn advance(&mut self, real_seconds: f64) {
        if !self.playing {
            return;
        }
        self.speed = self.speed.clamp(super::SPEED_RANGE.0, super::SPEED_RANGE.1);
        let dt = self.compare.time_step;
        self.clock.add(real_seconds, self.speed, dt);
        while self.clock.take(dt) {
            if !self.compare.step_forward() {
                self.playing = false;
                self.clock.reset();
                break;
            }
        }
    }
}

/// Compare mode, when open (beside the live session, which pauses meanwhile): a plain resource,
/// as each pane's `Env` holds its own `World` and is `Send`.
#[derive(bevy::prelude::Resource, Default)]
pub struct CompareMode(pub Option<CompareSession>);
