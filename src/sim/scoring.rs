//! The scoring plugin (the score phase's empowerment): every step, each human's occupancy map z_t (sense phase) and its
//! empowerment E_hat(z_t) (score phase, all humans in one forward pass).

use std::sync::Arc;

use bevy::prelude::*;

use super::{Episode, Human, SimStep, Snapshot, StepSet, Velocity};
use crate::empowerment::Estimator;
use crate::empowerment::occupancy::{MapFrame, OccupancyMapConfig, into_frame, occupancy_map};
use crate::rng::NoiseRng;

/// A human's latest empowerment estimate (nats).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Empowerment(pub f32);

/// The maps of this step and the estimator that scores them.
#[derive(Resource)]
pub struct Scoring {
    pub map: OccupancyMapConfig,
    /// None: maps are still made (for data collection) but nothing is scored.
    pub estimator: Option<Arc<Estimator>>,
    /// [humans, map len]: z_t of every human, in index order.
    pub maps: Vec<f32>,
    /// Each human's v_max.
    pub v_max: Vec<f32>,
    /// Each human's map heading (kept while it stands still).
    pub headings: Vec<f64>,
    /// This step's estimates, in index order.
    pub values: Vec<f32>,
    pub rng: NoiseRng,
    scratch: Vec<f32>,
}

impl Scoring {
    pub fn new(map: OccupancyMapConfig, estimator: Option<Arc<Estimator>>) -> Self {
        Self {
            map,
            estimator,
            maps: Vec::new(),
            v_max: Vec::new(),
            headings: Vec::new(),
            values: Vec::new(),
            rng: NoiseRng::new(0),
            scratch: Vec::new(),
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
    pub estimator: Option<Arc<Estimator>>,
}

impl Plugin for ScoringPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(Scoring::new(self.map.clone(), self.estimator.clone()))
            // The maps read the snapshot, so they follow it within the sense phase.
            .add_systems(SimStep, occupancy_system.in_set(StepSet::Sense).after(super::systems::sense_system))
            .add_systems(SimStep, (empowerment_system, transition_log_system).in_set(StepSet::Score));
    }
}

/// Sense: z_t for every human, from the snapshot (only when something will use the maps: an
/// estimator or a transition log; plain evaluation skips the work).
pub fn occupancy_system(
    snapshot: Res<Snapshot>,
    mut scoring: ResMut<Scoring>,
    log: Option<Res<TransitionLog>>,
) {
    if scoring.estimator.is_none() && log.is_none() {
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
            &mut scoring.scratch,
        );
        debug_assert_eq!(scoring.scratch.len(), len);
        scoring.maps.extend_from_slice(&scoring.scratch);
        scoring.v_max.push(me.v_pref as f32);
    }
}

/// Score: E_hat(z_t) for all humans in one batch, onto their entities and the episode's series.
pub fn empowerment_system(
    mut scoring: ResMut<Scoring>,
    mut episode: ResMut<Episode>,
    mut humans: Query<(&Human, Option<&mut Empowerment>)>,
    mut commands: Commands,
    entities: Query<(Entity, &Human), Without<Empowerment>>,
) {
    let scoring = &mut *scoring;
    let Some(estimator) = scoring.estimator.clone() else { return };
    scoring.values = estimator.estimate(&scoring.maps, &scoring.v_max, &mut scoring.rng);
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
