//! SARL (CrowdNav's sarl.py / multi_human_rl.py): 81 holonomic actions, each valued by a one-step
//! lookahead, reward(s, a) + gamma^(dt v_pref) V(s'), with V the attention value network.

use std::sync::Arc;

use bevy::math::DVec2;
use burn::prelude::*;

use super::registry::{FolderPolicy, Loaded, LoadedPolicy, PolicyFolder};
use super::sarl_network::{JOINT_STATE_DIM, SELF_STATE_DIM, ValueNetwork};
use super::{FullState, ObservableState, RobotObservation, RobotPolicy};
use crate::config::sarl::SarlTrainingConfig;
use crate::config::{Config, RobotPolicyKind};

/// The value network's weights in a SARL model folder (beside its `config.toml`).
pub const WEIGHTS_FILE: &str = "model.bpk";

crate::model_folder! {
    /// A SARL model folder: the value network's weights and its training config.
    SarlFolder, load_sarl: SarlTrainingConfig => ValueNetwork,
    name "SARL model", weights WEIGHTS_FILE, fix "train one with `empowernav train sarl`"
}

/// SARL in the registry: the model folder `model.bpk` + `config.toml`; the shipped one is
/// compiled in for the browser and the Python package.
pub static SARL: FolderPolicy = FolderPolicy::of::<SarlFolder>("sarl", "SARL", Some(embedded));

/// SARL trained on the open floor and every walled scenario, seeing 16 rays to the walls
/// (`assets/configs/sarl-walls.toml`): the model folder `sarl-walls/`. Not compiled in.
pub static SARL_WALLS: FolderPolicy = FolderPolicy::of::<SarlFolder>("sarl-walls", "SARL (walls)", None);

/// SARL trained with the humans' empowerment in its value target or reward (issue 27, after
/// SCR; `assets/configs/sarl-e.toml`, `learn::empowerment_term`): the model folder `sarl-e/`.
/// It acts as SARL does; only its training differs. Not compiled in.
pub static SARL_E: FolderPolicy = FolderPolicy::of::<SarlFolder>("sarl-e", "SARL-E", None);

/// A loaded SARL model: its value network, its discount and its lookahead form.
#[derive(Debug)]
pub struct SarlModel {
    pub network: Arc<ValueNetwork>,
    pub gamma: f64,
    pub query_env: bool,
}

impl PolicyFolder for SarlFolder {
    fn model(network: ValueNetwork, config: SarlTrainingConfig) -> Arc<dyn LoadedPolicy> {
        Arc::new(SarlModel { network: Arc::new(network), gamma: config.gamma, query_env: config.query_env })
    }
}

impl LoadedPolicy for SarlModel {
    fn robot(&self, _: RobotPolicyKind, _: &Config) -> Box<dyn RobotPolicy> {
        Box::new(Sarl::new(self.network.clone(), self.gamma, self.query_env))
    }
}

/// The shipped model, compiled in (the browser and the Python package have no assets folder).
fn embedded() -> Loaded {
    SarlFolder::shipped(crate::shipped_model!("sarl", "model.bpk"))
}

/// CrowdNav's holonomic action space: stop, then 16 headings x 5 speeds
/// (e^((i+1)/5) - 1) / (e - 1) * v_pref.
pub fn action_space(v_pref: f64) -> Vec<DVec2> {
    let e = std::f64::consts::E;
    let speeds: Vec<f64> =
        (0..5).map(|i| ((((i + 1) as f64) / 5.0).exp() - 1.0) / (e - 1.0) * v_pref).collect();
    let mut actions = vec![DVec2::ZERO];
    for k in 0..16 {
        let rotation = k as f64 * std::f64::consts::TAU / 16.0;
        for &speed in &speeds {
            actions.push(DVec2::new(speed * rotation.cos(), speed * rotation.sin()));
        }
    }
    actions
}

/// The robot's goal frame: x from the robot to its goal (CrowdNav's `rotate`), computed once per
/// robot state and shared by its joint states with every human.
struct GoalFrame {
    s: f64,
    c: f64,
    dg: f64,
    vx: f64,
    vy: f64,
}

impl GoalFrame {
    fn of(robot: &FullState) -> Self {
        let d = robot.goal - robot.position;
        let (s, c) = d.y.atan2(d.x).sin_cos();
        let vx = robot.velocity.x * c + robot.velocity.y * s;
        let vy = robot.velocity.y * c - robot.velocity.x * s;
        Self { s, c, dg: d.length(), vx, vy }
    }

