//! The environment API: everything that drives episodes (evaluation, the experiment, training, the
//! live session and the GUI) resets and steps the world through these functions, never by editing
//! the episode's resources. [`Env`] owns a headless world; the `*_world` functions act on any
//! world the sim plugins were added to (the visualiser's, whose entities are drawn).

use bevy::math::DVec2;
use bevy::prelude::*;

use super::components::*;
use super::resources::*;
use super::scoring::{Scorers, Scoring, ScoringPlugin, TransitionLog};
use super::{MetricsPlugin, PolicyPlugin, SimPlugin, SimStep};
use crate::config::Config;
use crate::empowerment::Estimator;
use crate::empowerment::OccupancyMapConfig;
use crate::empowerment::inference::EstimateBatch;
use crate::metrics::{
    EpisodeMetrics, EpisodeSummary, Outcome, StepEvent, mean_empowerment, mean_over_scored,
};
use crate::policy::{FullState, ObservableState, RobotPolicy};
use crate::scenario::{AgentInit, Scene};
use std::sync::Arc;

/// What the robot knows after a reset or a step: its own full state and every human's
/// observable state (index order), at simulated time `time`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Observation {
    pub robot: FullState,
    pub humans: Vec<ObservableState>,
    pub time: f64,
    /// Where the robot heads: its goal, or past walls the next waypoint of its way
    /// ([`super::RobotRoute`]).
    pub waypoint: DVec2,
}

/// One step's result, CrowdNav's `(ob, reward, done, info)`.
#[derive(Clone, Debug)]
pub struct Step {
    /// The state after the step.
    pub observation: Observation,
    pub reward: f64,
    /// CrowdNav's info. Under `CollisionRule::Continue` a collision is reported here and the
    /// episode goes on.
    pub event: StepEvent,
    /// The velocity the robot took over the step.
    pub action: DVec2,
    /// Per human: the smallest gap between its body and the robot's over the step.
    pub gaps: Vec<f64>,
    /// The episode has ended (its outcome is [`Env::outcome`]).
    pub done: bool,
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

/// A headless world and its step schedule: simulation, policies, metrics and scoring. It holds
/// the world the plugins built, not their `App` (whose runner is not `Send`), so worlds can step on
/// other threads (the Python package's vector env steps them in parallel).
pub struct Env {
    world: World,
    /// The step schedule ([`SimStep`]), kept out of the world's `Schedules`: `run_schedule` takes
    /// it out and puts it back at every step, a tenth of an unscored step (callgrind).
    schedule: Schedule,
}

impl Env {
    /// A world that scores nothing (no occupancy maps, no empowerment).
    pub fn new(config: Config) -> Self {
        Self::with_estimator(config, None)
    }

    /// A world whose humans are scored each step by `scorers` (an estimator, the exact references;
    /// none: nothing is scored).
    pub fn with_estimator(config: Config, scorers: impl Into<Scorers>) -> Self {
        let scorers = scorers.into();
        let map = scorers.estimator.as_ref().map(|e| e.config.map.clone()).unwrap_or_default();
        Self::with_scoring(config, ScoringPlugin { map, scorers, robot_present: true })
    }

    /// The no-robot world of the baseline: the same humans with the robot absent, not only
    /// invisible: out of every occupancy map and every human's sight, and no collision of its ends
    /// the episode, which runs to the time limit ([`Self::run_without_robot`]).
    pub fn without_robot(mut config: Config, scorers: impl Into<Scorers>) -> Self {
        config.env.collision = crate::config::CollisionRule::Continue;
        let scorers = scorers.into();
        let mut map = scorers.estimator.as_ref().map(|e| e.config.map.clone()).unwrap_or_default();
        map.include_robot = false;
        Self::with_scoring(config, ScoringPlugin { map, scorers, robot_present: false })
    }

    /// Runs `scene` in a world made by [`Self::without_robot`]: the crowd alone, for `steps`
    /// steps at most (the time limit ends it before). Each step's values do not depend on when the
    /// run stops, so a baseline needs only as many steps as the longest episode it is compared with.
    pub fn run_without_robot(&mut self, scene: &Scene, steps: usize) -> EpisodeResult {
        self.reset(scene, Box::new(crate::policy::Absent), false);
        let world = &mut self.world;
        loop {
            let episode = world.resource::<Episode>();
            if episode.is_done() || episode.metrics.steps >= steps {
                break;
            }
            self.schedule.run(world);
        }
        self.result()
    }

