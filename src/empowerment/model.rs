//! The three networks (burn): source w(a | z), transition T(z, a), planning q(a | z, z').
//!
//! Actions live pre-squash as u (a = v_max * tanh(u) when squashing); both Gaussians are over u
//! with a floor on their standard deviation.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::{relu, sigmoid, softplus};

use super::config::{EstimatorConfig, NetworkWidths, TransitionKind};

/// Actions are 2-d velocities.
pub const ACTION_DIM: usize = 2;

/// The three networks' weights in a model folder (beside the store's `config.toml`).
pub const WEIGHTS_FILE: &str = "model.bpk";

/// A multi-layer perceptron: ReLU between layers, none after the last.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    pub fn new(sizes: &[usize], device: &Device) -> Self {
        let layers = sizes.windows(2).map(|w| LinearConfig::new(w[0], w[1]).init(device)).collect();
        Self { layers }
    }

    /// # Shapes
    /// [n, sizes[0]] -> [n, sizes.last()]
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.forward_from(x, 0)
    }

    /// Layers `first..` on `x` (the input of layer `first`).
    fn forward_from(&self, mut x: Tensor<2>, first: usize) -> Tensor<2> {
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate().skip(first) {
            x = layer.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }

    /// [`Mlp::forward`] of each row of `rows` joined with its group's row of `groups`, with less
    /// work when many rows share a group (scoring: M samples per human). Rows `i m..(i + 1) m`
    /// belong to group `i`, and the joined input is `[rows, groups]` or, with `groups_first`,
    /// `[groups, rows]`. The first layer splits into its two halves, W [r; g] + b =
    /// W_r r + (W_g g + b), and the group half is computed once per group instead of once per
    /// row. The same values up to rounding.
    ///
    /// # Shapes
    /// rows [n * m, r], groups [n, g] -> [n * m, sizes.last()]
    pub fn forward_grouped(&self, rows: Tensor<2>, groups: Tensor<2>, groups_first: bool) -> Tensor<2> {
        let [rows_n, r] = rows.dims();
        let [n, g] = groups.dims();
        let m = rows_n.checked_div(n).unwrap_or(0);
        let first = &self.layers[0];
        let weight = first.weight.val();
        let [_, width] = weight.dims();
        let (row_at, group_at) = if groups_first { (g, 0) } else { (0, r) };
        let own = rows.matmul(weight.clone().narrow(0, row_at, r)).reshape([n, m, width]);
        let mut shared = groups.matmul(weight.narrow(0, group_at, g));
        if let Some(bias) = &first.bias {
            shared = shared + bias.val().reshape([1, width]);
        }
        let mut x = (own + shared.reshape([n, 1, width])).reshape([rows_n, width]);
        if self.layers.len() > 1 {
            x = relu(x);
        }
        self.forward_from(x, 1)
    }
}

/// A diagonal Gaussian over u.
#[derive(Clone, Debug)]
pub struct Gaussian {
    /// [n, 2]
    pub mean: Tensor<2>,
    /// [n, 2], at least sigma_min
    pub std: Tensor<2>,
}

impl Gaussian {
    /// From a head's raw output [n, 4] = (mean, pre-softplus std).
    fn from_head(out: Tensor<2>, sigma_min: f64) -> Self {
        let mean = out.clone().narrow(1, 0, ACTION_DIM);
        let std = softplus(out.narrow(1, ACTION_DIM, ACTION_DIM), 1.0).add_scalar(sigma_min);
        Self { mean, std }
    }

    /// log N(u; mean, std) summed over the action dimensions.
    ///
    /// # Shapes
    /// u [n, 2] -> [n, 1]
    pub fn log_prob(&self, u: Tensor<2>) -> Tensor<2> {
        let z = (u - self.mean.clone()) / self.std.clone();
        let log_norm = 0.5 * (2.0 * std::f64::consts::PI).ln();
        (z.square().mul_scalar(-0.5) - self.std.clone().log()).sub_scalar(log_norm).sum_dim(1)
    }

    /// u = mean + std * eps (reparameterised).
    pub fn sample(&self, eps: Tensor<2>) -> Tensor<2> {
        self.mean.clone() + self.std.clone() * eps
    }

