//! Robot and human policies. The robot's policy sits behind [`RobotPolicy`], the seam the learned
//! policies (SARL, SAC) plug into; humans follow CrowdNav's ORCA (or Linear).

pub mod linear;
pub mod onnx_policy;
pub mod orca;
pub mod registry;
pub mod sac;
pub mod sac_network;
pub mod sarl;
pub mod sarl_network;

use bevy::math::DVec2;

use crate::config::{Config, RobotPolicyKind};

pub use linear::Linear;
pub use orca::OrcaRobot;
pub use registry::{LearnedModels, ModelDirs};

/// An agent's full state as CrowdNav's `FullState` (what the robot knows of itself).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FullState {
    pub position: DVec2,
    pub velocity: DVec2,
    pub radius: f64,
    pub goal: DVec2,
    pub v_pref: f64,
    pub theta: f64,
}

/// What anyone can see of an agent (CrowdNav's `ObservableState`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObservableState {
    pub position: DVec2,
    pub velocity: DVec2,
    pub radius: f64,
}

impl FullState {
    /// Within its own radius of its goal: the learned robots stop there.
    pub fn at_goal(&self) -> bool {
        (self.position - self.goal).length() < self.radius
    }
}

impl From<FullState> for ObservableState {
    fn from(s: FullState) -> Self {
        Self { position: s.position, velocity: s.velocity, radius: s.radius }
    }
}

/// What the robot's policy is given each step (CrowdNav's `JointState`).
#[derive(Clone, Copy, Debug)]
pub struct RobotObservation<'a> {
    pub robot: FullState,
    /// Every human, in the scene's order.
    pub humans: &'a [ObservableState],
    pub time_step: f64,
    pub global_time: f64,
    /// The humans' states after this step, when the simulation offers them (CrowdNav's
    /// `onestep_lookahead`, used by SARL's query_env form). Their actions do not depend on the
    /// robot's, so one lookahead serves every candidate action.
    pub human_next: Option<&'a [ObservableState]>,
    /// The scene's walls (empty on the open floor).
    pub walls: &'a crate::walls::Walls,
    /// Where the robot heads now: its goal, or past walls a point toward the next waypoint of its
    /// way, as far off as the way is long (`walls::route::Route::heading`).
    pub waypoint: DVec2,
}

impl RobotObservation<'_> {
    /// The robot's state with the waypoint as its goal: the frame a robot that follows its way
    /// observes and steers in.
    pub fn robot_heading_on(&self) -> FullState {
        FullState { goal: self.waypoint, ..self.robot }
    }
}

/// A robot policy: from the observation to the velocity the robot takes this step (holonomic).
pub trait RobotPolicy: Send + Sync {
    /// The policy's name as `eval --policy` spells it.
    fn name(&self) -> &'static str;
    /// The robot's velocity over the next step.
    fn act(&mut self, ob: &RobotObservation) -> DVec2;
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Why the last [`Self::act`] could not give a velocity (its velocity then was zero); the
    /// episode stops and the runner reports it.
    fn failure(&self) -> Option<String> {
        None
    }
}

/// No robot: the stand-in of the no-robot baseline world ([`crate::sim::Env::without_robot`]),
/// which leaves it out of every occupancy map and every human's sight. It never moves.
#[derive(Clone, Copy, Debug, Default)]
pub struct Absent;

impl RobotPolicy for Absent {
    fn name(&self) -> &'static str {
        "none"
    }

    fn act(&mut self, _: &RobotObservation) -> DVec2 {
        DVec2::ZERO
    }
}

/// Builds the robot `kind` drives (a learned one from `models`); the error says why it cannot.
pub fn make_robot_policy(
    kind: RobotPolicyKind,
    config: &Config,
    models: &LearnedModels,
) -> Result<Box<dyn RobotPolicy>, String> {
    models.robot(kind, config)
}
