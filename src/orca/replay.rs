//! RVO2 reference scenes (`orca_ref_v1`, see shared/reference/orca/README.md): read, replay, write.

use serde::{Deserialize, Serialize};

use super::agent::OrcaAgent;
use super::obstacle::Obstacles;
use super::simulator::Simulator;
use super::vector2::Vector2;

/// The simulator's constructor arguments.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SimParams {
    pub time_step: f64,
    pub neighbor_dist: f64,
    pub max_neighbors: usize,
    pub time_horizon: f64,
    pub time_horizon_obst: f64,
    pub radius: f64,
    pub max_speed: f64,
}

/// One agent as passed to `addAgent`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneAgent {
    pub id: usize,
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub goal: [f64; 2],
    pub radius: f64,
    #[serde(rename = "maxSpeed")]
    pub max_speed: f64,
    pub v_pref: f64,
    #[serde(rename = "neighborDist")]
    pub neighbor_dist: f64,
    #[serde(rename = "maxNeighbors")]
    pub max_neighbors: usize,
    #[serde(rename = "timeHorizon")]
    pub time_horizon: f64,
    #[serde(rename = "timeHorizonObst")]
    pub time_horizon_obst: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneState {
    pub positions: Vec<[f64; 2]>,
    pub velocities: Vec<[f64; 2]>,
}

/// `steps[k]`: doStep number k + 1.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneStep {
    pub step: usize,
    pub global_time: f64,
    pub pref_velocities: Vec<[f64; 2]>,
    pub positions: Vec<[f64; 2]>,
    pub velocities: Vec<[f64; 2]>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneSummary {
    pub final_dist_to_goal: Vec<f64>,
    pub reached_goal: Vec<bool>,
    pub all_reached: bool,
    pub min_pairwise_gap: f64,
    pub first_step_all_within_radius: Option<usize>,
}

/// A whole reference scene. Fields we do not interpret travel through unchanged.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Scene {
    pub format: String,
    pub name: String,
    pub sim_params: SimParams,
    pub num_agents: usize,
    pub num_steps: usize,
    pub agents: Vec<SceneAgent>,
    pub obstacles: Vec<Vec<[f64; 2]>>,
    pub state0: SceneState,
    pub steps: Vec<SceneStep>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<SceneSummary>,
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// Why a scene cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{0}: num_agents is {1} but agents has {2} entries; make them agree")]
    AgentCount(String, usize, usize),
    #[error("{0}: steps[{1}].pref_velocities has {2} entries, expected one per agent ({3})")]
    PrefCount(String, usize, usize, usize),
    #[error("{0}: sim_params.timeStep = {1} must be a finite number > 0")]
    TimeStep(String, f64),
    #[error("{0}: agents[{1}].{2} = {3} must be finite and >= 0")]
    AgentField(String, usize, &'static str, f64),
    #[error(
        "{0}: {1} = {2} is out of range: allowed a finite coordinate within +-{MAX_COORDINATE} (RVO2 computes in f32)"
    )]
    Coordinate(String, String, String),
}

/// The largest coordinate (m, m/s) a scene may hold: RVO2 computes in `f32`, whose squares
/// overflow past ~1e19; a million metres keeps every product finite.
pub const MAX_COORDINATE: f64 = 1e6;

fn v(p: [f64; 2]) -> Vector2 {
    Vector2::from_f64(p[0], p[1])
}

fn out(p: Vector2) -> [f64; 2] {
    [f64::from(p.x), f64::from(p.y)]
}