    /// A world that records every human's (z_t, a_t) in `map`'s shape (`empowerment collect`).
    pub fn recording_transitions(config: Config, map: OccupancyMapConfig) -> Self {
        let mut env =
            Self::with_scoring(config, ScoringPlugin { map, scorers: None.into(), robot_present: true });
        env.world.insert_resource(TransitionLog::default());
        env
    }

    fn with_scoring(config: Config, scoring: ScoringPlugin) -> Self {
        let mut app = App::empty();
        app.add_plugins((SimPlugin { config }, PolicyPlugin, MetricsPlugin, scoring));
        // The world holds what the plugins built (its resources, and its schedules but the step
        // schedule, which the env keeps); the app is not needed to step it.
        let mut world = std::mem::take(app.world_mut());
        let schedule =
            world.resource_mut::<Schedules>().remove(SimStep).expect("SimPlugin adds the step schedule");
        Self { world, schedule }
    }

    /// The world, to read (components, resources); change it only through this API.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The configuration the world runs under.
    pub fn config(&self) -> &Config {
        &self.world().resource::<SimConfig>().config
    }

    /// Starts `scene` with the robot driven by `policy` (reset first).
    pub fn reset(&mut self, scene: &Scene, mut policy: Box<dyn RobotPolicy>, visible: bool) -> Observation {
        policy.reset();
        reset_world(&mut self.world, scene, policy, visible)
    }

    /// One step, the robot acting with its policy.
    pub fn step(&mut self) -> Step {
        let world = &mut self.world;
        self.schedule.run(world);
        let judgement = world.resource::<StepJudgement>().clone();
        let (observation, action) = observe_agents(world);
        Step {
            observation,
            reward: judgement.reward,
            event: judgement.event,
            action,
            gaps: judgement.gaps,
            done: world.resource::<Episode>().is_done(),
        }
    }

    /// Hands human `index` to a person or back to its policy ([`set_control`]).
    pub fn set_control(&mut self, index: usize, command: Option<DVec2>) -> bool {
        set_control(&mut self.world, index, command)
    }

    /// Replaces the robot's policy, keeping the episode going.
    pub fn set_policy(&mut self, policy: Box<dyn RobotPolicy>) {
        set_policy(&mut self.world, policy);
    }

    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.world().resource::<Episode>().is_done()
    }

    /// Where the robot's policy could not act (the episode stopped there).
    pub fn policy_failure(&self) -> Option<&crate::sim::PolicyFailure> {
        self.world().resource::<Episode>().policy_failure.as_ref()
    }

    /// How the episode ended, once it has.
    pub fn outcome(&self) -> Option<Outcome> {
        self.world().resource::<Episode>().outcome
    }

    /// The state now.
    pub fn observe(&self) -> Observation {
        observe_world(self.world())
    }

    /// Runs `scene` until it ends (the time limit always ends it).
    pub fn run(&mut self, scene: &Scene, policy: Box<dyn RobotPolicy>, visible: bool) -> EpisodeResult {
        self.reset(scene, policy, visible);
        let world = &mut self.world;
        // The schedule alone: evaluation needs the episode's result, not each step's observation.
        while !world.resource::<Episode>().is_done() {
            self.schedule.run(world);
        }
        self.result()
    }

    /// The episode's result so far.
    pub fn result(&self) -> EpisodeResult {
        result_of(self.world())
    }

    /// The occupancy maps of this step's humans (`[humans, map len]`) and their v_max.
    pub fn scoring(&self) -> &Scoring {
        self.world().resource::<Scoring>()
    }

    /// From now on the world's owner estimates this world's E_hat itself, in one batch with other
    /// worlds' ([`estimate_together`], after each step and before it reads the step's results).
    pub fn defer_estimates(&mut self) {
        self.world.resource_mut::<Scoring>().deferred = true;
    }

    /// This step's maps, v_max and noise stream, for the owner's estimate, with the estimator
    /// (None without one, which scores nothing, or where the world estimates its own: estimating
    /// it again would record the step twice).
    fn deferred_batch(&mut self) -> Option<(Arc<Estimator>, EstimateBatch<'_>)> {
        let scoring = self.world.resource_mut::<Scoring>().into_inner();
        if !scoring.deferred {
            return None;
        }
        let estimator = scoring.estimator.clone()?;
        Some((estimator, (&scoring.maps[..], &scoring.v_max[..], &mut scoring.rng)))
    }

    /// This step's E_hat of every human (index order), recorded as the score phase records its own.
    fn record_estimates(&mut self, values: Vec<f32>) {
        self.world
            .run_system_cached_with(super::scoring::recorded_estimates_system, values)
            .expect("recording estimates needs only the scoring plugin's resources");
    }