    fn joint_state(&self, robot: &FullState, human: &ObservableState) -> [f32; JOINT_STATE_DIM] {
        let (s, c) = (self.s, self.c);
        let vx1 = human.velocity.x * c + human.velocity.y * s;
        let vy1 = human.velocity.y * c - human.velocity.x * s;
        let rel = human.position - robot.position;
        let px1 = rel.x * c + rel.y * s;
        let py1 = rel.y * c - rel.x * s;
        let da = rel.length();
        [
            self.dg,
            robot.v_pref,
            0.0,
            robot.radius,
            self.vx,
            self.vy,
            px1,
            py1,
            vx1,
            vy1,
            human.radius,
            da,
            robot.radius + human.radius,
        ]
        .map(|x| x as f32)
    }
}

/// CrowdNav's `rotate`: the joint state of the robot and one human, in the frame whose x axis
/// points from the robot to its goal (13 numbers; theta is 0 for a holonomic robot).
pub fn rotated_joint_state(robot: &FullState, human: &ObservableState) -> [f32; JOINT_STATE_DIM] {
    GoalFrame::of(robot).joint_state(robot, human)
}

/// CrowdNav's `compute_reward` for a robot at `next` among humans at `humans`.
pub fn lookahead_reward(next: &FullState, humans: &[ObservableState], time_step: f64) -> f64 {
    let mut dmin = f64::INFINITY;
    for h in humans {
        let dist = (next.position - h.position).length() - next.radius - h.radius;
        if dist < 0.0 {
            return -0.25;
        }
        dmin = dmin.min(dist);
    }
    if (next.position - next.goal).length() < next.radius {
        1.0
    } else if dmin < 0.2 {
        (dmin - 0.2) * 0.5 * time_step
    } else {
        0.0
    }
}

/// The stand-in human of an empty scene, so the network has someone to attend to: still, 10 m
/// behind the robot (away from its goal), so its joint state stays in the range training sees.
fn stand_in(robot: &FullState) -> ObservableState {
    let away = (robot.position - robot.goal).try_normalize().unwrap_or(DVec2::NEG_Y);
    ObservableState { position: robot.position + 10.0 * away, velocity: DVec2::ZERO, radius: 0.3 }
}

/// The SARL robot.
#[derive(Clone, Debug)]
pub struct Sarl {
    pub model: Arc<ValueNetwork>,
    pub device: Device,
    pub gamma: f64,
    /// Take the humans' real next states (CrowdNav's query_env) when the observation has them;
    /// else propagate them at constant velocity.
    pub query_env: bool,
    /// Exploration: with this probability a uniformly random action (training only).
    pub epsilon: f64,
    rng: crate::rng::NoiseRng,
}

impl Sarl {
    pub fn new(model: Arc<ValueNetwork>, gamma: f64, query_env: bool) -> Self {
        Self {
            model,
            device: Device::flex(),
            gamma,
            query_env,
            epsilon: 0.0,
            rng: crate::rng::NoiseRng::new(0),
        }
    }

    /// Seeds the exploration noise (training).
    pub fn with_exploration(mut self, epsilon: f64, seed: u64) -> Self {
        self.epsilon = epsilon;
        self.rng = crate::rng::NoiseRng::new(seed);
        self
    }

    /// The joint states of `robot` with each human, as a [1, humans, 13 + rays] tensor's data:
    /// each the robot's 6 numbers, then its `rays` (none where the network does not see
    /// walls), then the human's 7.
    pub fn joint_states(robot: &FullState, humans: &[ObservableState], rays: &[f32]) -> Vec<f32> {
        let mut out = Vec::with_capacity(humans.len().max(1) * (JOINT_STATE_DIM + rays.len()));
        Self::push_joint_states(robot, humans, rays, &mut out);
        out
    }

    /// The same, appended to `out`.
    fn push_joint_states(robot: &FullState, humans: &[ObservableState], rays: &[f32], out: &mut Vec<f32>) {
        let alone = [stand_in(robot)];
        let humans: &[ObservableState] = if humans.is_empty() { &alone } else { humans };
        let frame = GoalFrame::of(robot);
        for h in humans {
            let state = frame.joint_state(robot, h);
            out.extend_from_slice(&state[..SELF_STATE_DIM]);
            out.extend_from_slice(rays);
            out.extend_from_slice(&state[SELF_STATE_DIM..]);
        }
    }

    /// The rays a network seeing `rays` of them takes of `robot` (heading for its frame's goal)
    /// among `walls`: none where it does not see walls.
    pub fn rays_of(rays: usize, robot: &FullState, walls: &crate::walls::Walls) -> Vec<f32> {
        if rays == 0 { Vec::new() } else { super::onnx_policy::rays_of(robot, walls) }
    }
}

