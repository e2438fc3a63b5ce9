//! The SAC robot (the paper's Appendix): its observation is the robot's own state and the m nearest
//! humans' observable states, all in the frame whose x axis points to the goal (the same numbers
//! as the paper's o_i, made translation- and rotation-free); its action (vx, vy) in [-1, 1]^2 is
//! scaled by v_pref and clipped to speed v_pref.

use std::sync::{Arc, Mutex};

use bevy::math::DVec2;
use burn::prelude::*;

use super::registry::{FolderPolicy, Loaded, LoadedPolicy, PolicyFolder};
use super::sac_network::{ACTION_DIM, Actor, HUMAN_STATE_DIM, ROBOT_STATE_DIM};
use super::{FullState, ObservableState, RobotObservation, RobotPolicy};
use crate::config::sac::SacTrainingConfig;
use crate::config::{Config, RobotPolicyKind};
use crate::rng::NoiseRng;

/// The actor's weights in a SAC model folder (beside its `config.toml`).
pub const WEIGHTS_FILE: &str = "actor.bpk";

crate::model_folder! {
    /// A SAC model folder: the actor's weights and its training config.
    SacFolder, load_sac: SacTrainingConfig => Actor,
    name "SAC actor", weights WEIGHTS_FILE, fix "train one with `empowernav train sac`"
}

/// SAC in the registry: the model folder `actor.bpk` + `config.toml`; the shipped one is compiled
/// in for the browser and the Python package.
pub static SAC: FolderPolicy = FolderPolicy::of::<SacFolder>("sac", "SAC", Some(embedded));

/// SAC trained on the open floor and every walled scenario, observing contract 2
/// (`assets/configs/sac-walls.toml`): the model folder `sac-walls/`. Not compiled in.
pub static SAC_WALLS: FolderPolicy = FolderPolicy::of::<SacFolder>("sac-walls", "SAC (walls)", None);

/// A loaded SAC actor and what it observes.
#[derive(Debug)]
pub struct SacModel {
    pub actor: Arc<Actor>,
    pub network: super::sac_network::SacNetworkConfig,
}

impl PolicyFolder for SacFolder {
    fn model(actor: Actor, config: SacTrainingConfig) -> Arc<dyn LoadedPolicy> {
        Arc::new(SacModel { actor: Arc::new(actor), network: config.network })
    }
}

impl LoadedPolicy for SacModel {
    fn robot(&self, _: RobotPolicyKind, _: &Config) -> Box<dyn RobotPolicy> {
        Box::new(Sac::new(self.actor.clone(), &self.network))
    }
}

/// The shipped model, compiled in (the browser and the Python package have no assets folder).
fn embedded() -> Loaded {
    SacFolder::shipped(crate::shipped_model!("sac", "actor.bpk"))
}

/// Stands in for a missing human: still, 20 m behind the robot.
const PADDING: [f32; HUMAN_STATE_DIM] = [-20.0, 0.0, 0.0, 0.0, 0.3, 20.0, 0.6];

/// The observation vector of `robot` among `humans`, with the `m` nearest humans, nearest first.
pub fn observation(robot: &FullState, humans: &[ObservableState], m: usize) -> Vec<f32> {
    let d = robot.goal - robot.position;
    let (s, c) = d.y.atan2(d.x).sin_cos();
    let rotate = |v: DVec2| DVec2::new(v.x * c + v.y * s, v.y * c - v.x * s);
    let v = rotate(robot.velocity);
    let mut out = Vec::with_capacity(ROBOT_STATE_DIM + HUMAN_STATE_DIM * m);
    out.extend([d.length(), robot.v_pref, robot.radius, v.x, v.y].map(|x| x as f32));
    let mut nearest: Vec<(f64, &ObservableState)> =
        humans.iter().map(|h| ((h.position - robot.position).length(), h)).collect();
    // Ties keep scene order, so the observation is a function of the state alone.
    nearest.sort_by(|a, b| a.0.total_cmp(&b.0));
    for k in 0..m {
        match nearest.get(k) {
            Some(&(dist, h)) => {
                let p = rotate(h.position - robot.position);
                let hv = rotate(h.velocity);
                out.extend([p.x, p.y, hv.x, hv.y, h.radius, dist, robot.radius + h.radius].map(|x| x as f32));
            }
            None => out.extend(PADDING),
        }
    }
    out
}

/// The velocity an action in [-1, 1]^2 asks for: scaled by v_pref, never faster than v_pref.
pub fn velocity_of(action: [f32; ACTION_DIM], v_pref: f64) -> DVec2 {
    let a = DVec2::new(f64::from(action[0]), f64::from(action[1]));
    v_pref * a / a.length().max(1.0)
}

/// What an actor observing `m` humans (and the walls, where `sees_walls`) observes of a robot
/// heading for `waypoint`: the humans, and its rays, in the frame toward the waypoint (the ONNX
/// contract 2 where it sees walls; contract 1, toward the waypoint, where not).
pub fn observation_for(
    m: usize,
    sees_walls: bool,
    robot: &FullState,
    humans: &[ObservableState],
    walls: &crate::walls::Walls,
    waypoint: DVec2,
) -> Vec<f32> {
    if sees_walls {
        super::onnx_policy::contract_observation(robot, humans, m, Some((walls, waypoint)))
    } else {
        observation(&FullState { goal: waypoint, ..*robot }, humans, m)
    }
}

