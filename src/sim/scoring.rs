//! The scoring plugin (the score phase's empowerment): every step, each human's occupancy map z_t (sense phase) and its
//! empowerment E_hat(z_t) (score phase, all humans in one forward pass), and, when asked for, the
//! exact references (reach, options_free, map_exact: `empowerment::exact`) of the state at t.

use std::sync::Arc;

use bevy::prelude::*;

use super::{Action, Controlled, Episode, Human, SimConfig, SimStep, Snapshot, StepSet, Velocity};
use crate::empowerment::exact::{Agent, Moves, OwnedCrowd};
use crate::empowerment::occupancy::{MapFrame, OccupancyMapConfig, into_frame, occupancy_map};
use crate::empowerment::{Estimator, ExactScorer};
use crate::metrics::ExactValues;
use crate::policy::FullState;
use crate::rng::NoiseRng;

/// A human's latest empowerment estimate (nats).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Empowerment(pub f32);

/// What a world scores each step: the paper's estimator and / or the exact references.
#[derive(Clone, Default)]
pub struct Scorers {
    pub estimator: Option<Arc<Estimator>>,
    /// Compute reach, options_free and map_exact each step (their action set: the config's `[exact]`).
    pub exact: bool,
}

impl From<Option<Arc<Estimator>>> for Scorers {
    /// The paper's estimator alone.
    fn from(estimator: Option<Arc<Estimator>>) -> Self {
        Self { estimator, exact: false }
    }
}

/// The maps of this step and the estimator that scores them.
#[derive(Resource)]
pub struct Scoring {
    pub map: OccupancyMapConfig,
    /// None: maps are still made (for data collection) but nothing is scored.
    pub estimator: Option<Arc<Estimator>>,
    /// Whether the exact references are computed.
    pub exact: bool,
    /// False in the no-robot world: the robot then blocks nobody in the references.
    pub robot_present: bool,
    /// This step's exact references, in index order (when computed).
    pub exact_values: Vec<ExactValues>,
    /// The references' scorer and the config it was made for (remade when the world's changes).
    exact_scorer: Option<(ExactScorer, crate::config::Config)>,
    /// [humans, map len]: z_t of every human, in index order.
    pub maps: Vec<f32>,
    /// Each human's v_max.
    pub v_max: Vec<f32>,
    /// Each human's map heading (kept while it stands still).
    pub headings: Vec<f64>,
    /// This step's estimates, in index order.
    pub values: Vec<f32>,
    pub rng: NoiseRng,
    /// The world's owner estimates this world's maps itself, in one batch with other worlds'
    /// (a vector env's worlds, compare mode's panes: [`crate::sim::Env::defer_estimates`]); the
    /// score phase leaves E_hat to it.
    pub deferred: bool,
    scratch: Vec<f32>,
}

impl Scoring {
    /// Scores with `estimator` from now on, its maps shaped as it was trained (a walls channel or
    /// none); without one the maps keep their shape.
    pub fn use_estimator(&mut self, estimator: Option<Arc<Estimator>>) {
        if let Some(e) = &estimator {
            self.map = OccupancyMapConfig { include_robot: self.map.include_robot, ..e.config.map.clone() };
        }
        self.estimator = estimator;
    }

    pub fn new(map: OccupancyMapConfig, scorers: Scorers) -> Self {
        Self {
            map,
            estimator: scorers.estimator,
            exact: scorers.exact,
            robot_present: true,
            exact_values: Vec::new(),
            exact_scorer: None,
            maps: Vec::new(),
            v_max: Vec::new(),
            headings: Vec::new(),
            values: Vec::new(),
            rng: NoiseRng::new(0),
            deferred: false,
            scratch: Vec::new(),
        }
    }

    /// This step's values of measure `m` for every human, in index order: none where the world
    /// does not compute it (no estimator, no exact references, or the stochastic estimator, which
    /// the visualiser runs beside the world).
    pub fn values_of(&self, m: crate::empowerment::Measure) -> Option<Vec<f32>> {
        use crate::empowerment::measures::Source;
        match m.info().source {
            Source::PaperEstimator => self.estimator.as_ref().map(|_| self.values.clone()),
            Source::StochasticEstimator => None,
            Source::Exact(field) => (!self.exact_values.is_empty())
                .then(|| self.exact_values.iter().map(|v| field(v) as f32).collect()),
        }
    }