impl RobotPolicy for Sarl {
    fn name(&self) -> &'static str {
        "sarl"
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        let robot = ob.robot;
        if robot.at_goal() {
            return DVec2::ZERO;
        }
        let actions = action_space(robot.v_pref);
        if self.epsilon > 0.0 && self.rng.uniform() < self.epsilon {
            return actions[self.rng.below(actions.len())];
        }
        let dt = ob.time_step;
        let next_humans: Vec<ObservableState> = match (self.query_env, ob.human_next) {
            (true, Some(next)) => next.to_vec(),
            _ => ob
                .humans
                .iter()
                .map(|h| ObservableState { position: h.position + h.velocity * dt, ..*h })
                .collect(),
        };
        let count = next_humans.len().max(1);
        let dim = self.model.state_dim();
        let mut states = Vec::with_capacity(actions.len() * count * dim);
        let mut rewards = Vec::with_capacity(actions.len());
        // The joint states are in the frame toward the waypoint (the goal on the open floor);
        // the reward is the real goal's, and a step into a wall is a collision.
        let heading = ob.robot_heading_on();
        for &a in &actions {
            let next = FullState { position: robot.position + a * dt, velocity: a, ..heading };
            let into_wall = !ob.walls.is_empty()
                && ob.walls.clearance_along(robot.position, next.position) < robot.radius;
            let reward = if into_wall {
                -0.25
            } else {
                lookahead_reward(&FullState { goal: robot.goal, ..next }, &next_humans, dt)
            };
            rewards.push(reward);
            let rays = Self::rays_of(self.model.rays(), &next, ob.walls);
            Self::push_joint_states(&next, &next_humans, &rays, &mut states);
        }
        let input =
            Tensor::<3>::from_data(TensorData::new(states, [actions.len(), count, dim]), &self.device);
        let values: Vec<f32> =
            self.model.forward_fast(input).into_data().try_to_vec::<f32>().expect("the values should be f32");
        let discount = self.gamma.powf(dt * robot.v_pref);
        let mut best = (f64::NEG_INFINITY, DVec2::ZERO);
        for ((&a, r), v) in actions.iter().zip(&rewards).zip(&values) {
            let value = r + discount * f64::from(*v);
            if value > best.0 {
                best = (value, a);
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_action_space_is_crowdnavs() {
        let actions = action_space(1.0);
        assert_eq!(actions.len(), 81);
        assert_eq!(actions[0], DVec2::ZERO, "stop comes first");
        // Rotation-major: the first heading (0 rad) with the 5 speeds, the fastest being v_pref.
        let speeds: Vec<f64> = actions[1..6].iter().map(|a| a.length()).collect();
        assert!((speeds[4] - 1.0).abs() < 1e-12 && speeds.windows(2).all(|w| w[0] < w[1]));
        assert!((speeds[0] - (0.2f64.exp() - 1.0) / (std::f64::consts::E - 1.0)).abs() < 1e-12);
        assert!(actions[1..6].iter().all(|a| a.y.abs() < 1e-12));
    }

    #[test]
    fn the_joint_state_is_rotated_toward_the_goal() {
        let robot = FullState {
            position: DVec2::ZERO,
            velocity: DVec2::new(0.0, 0.5),
            radius: 0.3,
            goal: DVec2::new(0.0, 4.0),
            v_pref: 1.0,
            theta: 0.0,
        };
        let human =
            ObservableState { position: DVec2::new(1.0, 0.0), velocity: DVec2::new(0.0, -1.0), radius: 0.3 };
        let s = rotated_joint_state(&robot, &human);
        let expected = [4.0, 1.0, 0.0, 0.3, 0.5, 0.0, 0.0, -1.0, -1.0, 0.0, 0.3, 1.0, 0.6];
        for (a, b) in s.iter().zip(expected) {
            assert!((a - b).abs() < 1e-6, "{s:?}");
        }
    }

    #[test]
    fn the_lookahead_reward_follows_crowdnav() {
        let at = |x: f64, y: f64| FullState {
            position: DVec2::new(x, y),
            velocity: DVec2::ZERO,
            radius: 0.3,
            goal: DVec2::new(0.0, 4.0),
            v_pref: 1.0,
            theta: 0.0,
        };
        let human =
            |x: f64| ObservableState { position: DVec2::new(x, 0.0), velocity: DVec2::ZERO, radius: 0.3 };
        assert_eq!(lookahead_reward(&at(0.0, 0.0), &[human(0.5)], 0.25), -0.25);
        assert_eq!(lookahead_reward(&at(0.0, 3.9), &[human(5.0)], 0.25), 1.0);
        let danger = lookahead_reward(&at(0.0, 0.0), &[human(0.7)], 0.25);
        assert!((danger - (0.1 - 0.2) * 0.5 * 0.25).abs() < 1e-12);
        assert_eq!(lookahead_reward(&at(0.0, 0.0), &[human(3.0)], 0.25), 0.0);
    }
}
