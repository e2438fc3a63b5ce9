//! CrowdNav's Linear policy: straight to the goal at v_pref, whoever is in the way.

use bevy::math::DVec2;

use super::{RobotObservation, RobotPolicy};

/// Heads straight for the goal at v_pref (holonomic).
#[derive(Clone, Copy, Debug, Default)]
pub struct Linear;

/// `theta = atan2(gy - py, gx - px); (cos theta, sin theta) * v_pref`, as CrowdNav computes it.
pub fn linear_velocity(position: DVec2, goal: DVec2, v_pref: f64) -> DVec2 {
    DVec2::from_array(crate::orca::crowdnav::linear_velocity(position.to_array(), goal.to_array(), v_pref))
}

impl RobotPolicy for Linear {
    fn name(&self) -> &'static str {
        "linear"
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        linear_velocity(ob.robot.position, ob.robot.goal, ob.robot.v_pref)
    }
}