    /// Rows repeated `m` times each: [n, 2] -> [n * m, 2].
    pub fn repeat_rows(&self, m: usize) -> Self {
        Self { mean: repeat_rows(self.mean.clone(), m), std: repeat_rows(self.std.clone(), m) }
    }
}

/// Each row repeated `m` times in place: [n, d] -> [n * m, d].
pub fn repeat_rows(x: Tensor<2>, m: usize) -> Tensor<2> {
    let [n, d] = x.dims();
    x.unsqueeze_dim::<3>(1).repeat_dim(1, m).reshape([n * m, d])
}

/// log |da/du| for a = v_max * tanh(u), summed over dimensions, in a stable form:
/// log(1 - tanh(u)^2) = 2 (ln 2 - u - softplus(-2u)).
///
/// # Shapes
/// u [n, 2], v_max [n, 1] -> [n, 1]
pub fn squash_log_det(u: Tensor<2>, v_max: Tensor<2>) -> Tensor<2> {
    let log_one_minus_tanh_sq = (softplus(u.clone().mul_scalar(-2.0), 1.0) + u)
        .mul_scalar(-2.0)
        .add_scalar(2.0 * std::f64::consts::LN_2);
    log_one_minus_tanh_sq.sum_dim(1) + v_max.log().mul_scalar(ACTION_DIM as f64)
}

/// The source policy w(a | z).
#[derive(Module, Debug)]
pub struct SourceNet {
    body: Mlp,
}

impl SourceNet {
    pub fn new(z_dim: usize, widths: &NetworkWidths, device: &Device) -> Self {
        let sizes: Vec<usize> = std::iter::once(z_dim)
            .chain(widths.source_hidden.iter().copied())
            .chain([2 * ACTION_DIM])
            .collect();
        Self { body: Mlp::new(&sizes, device) }
    }

    /// # Shapes
    /// z [n, z_dim] -> Gaussian over u [n, 2]
    pub fn forward(&self, z: Tensor<2>, sigma_min: f64) -> Gaussian {
        Gaussian::from_head(self.body.forward(z), sigma_min)
    }
}

/// The floor (m/s) on the stochastic transition's velocity standard deviation: a next map's
/// velocities are compared at 0.1 m/s, and without a floor the learned variance of a cell that is
/// always empty would shrink until the mean's slightest dependence on a is decodable again.
pub const VELOCITY_SIGMA_MIN: f64 = 0.05;

/// The stochastic transition's distribution over next maps.
#[derive(Clone, Debug)]
pub struct NextMapDistribution {
    /// [n, cells]
    pub occupancy_logits: Tensor<2>,
    /// [n, 2 cells]: vx of every cell, then vy.
    pub velocity_mean: Tensor<2>,
    /// [n, 2 cells], at least [`VELOCITY_SIGMA_MIN`].
    pub velocity_std: Tensor<2>,
}

impl NextMapDistribution {
    /// A next map drawn with `uniform` [n, cells] in [0, 1) and `normal` [n, 2 cells]: each cell
    /// occupied with its probability, its velocity Gaussian where occupied and 0 where not (as an
    /// occupancy map holds it).
    pub fn sample(&self, uniform: Tensor<2>, normal: Tensor<2>) -> Tensor<2> {
        let occupied = uniform.lower(sigmoid(self.occupancy_logits.clone())).float();
        let mask = Tensor::cat(vec![occupied.clone(), occupied.clone()], 1);
        let velocity = (self.velocity_mean.clone() + self.velocity_std.clone() * normal) * mask;
        Tensor::cat(vec![occupied, velocity], 1)
    }

    /// The mean map: occupancy probabilities and mean velocities weighted by them.
    pub fn mean(&self) -> Tensor<2> {
        let p = sigmoid(self.occupancy_logits.clone());
        let mask = Tensor::cat(vec![p.clone(), p.clone()], 1);
        Tensor::cat(vec![p, self.velocity_mean.clone() * mask], 1)
    }

