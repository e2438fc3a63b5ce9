//! SAC's networks (the paper's Appendix): a squashed-Gaussian actor over (vx, vy) in [-1, 1]^2 and
//! twin critics Q(o, a), each a plain MLP over the robot's observation.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::softplus;

use super::sarl_network::Mlp;
pub use crate::config::sac::SacNetworkConfig;

/// The robot's own part of the observation: d_g, v_pref, radius, vx, vy (goal frame).
pub const ROBOT_STATE_DIM: usize = 5;
/// Each observed human: px, py, vx, vy, radius (goal frame), distance, radius sum.
pub const HUMAN_STATE_DIM: usize = 7;
/// (vx, vy) before scaling by v_pref.
pub const ACTION_DIM: usize = 2;

impl SacNetworkConfig {
    pub fn observation_dim(&self) -> usize {
        super::onnx_policy::contract_width(self.humans_observed, self.sees_walls)
    }
}

/// log sigma is kept in this range (as Haarnoja's implementation) so sampling stays finite.
const LOG_STD_MIN: f64 = -20.0;
const LOG_STD_MAX: f64 = 2.0;

/// The policy pi(a | o): a Gaussian in pre-squash space, then tanh.
#[derive(Module, Debug)]
pub struct Actor {
    trunk: Mlp,
    mean: Linear,
    log_std: Linear,
}

impl Actor {
    pub fn new(config: &SacNetworkConfig, device: &Device) -> Self {
        let width = *config.actor.last().expect("the actor has layers");
        Self {
            trunk: Mlp::new(config.observation_dim(), &config.actor, true, device),
            mean: LinearConfig::new(width, ACTION_DIM).init(device),
            log_std: LinearConfig::new(width, ACTION_DIM).init(device),
        }
    }

    /// # Shapes
    /// observations [n, obs] -> (mean, log sigma), each [n, 2]
    pub fn forward(&self, observations: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let h = self.trunk.forward(observations);
        (self.mean.forward(h.clone()), self.log_std.forward(h).clamp(LOG_STD_MIN, LOG_STD_MAX))
    }

    /// The deterministic action tanh(mean) (evaluation).
    /// The greedy action's layers: the trunk, then the mean head (tanh follows, see [`Self::greedy`]).
    pub fn greedy_layers(&self) -> Vec<super::sarl_network::DenseLayer> {
        let mut layers = self.trunk.dense_layers();
        layers.push(super::sarl_network::DenseLayer::of(&self.mean, false));
        layers
    }

    pub fn greedy(&self, observations: Tensor<2>) -> Tensor<2> {
        self.forward(observations).0.tanh()
    }

    /// A reparameterised sample a = tanh(mean + sigma eps) and its log-density.
    ///
    /// # Shapes
    /// observations [n, obs], eps [n, 2] -> (actions [n, 2], log pi [n, 1])
    pub fn sample(&self, observations: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (mean, log_std) = self.forward(observations);
        let u = mean + log_std.clone().exp() * eps.clone();
        let gaussian = (eps.square() * -0.5 - log_std).sum_dim(1)
            - 0.5 * ACTION_DIM as f64 * (std::f64::consts::TAU).ln();
        // log(1 - tanh(u)^2) = 2 (ln 2 - u - softplus(-2u)), stable for large |u|.
        let squash = ((u.clone().neg() + std::f64::consts::LN_2) - softplus(u.clone() * -2.0, 1.0)) * 2.0;
        (u.tanh(), gaussian - squash.sum_dim(1))
    }
}

/// One state-action value Q(o, a).
#[derive(Module, Debug)]
pub struct Critic {
    mlp: Mlp,
}

impl Critic {
    pub fn new(config: &SacNetworkConfig, device: &Device) -> Self {
        let mut dims = config.critic.clone();
        dims.push(1);
        Self { mlp: Mlp::new(config.observation_dim() + ACTION_DIM, &dims, false, device) }
    }

    /// # Shapes
    /// observations [n, obs], actions [n, 2] -> [n, 1]
    pub fn forward(&self, observations: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
        self.mlp.forward(Tensor::cat(vec![observations, actions], 1))
    }

    pub fn polyak(&self, online: &Critic, tau: f64) -> Critic {
        Critic { mlp: self.mlp.polyak(&online.mlp, tau) }
    }
}

/// The clipped double-Q pair, trained by one optimizer.
#[derive(Module, Debug)]
pub struct TwinCritic {
    pub q1: Critic,
    pub q2: Critic,
}

impl TwinCritic {
    pub fn new(config: &SacNetworkConfig, device: &Device) -> Self {
        Self { q1: Critic::new(config, device), q2: Critic::new(config, device) }
    }

    /// min(Q1, Q2).
    pub fn min(&self, observations: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
        self.q1
            .forward(observations.clone(), actions.clone())
            .min_pair(self.q2.forward(observations, actions))
    }

    pub fn polyak(&self, online: &TwinCritic, tau: f64) -> TwinCritic {
        TwinCritic { q1: self.q1.polyak(&online.q1, tau), q2: self.q2.polyak(&online.q2, tau) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_density_matches_the_change_of_variables() {
        let device = Device::flex();
        let config =
            SacNetworkConfig { humans_observed: 1, actor: vec![8], critic: vec![8], sees_walls: false };
        let actor = Actor::new(&config, &device);
        let obs = Tensor::<2>::from_data(TensorData::new(vec![0.3f32; 12], [1, 12]), &device);
        let eps = Tensor::<2>::from_data(TensorData::new(vec![0.7f32, -1.2], [1, 2]), &device);
        let (a, logp) = actor.sample(obs.clone(), eps);
        let (mean, log_std) = actor.forward(obs);
        let (m, s, a, logp) = (
            mean.into_data().try_to_vec::<f32>().unwrap(),
            log_std.into_data().try_to_vec::<f32>().unwrap(),
            a.into_data().try_to_vec::<f32>().unwrap(),
            logp.into_data().try_to_vec::<f32>().unwrap()[0],
        );
        let mut expected = 0.0f64;
        for k in 0..2 {
            let u = f64::from(m[k]) + f64::from(s[k]).exp() * [0.7, -1.2][k];
            assert!((u.tanh() - f64::from(a[k])).abs() < 1e-6);
            let sigma = f64::from(s[k]).exp();
            let normal = -0.5 * ((u - f64::from(m[k])) / sigma).powi(2)
                - sigma.ln()
                - 0.5 * std::f64::consts::TAU.ln();
            expected += normal - (1.0 - u.tanh().powi(2)).ln();
        }
        assert!((f64::from(logp) - expected).abs() < 1e-4, "{logp} vs {expected}");
    }
}
