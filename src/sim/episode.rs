//! Spawning a scene and running whole episodes on a headless app.

use std::sync::Arc;

use bevy::math::DVec2;
use bevy::prelude::*;

use super::components::*;
use super::resources::*;
use super::{SimStep, headless_app, scored_app};
use crate::config::Config;
use crate::empowerment::{Estimator, Scoring, ScoringPlugin};
use crate::metrics::{EpisodeMetrics, EpisodeSummary, mean_empowerment};
use crate::policy::RobotPolicy;
use crate::scenario::{AgentInit, Scene};

/// Replaces every agent in the world by the scene's and resets the clock and the episode.
pub fn spawn_scene(world: &mut World, scene: &Scene, policy: Box<dyn RobotPolicy>, visible: bool) {
    let agents: Vec<Entity> =
        world.query_filtered::<Entity, Or<(With<Human>, With<Robot>)>>().iter(world).collect();
    for entity in agents {
        world.despawn(entity);
    }
    let agent = |a: &AgentInit| {
        (
            Position(DVec2::from_array(a.position)),
            Velocity(DVec2::from_array(a.velocity)),
            Goal(DVec2::from_array(a.goal)),
            Radius(a.radius),
            PrefSpeed(a.v_pref),
            Heading(a.theta),
            Action::default(),
        )
    };
    world.spawn((Robot, agent(&scene.robot), Visible(visible), RobotBrain(policy)));
    for (index, human) in scene.humans.iter().enumerate() {
        world.spawn((Human { index }, agent(human), ReachedGoal(None)));
    }
    *world.resource_mut::<SimClock>() = SimClock::default();
    if let Some(mut scoring) = world.get_resource_mut::<Scoring>() {
        scoring.reset(scene.seed);
    }
    *world.resource_mut::<Episode>() =
        Episode { outcome: None, metrics: EpisodeMetrics::new(scene.humans.len()) };
}

/// One finished episode.
#[derive(Clone, Debug)]
pub struct EpisodeResult {
    pub summary: EpisodeSummary,
    /// The step-by-step metrics (gaps per human per step).
    pub metrics: EpisodeMetrics,
    /// When each human first reached its goal.
    pub human_times: Vec<Option<f64>>,
}

/// A headless world that runs episodes one after another (one per thread).
pub struct EpisodeRunner {
    pub app: App,
}

impl EpisodeRunner {
    pub fn new(config: Config) -> Self {
        Self { app: headless_app(config) }
    }

    /// A runner that makes `map`-shaped occupancy maps each step but scores nothing.
    pub fn with_map(config: Config, map: crate::empowerment::OccupancyMapConfig) -> Self {
        Self { app: scored_app(config, ScoringPlugin { map, estimator: None }) }
    }

    /// A runner whose humans are scored by `estimator` each step.
    pub fn with_estimator(config: Config, estimator: Option<Arc<Estimator>>) -> Self {
        let map = estimator.as_ref().map(|e| e.config.map.clone()).unwrap_or_default();
        Self { app: scored_app(config, ScoringPlugin { map, estimator }) }
    }

    pub fn world(&mut self) -> &mut World {
        self.app.world_mut()
    }

    /// Runs one step of the schedule.
    pub fn step(&mut self) {
        self.app.world_mut().run_schedule(SimStep);
    }

    /// Runs the scene until it ends (the time limit always ends it).
    pub fn run(&mut self, scene: &Scene, mut policy: Box<dyn RobotPolicy>, visible: bool) -> EpisodeResult {
        policy.reset();
        spawn_scene(self.world(), scene, policy, visible);
        while !self.world().resource::<Episode>().is_done() {
            self.step();
        }
        self.result()
    }

    /// The episode's result so far.
    pub fn result(&mut self) -> EpisodeResult {
        let world = self.app.world_mut();
        let thresholds = world.resource::<SimConfig>().thresholds;
        let episode = world.resource::<Episode>().clone();
        let mut times: Vec<(usize, Option<f64>)> =
            world.query::<(&Human, &ReachedGoal)>().iter(world).map(|(h, r)| (h.index, r.0)).collect();
        times.sort_by_key(|&(i, _)| i);
        let human_times: Vec<Option<f64>> = times.into_iter().map(|(_, t)| t).collect();
        let mut summary = episode.metrics.finish(&thresholds);
        summary.mean_empowerment = mean_empowerment(
            &episode.metrics.empowerment,
            episode.metrics.humans,
            &human_times,
            thresholds.time_step,
        );
        EpisodeResult { summary, metrics: episode.metrics, human_times }
    }
}