    /// The transitions recorded so far (a world made by [`Self::recording_transitions`]),
    /// leaving an empty log.
    pub fn take_transitions(&mut self) -> TransitionLog {
        self.world
            .get_resource_mut::<TransitionLog>()
            .map(|mut log| std::mem::take(&mut *log))
            .unwrap_or_default()
    }
}

/// Hands human `index` to a person (`Some(velocity)`: its commanded velocity, clipped to its
/// v_pref each step) or back to its policy (`None`). False if there is no such human.
pub fn set_control(world: &mut World, index: usize, command: Option<DVec2>) -> bool {
    let Some(entity) =
        world.query::<(Entity, &Human)>().iter(world).find(|(_, h)| h.index == index).map(|(e, _)| e)
    else {
        return false;
    };
    match command {
        Some(v) => world.entity_mut(entity).insert(Controlled(v)),
        None => world.entity_mut(entity).remove::<Controlled>(),
    };
    true
}

/// Replaces every agent in `world` by the scene's and starts a new episode: clock, episode and
/// scoring reset (the scoring noise seeded by the scene's seed).
pub fn reset_world(
    world: &mut World,
    scene: &Scene,
    policy: Box<dyn RobotPolicy>,
    visible: bool,
) -> Observation {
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
        let mut entity = world.spawn((Human { index }, agent(human), ReachedGoal(None)));
        if let Some((&first, rest)) = human.route.split_first() {
            let then = rest.iter().chain([&human.goal]).map(|&p| DVec2::from_array(p)).collect();
            entity.insert((Goal(DVec2::from_array(first)), Route(then)));
        }
    }
    *world.resource_mut::<SimClock>() = SimClock::default();
    let walls = &mut world.resource_mut::<SceneWalls>().0;
    if walls.polygons() != scene.obstacles.as_slice() {
        *walls = std::sync::Arc::new(crate::walls::Walls::new(&scene.obstacles));
    }
    let walls = world.resource::<SceneWalls>().0.clone();
    let (start, goal) = (DVec2::from_array(scene.robot.position), DVec2::from_array(scene.robot.goal));
    let route = crate::walls::route::Route::new(&walls, start, goal, scene.robot.radius);
    world.insert_resource(super::RobotRoute(route.map(std::sync::Arc::new)));
    if let Some(mut scoring) = world.get_resource_mut::<Scoring>() {
        scoring.reset(scene.seed);
    }
    *world.resource_mut::<Episode>() =
        Episode { outcome: None, metrics: EpisodeMetrics::new(scene.humans.len()), policy_failure: None };
    observe_world(world)
}

/// Runs one step of the schedule (sense -> act -> judge -> move -> score) and returns its
/// judgement; the visualiser's world needs no observation built ([`Env::step`] builds one).
pub fn step_world(world: &mut World) -> &StepJudgement {
    world.run_schedule(SimStep);
    world.resource::<StepJudgement>()
}

