//! The simulation's resources: configuration, clock, the step's snapshot and judgement.

use std::sync::Arc;

use bevy::math::DVec2;
use bevy::prelude::*;

use crate::config::Config;
use crate::metrics::{EpisodeMetrics, MetricThresholds, Outcome, StepEvent};
use crate::orca::crowdnav::CrowdNavOrcaParams;
use crate::policy::{FullState, ObservableState};

/// The configuration the world runs under.
#[derive(Resource, Clone, Debug)]
pub struct SimConfig {
    pub config: Config,
    /// The humans' ORCA parameters (no safety space).
    pub human_orca: CrowdNavOrcaParams,
    pub thresholds: MetricThresholds,
}

impl SimConfig {
    pub fn new(config: Config) -> Self {
        let human_orca = crate::policy::orca::orca_params(&config, 0.0);
        let thresholds = MetricThresholds {
            discomfort_dist: config.env.discomfort_dist,
            intimate_dist: config.metrics.intimate_dist,
            personal_dist: config.metrics.personal_dist,
            gamma: config.env.gamma,
            time_step: config.env.time_step,
            time_limit: config.env.time_limit,
            robot_v_pref: config.robot.v_pref,
        };
        Self { config, human_orca, thresholds }
    }
}

/// The scene's walls (none on the open floor), replaced by every reset.
#[derive(Resource, Clone, Debug, Default)]
pub struct SceneWalls(pub Arc<crate::walls::Walls>);

/// The robot's way past the scene's walls to its goal (none on the open floor, or where no way
/// joins them), rebuilt by every reset.
#[derive(Resource, Clone, Default)]
pub struct RobotRoute(pub Option<Arc<crate::walls::route::Route>>);

impl RobotRoute {
    /// Where a robot in state `robot` heads now: its goal, or past `walls` toward its next
    /// waypoint ([`crate::walls::route::Route::heading`]).
    pub fn waypoint(&self, walls: &crate::walls::Walls, robot: &FullState) -> DVec2 {
        self.0.as_ref().map_or(robot.goal, |route| route.heading(walls, robot.position))
    }

    /// How far a robot at `p` is from `goal` along its way past `walls` (straight on the open
    /// floor).
    pub fn distance(&self, walls: &crate::walls::Walls, p: DVec2, goal: DVec2) -> f64 {
        self.0.as_ref().map_or((goal - p).length(), |route| route.distance(walls, p))
    }
}

/// Simulated time: CrowdNav's `global_time` and the number of steps taken.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct SimClock {
    pub global_time: f64,
    pub step: usize,
}

/// The state at the start of the step, gathered once in the sense phase.
#[derive(Resource, Clone, Debug, Default)]
pub struct Snapshot {
    pub robot: FullState,
    pub robot_visible: bool,
    /// Humans in index order.
    pub humans: Vec<FullState>,
    /// The same, as others see them.
    pub human_observables: Vec<ObservableState>,
}

/// This step's judgement (CrowdNav's reward and info), and each human's gap to the robot.
#[derive(Resource, Clone, Debug)]
pub struct StepJudgement {
    pub reward: f64,
    pub event: StepEvent,
    /// Per human: the smallest gap between bodies over the step.
    pub gaps: Vec<f64>,
}

impl Default for StepJudgement {
    fn default() -> Self {
        Self { reward: 0.0, event: StepEvent::Nothing, gaps: Vec::new() }
    }
}

/// The episode in progress.
#[derive(Resource, Clone, Debug, Default)]
pub struct Episode {
    /// Set on the terminal step.
    pub outcome: Option<Outcome>,
    pub metrics: EpisodeMetrics,
    /// Set where the robot's policy could not give a velocity (an ONNX graph's NaN action): the
    /// episode stops there, and every runner reports it as an error, never as a quiet stop.
    pub policy_failure: Option<PolicyFailure>,
}

/// Why and at which step the robot's policy could not act.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicyFailure {
    pub step: usize,
    pub why: String,
}

impl Episode {
    pub fn is_done(&self) -> bool {
        self.outcome.is_some() || self.policy_failure.is_some()
    }
}