    /// Starts an episode: fresh headings and the noise stream of this scene's seed.
    pub fn reset(&mut self, seed: u32) {
        self.headings.clear();
        self.rng = NoiseRng::new(u64::from(seed));
    }
}

/// Records (z_t, a_t) per step when present, for `empowerment collect`.
#[derive(Resource, Default)]
pub struct TransitionLog {
    /// Per step: the maps of every human ([humans, map len]).
    pub maps: Vec<Vec<f32>>,
    /// Per step: each human's action over the step, in its map's frame.
    pub actions: Vec<Vec<[f32; 2]>>,
    pub v_max: Vec<f32>,
}

/// Wires the maps into the sense phase and the estimate into the score phase.
pub struct ScoringPlugin {
    pub map: OccupancyMapConfig,
    pub scorers: Scorers,
    /// False for the no-robot world.
    pub robot_present: bool,
}

impl Plugin for ScoringPlugin {
    fn build(&self, app: &mut App) {
        let mut scoring = Scoring::new(self.map.clone(), self.scorers.clone());
        scoring.robot_present = self.robot_present;
        app.insert_resource(scoring)
            // The maps read the snapshot, so they follow it within the sense phase.
            .add_systems(SimStep, occupancy_system.in_set(StepSet::Sense).after(super::systems::sense_system))
            .add_systems(
                SimStep,
                (empowerment_system, exact_system, transition_log_system).in_set(StepSet::Score),
            );
    }
}

/// Sense: z_t for every human, from the snapshot (only when something will use the maps: an
/// estimator or a transition log; plain evaluation skips the work).
pub fn occupancy_system(
    snapshot: Res<Snapshot>,
    walls: Res<super::SceneWalls>,
    mut scoring: ResMut<Scoring>,
    log: Option<Res<TransitionLog>>,
) {
    if scoring.estimator.is_none() && !scoring.exact && log.is_none() {
        return;
    }
    let scoring = &mut *scoring;
    let n = snapshot.humans.len();
    let len = scoring.map.len();
    scoring.headings.resize(n, 0.0);
    scoring.maps.clear();
    scoring.v_max.clear();
    for (i, me) in snapshot.humans.iter().enumerate() {
        if me.velocity.length_squared() > 0.0 {
            scoring.headings[i] = me.velocity.y.atan2(me.velocity.x);
        }
        let robot = scoring
            .map
            .include_robot
            .then_some((snapshot.robot.position.to_array(), snapshot.robot.velocity.to_array()));
        let others = snapshot
            .humans
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, o)| (o.position.to_array(), o.velocity.to_array()))
            .chain(robot);
        occupancy_map(
            &scoring.map,
            me.position.to_array(),
            scoring.headings[i],
            others,
            &walls.0,
            &mut scoring.scratch,
        );
        debug_assert_eq!(scoring.scratch.len(), len);
        scoring.maps.extend_from_slice(&scoring.scratch);
        scoring.v_max.push(me.v_pref as f32);
    }
}

/// Score: E_hat(z_t) for all humans in one batch, onto their entities and the episode's series
/// (left to the world's owner where it estimates many worlds at once: [`Scoring::deferred`]).
pub fn empowerment_system(
    mut scoring: ResMut<Scoring>,
    episode: ResMut<Episode>,
    humans: Query<(&Human, Option<&mut Empowerment>)>,
    commands: Commands,
    entities: Query<(Entity, &Human), Without<Empowerment>>,
) {
    let scoring = &mut *scoring;
    let Some(estimator) = scoring.estimator.clone().filter(|_| !scoring.deferred) else { return };
    let values = estimator.estimate(&scoring.maps, &scoring.v_max, &mut scoring.rng);
    record_estimates(values, scoring, episode, humans, commands, entities);
}

/// The estimates of this step, made by the world's owner ([`Scoring::deferred`]): recorded as
/// [`empowerment_system`] records its own.
pub fn recorded_estimates_system(
    In(values): In<Vec<f32>>,
    mut scoring: ResMut<Scoring>,
    episode: ResMut<Episode>,
    humans: Query<(&Human, Option<&mut Empowerment>)>,
    commands: Commands,
    entities: Query<(Entity, &Human), Without<Empowerment>>,
) {
    record_estimates(values, &mut scoring, episode, humans, commands, entities);
}