/// E_hat for the humans of worlds that defer their estimates ([`Env::defer_estimates`]), each
/// just stepped: those that share an estimator in one forward pass (a vector env's worlds, compare
/// mode's panes), recorded into each. Each world's noise comes from its own stream and the networks
/// compute every row alone, so each world gets exactly what it would get alone
/// ([`Estimator::estimate_batches`]).
pub fn estimate_together(envs: &mut [&mut Env]) {
    let mut batches: Vec<(usize, Arc<Estimator>, EstimateBatch<'_>)> = envs
        .iter_mut()
        .enumerate()
        .filter_map(|(i, env)| env.deferred_batch().map(|(estimator, batch)| (i, estimator, batch)))
        .collect();
    let mut estimated: Vec<(usize, Vec<f32>)> = Vec::with_capacity(batches.len());
    while let Some((_, estimator, _)) = batches.first() {
        let estimator = estimator.clone();
        let (mut same, rest): (Vec<_>, Vec<_>) =
            batches.into_iter().partition(|(_, e, _)| Arc::ptr_eq(e, &estimator));
        let mut inputs: Vec<EstimateBatch<'_>> =
            same.iter_mut().map(|(_, _, b)| (b.0, b.1, &mut *b.2)).collect();
        let values = estimator.estimate_batches(&mut inputs);
        estimated.extend(same.iter().map(|(i, _, _)| *i).zip(values));
        batches = rest;
    }
    for (i, values) in estimated {
        envs[i].record_estimates(values);
    }
}

/// The robot's state and the humans' observable states, now.
pub fn observe_world(world: &World) -> Observation {
    observe_agents(world).0
}

/// What [`observe_agents`] reads of each agent.
type AgentData = (AgentStateQuery, &'static Action, Option<&'static Human>, Has<Robot>);

/// [`observe_agents`]'s query, kept between steps: building one each step, or asking each entity
/// for its components, was a fifth of a Python vector env's step (callgrind). Behind a
/// mutex because observing needs only `&World`.
#[derive(Resource)]
pub(super) struct AgentQuery(std::sync::Mutex<QueryState<AgentData>>);

impl AgentQuery {
    pub(super) fn new(world: &mut World) -> Self {
        Self(std::sync::Mutex::new(world.query::<AgentData>()))
    }
}

/// The observation now, and the velocity the robot took over the last step.
fn observe_agents(world: &World) -> (Observation, DVec2) {
    // Room for a usual crowd at once, and the list below made in one allocation: growing these
    // vectors was a tenth of observing (callgrind).
    let mut humans: Vec<(usize, ObservableState)> = Vec::with_capacity(32);
    let (mut robot, mut action) = (FullState::default(), DVec2::ZERO);
    {
        let mut query =
            world.resource::<AgentQuery>().0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        query.update_archetypes(world);
        for (state, a, human, is_robot) in query.iter_manual(world) {
            let state = full_state(state);
            if let Some(human) = human {
                humans.push((human.index, state.into()));
            } else if is_robot {
                (robot, action) = (state, a.0);
            }
        }
    }
    humans.sort_by_key(|&(i, _)| i);
    let waypoint = world.resource::<super::RobotRoute>().waypoint(&world.resource::<SceneWalls>().0, &robot);
    let observation = Observation {
        robot,
        humans: humans.iter().map(|&(_, h)| h).collect(),
        time: world.resource::<SimClock>().global_time,
        waypoint,
    };
    (observation, action)
}

/// Replaces the robot's policy, keeping the episode going.
pub fn set_policy(world: &mut World, policy: Box<dyn RobotPolicy>) {
    if let Some(kind) = crate::config::RobotPolicyKind::parse(policy.name()) {
        world.resource_mut::<SimConfig>().config.robot.policy = kind;
    }
    let robots: Vec<Entity> = world.query_filtered::<Entity, With<Robot>>().iter(world).collect();
    if let Some(&robot) = robots.first() {
        world.entity_mut(robot).insert(RobotBrain(policy));
    }
}

/// Shows or hides the robot from the humans, from the next step on.
pub fn set_visible(world: &mut World, visible: bool) {
    world.resource_mut::<SimConfig>().config.robot.visible = visible;
    let robots: Vec<Entity> = world.query_filtered::<Entity, With<Robot>>().iter(world).collect();
    for robot in robots {
        world.entity_mut(robot).insert(Visible(visible));
    }
}

/// The configuration the next [`reset_world`] runs under.
pub fn configure(world: &mut World, config: Config) {
    *world.resource_mut::<SimConfig>() = SimConfig::new(config);
}

/// The episode's result so far: CrowdNav's metrics, ours, and the paper's Mean Empowerment.
pub fn result_of(world: &World) -> EpisodeResult {
    let thresholds = world.resource::<SimConfig>().thresholds;
    let episode = world.resource::<Episode>();
    let human_times = human_times(world);
    let mut summary = episode.metrics.finish(&thresholds);
    summary.mean_empowerment = mean_empowerment(
        &episode.metrics.empowerment,
        episode.metrics.humans,
        &human_times,
        thresholds.time_step,
    );
    let (exact, humans, dt) = (&episode.metrics.exact, episode.metrics.humans, thresholds.time_step);
    summary.mean_reach = mean_over_scored(exact, humans, &human_times, dt, |v| v.reach);
    summary.mean_map_exact = mean_over_scored(exact, humans, &human_times, dt, |v| v.map_exact);
    EpisodeResult { summary, metrics: episode.metrics.clone(), human_times }
}

/// The paper's Mean Empowerment of the episode so far (None before the first scored step).
pub fn mean_empowerment_of(world: &World) -> Option<f64> {
    let episode = world.resource::<Episode>();
    let time_step = world.resource::<SimConfig>().config.env.time_step;
    mean_empowerment(&episode.metrics.empowerment, episode.metrics.humans, &human_times(world), time_step)
}

/// When each human first reached its goal, in index order.
fn human_times(world: &World) -> Vec<Option<f64>> {
    let mut times: Vec<(usize, Option<f64>)> = world
        .iter_entities()
        .filter_map(|e| Some((e.get::<Human>()?.index, e.get::<ReachedGoal>()?.0)))
        .collect();
    times.sort_by_key(|&(i, _)| i);
    times.into_iter().map(|(_, t)| t).collect()
}