impl Scene {
    /// Checks what the replay relies on.
    pub fn validate(&self) -> Result<(), SceneError> {
        let name = || self.name.clone();
        if self.agents.len() != self.num_agents {
            return Err(SceneError::AgentCount(name(), self.num_agents, self.agents.len()));
        }
        let dt = self.sim_params.time_step;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SceneError::TimeStep(name(), dt));
        }
        for (i, a) in self.agents.iter().enumerate() {
            for (field, value) in [
                ("radius", a.radius),
                ("maxSpeed", a.max_speed),
                ("neighborDist", a.neighbor_dist),
                ("timeHorizon", a.time_horizon),
                ("timeHorizonObst", a.time_horizon_obst),
            ] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(SceneError::AgentField(name(), i, field, value));
                }
            }
        }
        for (k, s) in self.steps.iter().enumerate() {
            if s.pref_velocities.len() != self.num_agents {
                return Err(SceneError::PrefCount(name(), k, s.pref_velocities.len(), self.num_agents));
            }
        }
        let mut points: Vec<(String, [f64; 2])> = Vec::new();
        for (i, a) in self.agents.iter().enumerate() {
            points.push((format!("agents[{i}].position"), a.position));
            points.push((format!("agents[{i}].velocity"), a.velocity));
            points.push((format!("agents[{i}].goal"), a.goal));
        }
        for (k, s) in self.steps.iter().enumerate() {
            points.extend(
                s.pref_velocities
                    .iter()
                    .enumerate()
                    .map(|(i, &p)| (format!("steps[{k}].pref_velocities[{i}]"), p)),
            );
        }
        for (j, polygon) in self.obstacles.iter().enumerate() {
            points.extend(polygon.iter().enumerate().map(|(i, &p)| (format!("obstacles[{j}][{i}]"), p)));
        }
        for (what, p) in points {
            for x in p {
                if !(x.is_finite() && x.abs() <= MAX_COORDINATE) {
                    // Huge values in exponent form (1e300, not 300 digits).
                    let shown = if x.is_finite() { format!("{x:e}") } else { x.to_string() };
                    return Err(SceneError::Coordinate(name(), what, shown));
                }
            }
        }
        Ok(())
    }

    /// A simulator set up as the generator did (`addAgent` in order, then the obstacles).
    pub fn simulator(&self) -> Simulator {
        let agents = self
            .agents
            .iter()
            .map(|a| OrcaAgent {
                position: v(a.position),
                velocity: v(a.velocity),
                pref_velocity: Vector2::ZERO,
                radius: a.radius as f32,
                max_speed: a.max_speed as f32,
                neighbor_dist: a.neighbor_dist as f32,
                max_neighbors: a.max_neighbors,
                time_horizon: a.time_horizon as f32,
                time_horizon_obst: a.time_horizon_obst as f32,
            })
            .collect();
        let polygons: Vec<Vec<Vector2>> =
            self.obstacles.iter().map(|poly| poly.iter().map(|&p| v(p)).collect()).collect();
        Simulator::new(self.sim_params.time_step as f32, agents, Obstacles::new(&polygons))
    }

    /// Runs the scene free, with the stored preferred velocities, and returns our steps.
    pub fn replay(&self) -> Result<Vec<SceneStep>, SceneError> {
        self.validate()?;
        let mut sim = self.simulator();
        let mut steps = Vec::with_capacity(self.steps.len());
        for (k, reference) in self.steps.iter().enumerate() {
            for (agent, &pref) in sim.agents.iter_mut().zip(&reference.pref_velocities) {
                agent.pref_velocity = v(pref);
            }
            sim.do_step();
            steps.push(SceneStep {
                step: k,
                global_time: f64::from(sim.global_time),
                pref_velocities: reference.pref_velocities.clone(),
                positions: sim.agents.iter().map(|a| out(a.position)).collect(),
                velocities: sim.agents.iter().map(|a| out(a.velocity)).collect(),
            });
        }
        Ok(steps)
    }

    /// This scene with its steps replaced by ours, the summary recomputed from them.
    pub fn with_steps(&self, steps: Vec<SceneStep>) -> Scene {
        let mut scene = self.clone();
        scene.summary = Some(summarize(&self.agents, &steps));
        scene.num_steps = steps.len();
        scene.steps = steps;
        scene.extra.insert("library".into(), "empowernav orca::Simulator (Rust port of RVO2)".into());
        scene.extra.insert("generator".into(), "empowernav orca-replay".into());
        scene
    }
}

/// The generator's diagnostics, from a trajectory.
pub fn summarize(agents: &[SceneAgent], steps: &[SceneStep]) -> SceneSummary {
    let dist = |p: [f64; 2], g: [f64; 2]| (p[0] - g[0]).hypot(p[1] - g[1]);
    let last = steps.last().map(|s| s.positions.clone()).unwrap_or_default();
    let final_dist_to_goal: Vec<f64> = agents.iter().zip(&last).map(|(a, &p)| dist(p, a.goal)).collect();
    let reached_goal: Vec<bool> =
        agents.iter().zip(&final_dist_to_goal).map(|(a, &d)| d < a.radius).collect();
    let mut min_pairwise_gap = f64::INFINITY;
    let mut first_step_all_within_radius = None;
    for (k, s) in steps.iter().enumerate() {
        for i in 0..agents.len() {
            for j in i + 1..agents.len() {
                let gap = dist(s.positions[i], s.positions[j]) - agents[i].radius - agents[j].radius;
                min_pairwise_gap = min_pairwise_gap.min(gap);
            }
        }
        if first_step_all_within_radius.is_none()
            && agents.iter().zip(&s.positions).all(|(a, &p)| dist(p, a.goal) < a.radius)
        {
            first_step_all_within_radius = Some(k);
        }
    }
    SceneSummary {
        all_reached: reached_goal.iter().all(|&r| r),
        final_dist_to_goal,
        reached_goal,
        min_pairwise_gap,
        first_step_all_within_radius,
    }
}
