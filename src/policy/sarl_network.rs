//! SARL's value network (CrowdNav's sarl.py): per-human features, attention over humans with a
//! global (mean) state, and the value of the joint state.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

pub use crate::config::sarl::ValueNetworkConfig;

/// The rotated joint state of the robot and one human (13 numbers).
pub const JOINT_STATE_DIM: usize = 13;
/// Its first 6 numbers are the robot's own state.
pub const SELF_STATE_DIM: usize = 6;

impl ValueNetworkConfig {
    /// The rays to the walls in the robot's own state (0 where it does not see walls).
    pub fn rays(&self) -> usize {
        if self.sees_walls { super::onnx_policy::RAYS } else { 0 }
    }
}

/// CrowdNav's `mlp`: ReLU after every layer but the last, unless `last_relu`.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
    last_relu: bool,
}

/// One dense layer's numbers, as an exported graph needs them: `y = x W + b`, then ReLU if `relu`.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseLayer {
    /// `[inputs, outputs]`, row-major.
    pub weight: Vec<f32>,
    pub bias: Vec<f32>,
    pub inputs: usize,
    pub outputs: usize,
    pub relu: bool,
}

impl DenseLayer {
    pub fn of(layer: &Linear, relu: bool) -> Self {
        let w = layer.weight.val();
        let [inputs, outputs] = w.dims();
        let weight = w.into_data().try_to_vec::<f32>().expect("weights are f32");
        let bias = match &layer.bias {
            Some(b) => b.val().into_data().try_to_vec::<f32>().expect("biases are f32"),
            None => vec![0.0; outputs],
        };
        Self { weight, bias, inputs, outputs, relu }
    }
}

impl Mlp {
    /// The layers in order, with the ReLUs `forward` applies.
    pub fn dense_layers(&self) -> Vec<DenseLayer> {
        let last = self.layers.len() - 1;
        self.layers.iter().enumerate().map(|(i, l)| DenseLayer::of(l, i != last || self.last_relu)).collect()
    }

    pub fn new(input: usize, dims: &[usize], last_relu: bool, device: &Device) -> Self {
        let sizes: Vec<usize> = std::iter::once(input).chain(dims.iter().copied()).collect();
        let layers = sizes.windows(2).map(|w| LinearConfig::new(w[0], w[1]).init(device)).collect();
        Self { layers, last_relu }
    }

    /// # Shapes
    /// [n, input] -> [n, dims.last()]
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i != last || self.last_relu {
                x = relu(x);
            }
        }
        x
    }

    /// Layers `first..` only (the fast inference path applies layer 0 itself).
    fn forward_from(&self, mut x: Tensor<2>, first: usize) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate().skip(first) {
            x = layer.forward(x);
            if i != last || self.last_relu {
                x = relu(x);
            }
        }
        x
    }

    /// The target network's soft update: `(1 - tau) self + tau online`, keeping self's ids.
    pub fn polyak(&self, online: &Mlp, tau: f64) -> Mlp {
        fn blend<const D: usize>(t: Tensor<D>, o: Tensor<D>, tau: f64) -> Tensor<D> {
            t * (1.0 - tau) + o * tau
        }
        let layers = self
            .layers
            .iter()
            .zip(&online.layers)
            .map(|(t, o)| Linear {
                weight: t.weight.clone().map(|w| blend(w, o.weight.val(), tau)),
                bias: t.bias.clone().zip(o.bias.as_ref()).map(|(b, ob)| b.map(|b| blend(b, ob.val(), tau))),
            })
            .collect();
        Mlp { layers, last_relu: self.last_relu }
    }
}

/// The value network V(joint state).
#[derive(Module, Debug)]
pub struct ValueNetwork {
    mlp1: Mlp,
    mlp2: Mlp,
    attention: Mlp,
    mlp3: Mlp,
    global_dim: usize,
    /// The rays in each joint state, after the robot's 6 numbers (0: it does not see walls).
    rays: usize,
}

impl ValueNetwork {
    pub fn new(config: &ValueNetworkConfig, device: &Device) -> Self {
        let global_dim = *config.mlp1.last().expect("mlp1 has layers");
        let rays = config.rays();
        Self {
            mlp1: Mlp::new(JOINT_STATE_DIM + rays, &config.mlp1, true, device),
            mlp2: Mlp::new(global_dim, &config.mlp2, false, device),
            attention: Mlp::new(2 * global_dim, &config.attention, false, device),
            mlp3: Mlp::new(
                config.mlp2.last().expect("mlp2 has layers") + SELF_STATE_DIM + rays,
                &config.mlp3,
                false,
                device,
            ),
            global_dim,
            rays,
        }
    }

    /// The rays each joint state carries (0 where the network does not see walls).
    pub fn rays(&self) -> usize {
        self.rays
    }