    /// -log p(z') per row, averaged over the numbers: Bernoulli cross-entropy of the occupancies
    /// and the Gaussian negative log-likelihood of the velocities of occupied cells.
    pub fn nll(&self, z_next: Tensor<2>) -> Tensor<1> {
        let [_, cells] = self.occupancy_logits.dims();
        let y = z_next.clone().narrow(1, 0, cells);
        let v = z_next.narrow(1, cells, 2 * cells);
        let l = self.occupancy_logits.clone();
        let bce = softplus(l.clone(), 1.0) - l * y.clone();
        let mask = Tensor::cat(vec![y.clone(), y], 1);
        let z = (v - self.velocity_mean.clone()) / self.velocity_std.clone();
        let gaussian = (z.square().mul_scalar(0.5) + self.velocity_std.clone().log()) * mask;
        bce.mean() + gaussian.mean()
    }
}

/// The transition T(z, a) -> z': a point estimate (occupancy through a sigmoid), or a
/// distribution over next maps ([`TransitionKind::Stochastic`]).
#[derive(Module, Debug)]
pub struct TransitionNet {
    action_in: Linear,
    state_in: Linear,
    body: Mlp,
    cells: usize,
    stochastic: bool,
}

impl TransitionNet {
    pub fn new(
        z_dim: usize,
        cells: usize,
        kind: TransitionKind,
        widths: &NetworkWidths,
        device: &Device,
    ) -> Self {
        let stochastic = kind == TransitionKind::Stochastic && cells > 0;
        // Stochastic: occupancy logits, velocity means and pre-softplus velocity stds.
        let out = if stochastic { 5 * cells } else { z_dim };
        let joined = widths.transition_action + widths.transition_state;
        let sizes: Vec<usize> =
            std::iter::once(joined).chain(widths.transition_hidden.iter().copied()).chain([out]).collect();
        Self {
            action_in: LinearConfig::new(ACTION_DIM, widths.transition_action).init(device),
            state_in: LinearConfig::new(z_dim, widths.transition_state).init(device),
            body: Mlp::new(&sizes, device),
            cells,
            stochastic,
        }
    }

    /// Whether this transition is a distribution.
    pub fn is_stochastic(&self) -> bool {
        self.stochastic
    }

    /// The stochastic transition's distribution (the deterministic one has none).
    ///
    /// # Shapes
    /// state features [n, transition_state], a [n, 2] -> per cell [n, cells], [n, 2 cells] x 2
    pub fn distribution_with_state(&self, state: Tensor<2>, a: Tensor<2>) -> Option<NextMapDistribution> {
        if !self.stochastic {
            return None;
        }
        let joined = Tensor::cat(vec![relu(self.action_in.forward(a)), state], 1);
        let out = self.body.forward(joined);
        let c = self.cells;
        Some(NextMapDistribution {
            occupancy_logits: out.clone().narrow(1, 0, c),
            velocity_mean: out.clone().narrow(1, c, 2 * c),
            velocity_std: softplus(out.narrow(1, 3 * c, 2 * c), 1.0).add_scalar(VELOCITY_SIGMA_MIN),
        })
    }

    /// The stochastic transition's distribution for (z, a).
    pub fn distribution(&self, z: Tensor<2>, a: Tensor<2>) -> Option<NextMapDistribution> {
        self.distribution_with_state(self.state_features(z), a)
    }

    /// # Shapes
    /// z [n, z_dim], a [n, 2] -> z' [n, z_dim]
    pub fn forward(&self, z: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
        self.forward_with_state(self.state_features(z), a)
    }

    /// The state branch alone, so it can be computed once per human for many actions.
    ///
    /// # Shapes
    /// z [n, z_dim] -> [n, transition_state]
    pub fn state_features(&self, z: Tensor<2>) -> Tensor<2> {
        relu(self.state_in.forward(z))
    }

    /// The point estimate, or the stochastic transition's mean map.
    ///
    /// # Shapes
    /// state features [n, transition_state], a [n, 2] -> z' [n, z_dim]
    pub fn forward_with_state(&self, state: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
        if let Some(d) = self.distribution_with_state(state.clone(), a.clone()) {
            return d.mean();
        }
        let joined = Tensor::cat(vec![relu(self.action_in.forward(a)), state], 1);
        self.map_of(self.body.forward(joined))
    }