fn record_estimates(
    values: Vec<f32>,
    scoring: &mut Scoring,
    mut episode: ResMut<Episode>,
    mut humans: Query<(&Human, Option<&mut Empowerment>)>,
    mut commands: Commands,
    entities: Query<(Entity, &Human), Without<Empowerment>>,
) {
    scoring.values = values;
    episode.metrics.empowerment.extend_from_slice(&scoring.values);
    for (human, value) in &mut humans {
        if let Some(mut value) = value {
            value.0 = scoring.values[human.index];
        }
    }
    for (entity, human) in &entities {
        commands.entity(entity).insert(Empowerment(scoring.values[human.index]));
    }
}

/// Score: the exact references of the state at t (the snapshot), each human's first step being the
/// one it just took, onto the episode's series.
pub fn exact_system(world: &mut World) {
    if !world.resource::<Scoring>().exact {
        return;
    }
    let crowd = exact_crowd_of(world);
    world.resource_scope(|world, mut scoring: Mut<Scoring>| {
        let config = &world.resource::<SimConfig>().config;
        let scoring = &mut *scoring;
        if scoring.exact_scorer.as_ref().is_none_or(|(_, c)| c != config) {
            scoring.exact_scorer = Some((ExactScorer::new(config, scoring.map.clone()), config.clone()));
        }
        let (scorer, _) = scoring.exact_scorer.as_mut().expect("made above");
        scorer.score(&crowd.view(), &mut scoring.exact_values);
    });
    let values = std::mem::take(&mut world.resource_mut::<Scoring>().exact_values);
    world.resource_mut::<Episode>().metrics.exact.extend_from_slice(&values);
    world.resource_mut::<Scoring>().exact_values = values;
}

/// The crowd at the step just taken as the exact references read it: the snapshot (the state at
/// t), each human's action over the step and whether a person drives it, the robot (none in the
/// no-robot world) and the map headings. The validity report builds its variations from it.
pub fn exact_crowd_of(world: &World) -> OwnedCrowd {
    let snapshot = world.resource::<Snapshot>();
    let scoring = world.resource::<Scoring>();
    let n = snapshot.humans.len();
    let mut crowd = OwnedCrowd {
        humans: snapshot.humans.iter().map(exact_agent).collect(),
        actions: vec![[0.0; 2]; n],
        moves: vec![Moves::Policy; n],
        robot: scoring.robot_present.then(|| (exact_agent(&snapshot.robot), snapshot.robot_visible)),
        headings: scoring.headings.clone(),
        walls: world.resource::<super::SceneWalls>().0.clone(),
    };
    for entity in world.iter_entities() {
        let (Some(human), Some(action)) = (entity.get::<Human>(), entity.get::<Action>()) else { continue };
        if human.index < n {
            crowd.actions[human.index] = action.0.to_array();
            if entity.contains::<Controlled>() {
                crowd.moves[human.index] = Moves::Held;
            }
        }
    }
    crowd
}

/// An agent's state as the exact references read it.
pub fn exact_agent(s: &FullState) -> Agent {
    Agent {
        position: s.position.to_array(),
        velocity: s.velocity.to_array(),
        goal: s.goal.to_array(),
        radius: s.radius,
        v_pref: s.v_pref,
    }
}

/// Score: the step's (z_t, a_t), when a [`TransitionLog`] is present.
pub fn transition_log_system(
    scoring: Res<Scoring>,
    log: Option<ResMut<TransitionLog>>,
    humans: Query<(&Human, &Velocity)>,
) {
    let Some(mut log) = log else { return };
    let mut actions = vec![[0.0f32; 2]; scoring.v_max.len()];
    for (human, velocity) in &humans {
        let v = velocity.0.to_array();
        let v = match scoring.map.frame {
            MapFrame::World => v,
            MapFrame::Heading => into_frame(v, scoring.headings[human.index]),
        };
        actions[human.index] = [v[0] as f32, v[1] as f32];
    }
    log.maps.push(scoring.maps.clone());
    log.actions.push(actions);
    log.v_max = scoring.v_max.clone();
}