    /// A joint state's width: 13, and the rays.
    pub fn state_dim(&self) -> usize {
        JOINT_STATE_DIM + self.rays
    }

    /// The robot's own state (and its rays) of each joint state: `[batch, 6 + rays]`.
    fn self_state(&self, states: &Tensor<3>) -> Tensor<2> {
        let [batch, _, _] = states.dims();
        let own = SELF_STATE_DIM + self.rays;
        states.clone().narrow(1, 0, 1).narrow(2, 0, own).reshape([batch, own])
    }

    /// # Shapes
    /// states [batch, humans, 13 + rays] -> values [batch, 1]
    pub fn forward(&self, states: Tensor<3>) -> Tensor<2> {
        let [batch, humans, dim] = states.dims();
        let self_state = self.self_state(&states);
        let mlp1 = self.mlp1.forward(states.reshape([batch * humans, dim]));
        let mlp2 = self.mlp2.forward(mlp1.clone());
        // The global state: the mean of the humans' mlp1 features, beside each human's own.
        let global = mlp1.clone().reshape([batch, humans, self.global_dim]).mean_dim(1).repeat_dim(1, humans);
        let attention_input = Tensor::cat(vec![mlp1, global.reshape([batch * humans, self.global_dim])], 1);
        let scores = self.attention.forward(attention_input).reshape([batch, humans]);
        // Softmax over the humans (stabilised by the row maximum).
        let scores_exp = (scores.clone() - scores.max_dim(1).repeat_dim(1, humans)).exp();
        let weights = scores_exp.clone() / scores_exp.sum_dim(1).repeat_dim(1, humans);
        let [_, feature_dim] = mlp2.dims();
        let features = mlp2.reshape([batch, humans, feature_dim]);
        let weighted = (features * weights.reshape([batch, humans, 1]).repeat_dim(2, feature_dim))
            .sum_dim(1)
            .reshape([batch, feature_dim]);
        self.mlp3.forward(Tensor::cat(vec![self_state, weighted], 1))
    }
}

impl ValueNetwork {
    /// The same values as [`ValueNetwork::forward`], computed with less work for acting: the
    /// attention's first layer splits into a per-human half and a global half, and the global
    /// half is computed once per joint state instead of once per human (~12% of the MACs).
    ///
    /// # Shapes
    /// states [batch, humans, 13 + rays] -> values [batch, 1]
    pub fn forward_fast(&self, states: Tensor<3>) -> Tensor<2> {
        let [batch, humans, dim] = states.dims();
        let g = self.global_dim;
        let self_state = self.self_state(&states);
        let mlp1 = self.mlp1.forward(states.reshape([batch * humans, dim]));
        let mlp2 = self.mlp2.forward(mlp1.clone());
        let global = mlp1.clone().reshape([batch, humans, g]).mean_dim(1).reshape([batch, g]);
        let first = &self.attention.layers[0];
        let weight = first.weight.val();
        let [_, width] = weight.dims();
        let own = mlp1.matmul(weight.clone().narrow(0, 0, g)).reshape([batch, humans, width]);
        let mut shared = global.matmul(weight.narrow(0, g, g));
        if let Some(bias) = &first.bias {
            shared = shared + bias.val().reshape([1, width]);
        }
        let hidden = relu(own + shared.reshape([batch, 1, width])).reshape([batch * humans, width]);
        let scores = self.attention.forward_from(hidden, 1).reshape([batch, humans]);
        let weights = burn::tensor::activation::softmax(scores, 1);
        let [_, feature_dim] = mlp2.dims();
        let weighted = (mlp2.reshape([batch, humans, feature_dim]) * weights.reshape([batch, humans, 1]))
            .sum_dim(1)
            .reshape([batch, feature_dim]);
        self.mlp3.forward(Tensor::cat(vec![self_state, weighted], 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_path_gives_the_same_values() {
        let device = Device::flex();
        device.seed(3);
        for sees_walls in [false, true] {
            let config = ValueNetworkConfig { sees_walls, ..ValueNetworkConfig::default() };
            let network = ValueNetwork::new(&config, &device);
            let dim = network.state_dim();
            assert_eq!(dim, if sees_walls { 13 + 16 } else { 13 });
            let data: Vec<f32> = (0..7 * 4 * dim).map(|i| ((i * 37) % 23) as f32 / 5.0 - 2.0).collect();
            let states = Tensor::<3>::from_data(TensorData::new(data, [7, 4, dim]), &device);
            let slow = network.forward(states.clone()).into_data().try_to_vec::<f32>().unwrap();
            let fast = network.forward_fast(states).into_data().try_to_vec::<f32>().unwrap();
            for (a, b) in slow.iter().zip(&fast) {
                assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "{slow:?} vs {fast:?}");
            }
        }
    }
}