    /// [`TransitionNet::forward_with_state`] for `m` actions per human, each human's state
    /// features once ([`Mlp::forward_grouped`]): the same maps up to rounding.
    ///
    /// # Shapes
    /// state features [n, transition_state], a [n * m, 2] -> z' [n * m, z_dim]
    pub fn forward_samples(&self, state: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
        let [n, _] = state.dims();
        let [rows, _] = a.dims();
        if self.stochastic || n == 0 {
            return self.forward_with_state(repeat_rows(state, rows / n.max(1)), a);
        }
        self.map_of(self.body.forward_grouped(relu(self.action_in.forward(a)), state, false))
    }

    /// The body's output as a map: occupancy through a sigmoid, the rest as it is.
    fn map_of(&self, out: Tensor<2>) -> Tensor<2> {
        let [_, z_dim] = out.dims();
        if self.cells == 0 {
            return out;
        }
        let occupancy = sigmoid(out.clone().narrow(1, 0, self.cells));
        let rest = out.narrow(1, self.cells, z_dim - self.cells);
        Tensor::cat(vec![occupancy, rest], 1)
    }
}

/// The planning network q(a | z, z').
#[derive(Module, Debug)]
pub struct PlanningNet {
    state_in: Linear,
    next_in: Linear,
    body: Mlp,
}

impl PlanningNet {
    pub fn new(z_dim: usize, widths: &NetworkWidths, device: &Device) -> Self {
        let joined = widths.planning_state + widths.planning_next;
        let sizes: Vec<usize> = std::iter::once(joined)
            .chain(widths.planning_hidden.iter().copied())
            .chain([2 * ACTION_DIM])
            .collect();
        Self {
            state_in: LinearConfig::new(z_dim, widths.planning_state).init(device),
            next_in: LinearConfig::new(z_dim, widths.planning_next).init(device),
            body: Mlp::new(&sizes, device),
        }
    }

    /// # Shapes
    /// z [n, z_dim], z' [n, z_dim] -> Gaussian over u [n, 2]
    pub fn forward(&self, z: Tensor<2>, z_next: Tensor<2>, sigma_min: f64) -> Gaussian {
        self.forward_with_state(self.state_features(z), z_next, sigma_min)
    }

    /// The z branch alone, computed once per human for many z'.
    ///
    /// # Shapes
    /// z [n, z_dim] -> [n, planning_state]
    pub fn state_features(&self, z: Tensor<2>) -> Tensor<2> {
        relu(self.state_in.forward(z))
    }

    /// # Shapes
    /// state features [n, planning_state], z' [n, z_dim] -> Gaussian over u [n, 2]
    pub fn forward_with_state(&self, state: Tensor<2>, z_next: Tensor<2>, sigma_min: f64) -> Gaussian {
        let joined = Tensor::cat(vec![state, relu(self.next_in.forward(z_next))], 1);
        Gaussian::from_head(self.body.forward(joined), sigma_min)
    }

    /// [`PlanningNet::forward_with_state`] for `m` next maps per human, each human's state
    /// features once ([`Mlp::forward_grouped`]; at the paper's widths this is about 40 % of the
    /// planning network's work): the same Gaussians up to rounding.
    ///
    /// # Shapes
    /// state features [n, planning_state], z' [n * m, z_dim] -> Gaussian over u [n * m, 2]
    pub fn forward_samples(&self, state: Tensor<2>, z_next: Tensor<2>, sigma_min: f64) -> Gaussian {
        let next = relu(self.next_in.forward(z_next));
        Gaussian::from_head(self.body.forward_grouped(next, state, true), sigma_min)
    }
}

/// The three networks together.
#[derive(Module, Debug)]
pub struct EmpowermentModel {
    pub source: SourceNet,
    pub transition: TransitionNet,
    pub planning: PlanningNet,
}

impl EmpowermentModel {
    pub fn new(config: &EstimatorConfig, device: &Device) -> Self {
        let z_dim = config.map.len();
        Self {
            source: SourceNet::new(z_dim, &config.widths, device),
            transition: TransitionNet::new(
                z_dim,
                config.map.cells(),
                config.transition,
                &config.widths,
                device,
            ),
            planning: PlanningNet::new(z_dim, &config.widths, device),
        }
    }
}

