//! CrowdNav's per-agent ORCA (crowd_sim/envs/policy/orca.py).
//!
//! Each agent owns an RVO2 simulator re-filled every step: agent 0 is itself (preferred velocity
//! toward its goal, max speed v_pref), the agents it sees follow with preferred velocity (0, 0)
//! and max speed `max_speed`. One `doStep`; its action is agent 0's new velocity. CrowdNav keeps
//! the state in `f64`; values are rounded to `f32` at this boundary and widened back, as there.

use super::agent::{OrcaAgent, OrcaScratch, clamp_to_max_speed, compute_new_velocity};
use super::obstacle::Obstacles;
use super::vector2::Vector2;

/// The parameters of CrowdNav's ORCA policy (orca.py's defaults in [`Default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdNavOrcaParams {
    pub neighbor_dist: f64,
    pub max_neighbors: usize,
    pub time_horizon: f64,
    pub time_horizon_obst: f64,
    /// Added to every radius (CrowdNav adds 0.01 on top as well).
    pub safety_space: f64,
    /// Max speed given to the *other* agents in the per-agent simulator.
    pub max_speed: f64,
    /// Project an overshooting velocity back onto v_pref (CrowdNav does not: false).
    pub strict_max_speed: bool,
}

impl Default for CrowdNavOrcaParams {
    fn default() -> Self {
        Self {
            neighbor_dist: 10.0,
            max_neighbors: 10,
            time_horizon: 5.0,
            time_horizon_obst: 5.0,
            safety_space: 0.0,
            max_speed: 1.0,
            strict_max_speed: false,
        }
    }
}

/// What an agent running CrowdNav's ORCA knows of itself (`f64`, as CrowdNav keeps it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfState {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub goal: [f64; 2],
    pub radius: f64,
    pub v_pref: f64,
}

/// What it sees of another agent (CrowdNav's observable state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObservedAgent {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub radius: f64,
}

/// CrowdNav's preferred velocity: d / |d| if |d| > 1 else d, d = goal - position.
/// It is unit length whatever v_pref is; the max speed (v_pref) clips it.
pub fn crowdnav_pref_velocity(position: [f64; 2], goal: [f64; 2]) -> [f64; 2] {
    let d = [goal[0] - position[0], goal[1] - position[1]];
    let speed = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if speed > 1.0 { [d[0] / speed, d[1] / speed] } else { d }
}

/// Reusable per-thread buffers for [`crowdnav_orca_action`].
#[derive(Clone, Debug, Default)]
pub struct CrowdNavOrca {
    agents: Vec<OrcaAgent>,
    scratch: OrcaScratch,
}

impl CrowdNavOrca {
    /// CrowdNav's `ORCA.predict`: the velocity the agent takes this step, avoiding the agents it
    /// sees and `obstacles` (RVO2's obstacle ORCA; CrowdNav's own scenes have none).
    pub fn action(
        &mut self,
        me: &SelfState,
        others: impl IntoIterator<Item = ObservedAgent>,
        obstacles: &Obstacles,
        params: &CrowdNavOrcaParams,
        time_step: f64,
    ) -> [f64; 2] {
        self.agents.clear();
        self.agents.push(observed(&me.into(), params));
        self.agents.extend(others.into_iter().map(|o| observed(&o, params)));
        let mut agents = std::mem::take(&mut self.agents);
        let v = self.action_in(&mut agents, 0, me, obstacles, params, time_step);
        self.agents = agents;
        v
    }

    /// [`Self::action`] for agent `me` of a crowd laid out once ([`observed`] for every agent, in
    /// CrowdNav's order: humans by index, then the robot). The neighbours come out in the order
    /// `action`'s simulator lists them (the others keep their relative order), so the velocity is
    /// the same, without refilling a simulator per agent: the exact empowerment references step
    /// many counterfactual crowds this way. (One corner differs: two agents at the very same
    /// point with equal velocities, where the push direction follows the ids.)
    pub fn action_in(
        &mut self,
        agents: &mut [OrcaAgent],
        me: usize,
        state: &SelfState,
        obstacles: &Obstacles,
        params: &CrowdNavOrcaParams,
        time_step: f64,
    ) -> [f64; 2] {
        let kept = agents[me];
        let pref = crowdnav_pref_velocity(state.position, state.goal);
        agents[me].pref_velocity = Vector2::from_f64(pref[0], pref[1]);
        agents[me].max_speed = state.v_pref as f32;
        let v = compute_new_velocity(agents, me, obstacles, time_step as f32, &mut self.scratch);
        agents[me] = kept;
        let v = if params.strict_max_speed { clamp_to_max_speed(v, state.v_pref as f32) } else { v };
        [f64::from(v.x), f64::from(v.y)]
    }
}

impl From<&SelfState> for ObservedAgent {
    fn from(me: &SelfState) -> Self {
        Self { position: me.position, velocity: me.velocity, radius: me.radius }
    }
}

/// An agent as every per-agent simulator holds the agents it sees: preferred velocity (0, 0), max
/// speed `max_speed`, radius plus 0.01 and the safety space ([`CrowdNavOrca::action_in`] gives the
/// agent that acts its own preferred velocity and max speed).
pub fn observed(other: &ObservedAgent, params: &CrowdNavOrcaParams) -> OrcaAgent {
    OrcaAgent {
        position: Vector2::from_f64(other.position[0], other.position[1]),
        velocity: Vector2::from_f64(other.velocity[0], other.velocity[1]),
        pref_velocity: Vector2::ZERO,
        radius: (other.radius + 0.01 + params.safety_space) as f32,
        max_speed: params.max_speed as f32,
        neighbor_dist: params.neighbor_dist as f32,
        max_neighbors: params.max_neighbors,
        time_horizon: params.time_horizon as f32,
        time_horizon_obst: params.time_horizon_obst as f32,
    }
}

/// CrowdNav's linear policy: `theta = atan2(gy - py, gx - px); (cos theta, sin theta) * v_pref`.
pub fn linear_velocity(position: [f64; 2], goal: [f64; 2], v_pref: f64) -> [f64; 2] {
    let theta = (goal[1] - position[1]).atan2(goal[0] - position[0]);
    [theta.cos() * v_pref, theta.sin() * v_pref]
}