/// The greedy actor as an ONNX graph (the policy contract of the README's "Evaluate your own
/// policy"): input `observation` `[batch, 5 + 7 m]` as [`observation`] builds it (contract 2's
/// `[batch, 5 + 7 m + 16]` for an actor that sees walls), output `action` `[batch, 2]` = tanh of
/// the mean head, which [`velocity_of`] turns into a velocity.
pub fn actor_onnx(actor: &Actor, network: &super::sac_network::SacNetworkConfig) -> crate::onnx::Model {
    use super::onnx_policy::{contract_graph_of, node};
    use crate::onnx::model::Tensor as OnnxTensor;
    let mut graph = contract_graph_of(network.humans_observed, network.sees_walls);
    let mut x = "observation".to_string();
    for (i, layer) in actor.greedy_layers().iter().enumerate() {
        let (w, b, y) = (format!("w{i}"), format!("b{i}"), format!("dense{i}"));
        let dims = [layer.inputs as i64, layer.outputs as i64];
        graph.initializers.push(OnnxTensor {
            name: w.clone(),
            dims: dims.to_vec(),
            data: layer.weight.clone(),
        });
        graph.initializers.push(OnnxTensor {
            name: b.clone(),
            dims: vec![dims[1]],
            data: layer.bias.clone(),
        });
        graph.nodes.push(node("Gemm", vec![x, w, b], y.clone()));
        x = y;
        if layer.relu {
            let r = format!("relu{i}");
            graph.nodes.push(node("Relu", vec![x], r.clone()));
            x = r;
        }
    }
    graph.nodes.push(node("Tanh", vec![x], "action".into()));
    super::onnx_policy::model_of(graph)
}

/// The actions a stochastic SAC robot took, in order (read by training).
pub type ActionLog = Arc<Mutex<Vec<[f32; ACTION_DIM]>>>;

/// The SAC robot: greedy tanh(mean) by default; sampling with a log for training.
#[derive(Clone, Debug)]
pub struct Sac {
    pub actor: Arc<Actor>,
    pub humans_observed: usize,
    /// Observes the walls (the rays of the ONNX contract 2).
    pub sees_walls: bool,
    device: Device,
    exploration: Option<(NoiseRng, ActionLog)>,
}

impl Sac {
    pub fn new(actor: Arc<Actor>, network: &super::sac_network::SacNetworkConfig) -> Self {
        let (humans_observed, sees_walls) = (network.humans_observed, network.sees_walls);
        Self { actor, humans_observed, sees_walls, device: Device::flex(), exploration: None }
    }

    /// What the actor observes in `ob`.
    pub fn observe(&self, ob: &RobotObservation) -> Vec<f32> {
        let (m, walls) = (self.humans_observed, self.sees_walls);
        observation_for(m, walls, &ob.robot, ob.humans, ob.walls, ob.waypoint)
    }

    /// Samples from the policy instead, recording each action in `log`.
    pub fn with_exploration(mut self, seed: u64, log: ActionLog) -> Self {
        self.exploration = Some((NoiseRng::new(seed), log));
        self
    }
}

impl RobotPolicy for Sac {
    fn name(&self) -> &'static str {
        "sac"
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        let robot = ob.robot;
        let obs = self.observe(ob);
        let input = Tensor::<2>::from_data(TensorData::new(obs, [1, self.observation_len()]), &self.device);
        let action = match &mut self.exploration {
            Some((rng, log)) => {
                let eps = Tensor::<2>::from_data(TensorData::new(rng.normals(2), [1, 2]), &self.device);
                let a = to_action(self.actor.sample(input, eps).0);
                log.lock().expect("the action log is not poisoned").push(a);
                a
            }
            None => {
                if robot.at_goal() {
                    return DVec2::ZERO;
                }
                to_action(self.actor.greedy(input))
            }
        };
        velocity_of(action, robot.v_pref)
    }
}

impl Sac {
    fn observation_len(&self) -> usize {
        super::onnx_policy::contract_width(self.humans_observed, self.sees_walls)
    }
}

fn to_action(t: Tensor<2>) -> [f32; ACTION_DIM] {
    let v = t.into_data().try_to_vec::<f32>().expect("actions are f32");
    [v[0], v[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_observation_is_in_the_goal_frame_with_the_nearest_first() {
        let robot = FullState {
            position: DVec2::ZERO,
            velocity: DVec2::new(0.0, 0.5),
            radius: 0.3,
            goal: DVec2::new(0.0, 4.0),
            v_pref: 1.0,
            theta: 0.0,
        };
        let human = |x: f64| ObservableState {
            position: DVec2::new(x, 0.0),
            velocity: DVec2::new(0.0, -1.0),
            radius: 0.3,
        };
        let o = observation(&robot, &[human(3.0), human(1.0)], 3);
        assert_eq!(o.len(), 5 + 7 * 3);
        let expected_robot = [4.0, 1.0, 0.3, 0.5, 0.0];
        let expected_first = [0.0, -1.0, -1.0, 0.0, 0.3, 1.0, 0.6];
        for (a, b) in o.iter().zip(expected_robot.iter().chain(&expected_first)) {
            assert!((a - b).abs() < 1e-6, "{o:?}");
        }
        assert!((o[12 + 5] - 3.0).abs() < 1e-6, "the farther human comes second");
        assert_eq!(o[19..], PADDING, "a missing third human is padded");
    }

    #[test]
    fn actions_are_scaled_by_v_pref_and_clipped_to_it() {
        assert_eq!(velocity_of([0.5, 0.0], 1.2), DVec2::new(0.6, 0.0));
        let v = velocity_of([1.0, 1.0], 1.0);
        assert!((v.length() - 1.0).abs() < 1e-12 && (v.x - v.y).abs() < 1e-12);
    }
}