/// The action from u: v_max * tanh(u) when squashing, else u.
///
/// # Shapes
/// u [n, 2], v_max [n, 1] -> a [n, 2]
pub fn action_of(u: Tensor<2>, v_max: Tensor<2>, squash: bool) -> Tensor<2> {
    if squash { u.tanh() * v_max.repeat_dim(1, ACTION_DIM) } else { u }
}

/// The noise a stochastic transition samples next maps with: uniforms [rows, cells] and standard
/// normals [rows, 2 cells].
pub struct NextMapNoise {
    pub uniform: Tensor<2>,
    pub normal: Tensor<2>,
}

/// E_hat per row: the mean over M samples of log q(u | z, z') - log w(u | z), with z' = T(z, a(u))
/// (deterministic) or z' ~ T(. | z, a(u)) drawn with `next` (stochastic). With squashing, both
/// densities carry the same tanh correction at the same u, so it cancels here.
///
/// # Shapes
/// z [n, z_dim], v_max [n, 1], eps [n * M, 2] -> [n]
pub fn empowerment(
    model: &EmpowermentModel,
    z: Tensor<2>,
    v_max: Tensor<2>,
    eps: Tensor<2>,
    next: Option<NextMapNoise>,
    m: usize,
    config: &EstimatorConfig,
) -> Tensor<1> {
    let [n, _] = z.dims();
    // Whatever depends on z alone is computed once per human, then repeated for the M samples.
    let w = model.source.forward(z.clone(), config.sigma_min).repeat_rows(m);
    let transition_state = model.transition.state_features(z.clone());
    let planning_state = model.planning.state_features(z);
    let u = w.sample(eps);
    let a = action_of(u.clone(), repeat_rows(v_max, m), config.squash);
    let z_next = match next {
        Some(noise) if model.transition.is_stochastic() => model
            .transition
            .distribution_with_state(repeat_rows(transition_state, m), a)
            .expect("a stochastic transition has a distribution")
            .sample(noise.uniform, noise.normal),
        _ => model.transition.forward_samples(transition_state, a),
    };
    let q = model.planning.forward_samples(planning_state, z_next, config.sigma_min);
    let bound = q.log_prob(u.clone()) - w.log_prob(u);
    bound.reshape([n, m]).mean_dim(1).reshape([n])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Tensor<2>, b: Tensor<2>) {
        let a = a.into_data().try_to_vec::<f32>().unwrap();
        let b = b.into_data().try_to_vec::<f32>().unwrap();
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-5 * x.abs().max(1.0), "{x} vs {y}");
        }
    }

    #[test]
    fn the_grouped_paths_give_the_repeated_paths_values() {
        let device = Device::flex();
        device.seed(5);
        // The paper's widths, and extra hidden layers on both (the split is of the first layer).
        let deeper = NetworkWidths {
            transition_hidden: vec![64],
            planning_hidden: vec![96, 32],
            ..Default::default()
        };
        for widths in [NetworkWidths::default(), deeper] {
            let config = EstimatorConfig { widths, ..EstimatorConfig::default() };
            let model = EmpowermentModel::new(&config, &device);
            let (n, m, z_dim) = (3, 4, config.map.len());
            let data = |rows: usize, cols: usize, k: usize| {
                let v: Vec<f32> = (0..rows * cols).map(|i| ((i * k) % 17) as f32 / 8.0 - 1.0).collect();
                Tensor::<2>::from_data(TensorData::new(v, [rows, cols]), &device)
            };
            let (z, a, z_next) = (data(n, z_dim, 7), data(n * m, ACTION_DIM, 5), data(n * m, z_dim, 11));
            let state = model.transition.state_features(z.clone());
            close(
                model.transition.forward_samples(state.clone(), a.clone()),
                model.transition.forward_with_state(repeat_rows(state, m), a),
            );
            let state = model.planning.state_features(z);
            let fast = model.planning.forward_samples(state.clone(), z_next.clone(), 0.05);
            let slow = model.planning.forward_with_state(repeat_rows(state, m), z_next, 0.05);
            close(fast.mean, slow.mean);
            close(fast.std, slow.std);
        }
    }
}
