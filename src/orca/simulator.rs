//! RVO2's reciprocal simulator: one persistent set of agents, every agent stepped by ORCA.

use super::agent::{OrcaAgent, OrcaScratch, clamp_to_max_speed, compute_new_velocity};
use super::obstacle::Obstacles;
use super::vector2::Vector2;

/// RVO2's `RVOSimulator` (positions, velocities and time in `f32`).
#[derive(Clone, Debug, Default)]
pub struct Simulator {
    pub agents: Vec<OrcaAgent>,
    pub obstacles: Obstacles,
    pub time_step: f32,
    pub global_time: f32,
    /// Project velocities that overshoot max speed back onto it (RVO2 does not: false).
    pub strict_max_speed: bool,
    new_velocities: Vec<Vector2>,
    scratch: OrcaScratch,
}

impl Simulator {
    pub fn new(time_step: f32, agents: Vec<OrcaAgent>, obstacles: Obstacles) -> Self {
        Self { agents, obstacles, time_step, global_time: 0.0, ..Default::default() }
    }

    /// RVO2's `doStep`: compute every agent's new velocity from the state at the start of the
    /// step, then move all agents.
    pub fn do_step(&mut self) {
        self.new_velocities.clear();
        for i in 0..self.agents.len() {
            let v = compute_new_velocity(&self.agents, i, &self.obstacles, self.time_step, &mut self.scratch);
            let max_speed = self.agents[i].max_speed;
            self.new_velocities.push(if self.strict_max_speed {
                clamp_to_max_speed(v, max_speed)
            } else {
                v
            });
        }
        for (agent, &v) in self.agents.iter_mut().zip(&self.new_velocities) {
            agent.velocity = v;
            agent.position += v * self.time_step;
        }
        self.global_time += self.time_step;
    }
}
