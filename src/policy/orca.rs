//! ORCA as a policy: CrowdNav's per-agent form, for humans and for the robot.

use bevy::math::DVec2;

use super::{FullState, ObservableState, RobotObservation, RobotPolicy};
use crate::config::Config;
use crate::orca::crowdnav::{CrowdNavOrca, CrowdNavOrcaParams, ObservedAgent, SelfState};

/// The ORCA parameters from the config; `safety_space` is the agent's own (0 for humans).
pub fn orca_params(config: &Config, safety_space: f64) -> CrowdNavOrcaParams {
    CrowdNavOrcaParams {
        neighbor_dist: config.orca.neighbor_dist,
        max_neighbors: config.orca.max_neighbors.max(0) as usize,
        time_horizon: config.orca.time_horizon,
        time_horizon_obst: config.orca.time_horizon_obst,
        safety_space,
        max_speed: config.orca.max_speed,
        strict_max_speed: config.orca.strict_max_speed,
    }
}

/// CrowdNav's `ORCA.predict` for an agent that sees `others`.
pub fn orca_velocity<'a>(
    orca: &mut CrowdNavOrca,
    me: &FullState,
    others: impl IntoIterator<Item = &'a ObservableState>,
    walls: &crate::walls::Walls,
    params: &CrowdNavOrcaParams,
    time_step: f64,
) -> DVec2 {
    let me = SelfState {
        position: me.position.to_array(),
        velocity: me.velocity.to_array(),
        goal: me.goal.to_array(),
        radius: me.radius,
        v_pref: me.v_pref,
    };
    let others = others.into_iter().map(|o| ObservedAgent {
        position: o.position.to_array(),
        velocity: o.velocity.to_array(),
        radius: o.radius,
    });
    DVec2::from_array(orca.action(&me, others, walls.orca(), params, time_step))
}

/// The robot driven by CrowdNav's ORCA, seeing every human (with the robot's safety_space) and
/// the walls, heading for its waypoint (its goal on the open floor).
#[derive(Clone, Debug)]
pub struct OrcaRobot {
    params: CrowdNavOrcaParams,
    orca: CrowdNavOrca,
}

impl OrcaRobot {
    pub fn from_config(config: &Config) -> Self {
        Self { params: orca_params(config, config.robot.safety_space), orca: CrowdNavOrca::default() }
    }
}

impl RobotPolicy for OrcaRobot {
    fn name(&self) -> &'static str {
        "orca"
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        // Toward the next waypoint past the walls, as RVO2's roadmap example steers its agents.
        orca_velocity(&mut self.orca, &ob.robot_heading_on(), ob.humans, ob.walls, &self.params, ob.time_step)
    }
}
