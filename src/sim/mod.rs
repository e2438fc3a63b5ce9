//! The simulation as a bevy ECS: humans and the robot are entities, one step is the [`SimStep`]
//! schedule, a fixed chain sense -> act -> judge -> move -> score (the score phase puts each
//! human's empowerment on it, [`scoring`]). Everything drives it through the environment API
//! ([`env`]: [`Env`] for a headless world, the `*_world` functions for the visualiser's).

pub mod components;
pub mod env;
pub mod resources;
pub mod scoring;
pub mod systems;

use bevy::ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use bevy::prelude::*;

pub use components::*;
pub use env::{Env, EpisodeResult, Observation, Step};
pub use resources::*;
pub use scoring::{Empowerment, Scorers, Scoring, ScoringPlugin, TransitionLog};

/// One simulation step. Run it with `world.run_schedule(SimStep)`.
#[derive(ScheduleLabel, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SimStep;

/// The phases of a step, in order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepSet {
    /// Snapshot the state at the start of the step.
    Sense,
    /// Every agent chooses its velocity from the snapshot (nothing moves yet).
    Act,
    /// Collision, goal, timeout, danger: CrowdNav's outcome and reward.
    Judge,
    /// Apply every action at once.
    Move,
    /// Metrics (and, later, empowerment) of the step.
    Score,
}

/// The world, its clock, and the step schedule with the sense, judge and move systems.
pub struct SimPlugin {
    pub config: crate::config::Config,
}

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        let mut schedule = Schedule::new(SimStep);
        // Small systems over a few dozen entities: threads would cost more than they save, and
        // episodes already run in parallel one world per thread.
        schedule.set_executor(SingleThreadedExecutor::new());
        let agents = env::AgentQuery::new(app.world_mut());
        app.add_schedule(schedule)
            .insert_resource(agents)
            .insert_resource(SimConfig::new(self.config.clone()))
            .init_resource::<SimClock>()
            .init_resource::<SceneWalls>()
            .init_resource::<RobotRoute>()
            .init_resource::<Snapshot>()
            .init_resource::<StepJudgement>()
            .init_resource::<Episode>()
            .configure_sets(
                SimStep,
                (StepSet::Sense, StepSet::Act, StepSet::Judge, StepSet::Move, StepSet::Score).chain(),
            )
            .add_systems(SimStep, systems::sense_system.in_set(StepSet::Sense))
            .add_systems(SimStep, systems::judge_system.in_set(StepSet::Judge))
            .add_systems(SimStep, systems::move_system.in_set(StepSet::Move));
    }
}

/// Humans' and the robot's policies (the act phase).
pub struct PolicyPlugin;

impl Plugin for PolicyPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<systems::HumanOrcaScratch>().add_systems(
            SimStep,
            // The robot acts after the humans, so a lookahead policy can see their next states.
            (systems::human_act_system, systems::robot_act_system).chain().in_set(StepSet::Act),
        );
    }
}

/// Per-step metrics (the score phase).
pub struct MetricsPlugin;

impl Plugin for MetricsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(SimStep, systems::metrics_system.in_set(StepSet::Score));
    }
}
