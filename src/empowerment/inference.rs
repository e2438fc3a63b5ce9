//! A trained estimator: load a model folder (config + weights) and estimate E_hat for a batch of
//! humans in one forward pass.

use std::path::Path;

use burn::prelude::*;

use super::config::EstimatorConfig;
use super::model::{ACTION_DIM, EmpowermentModel, NextMapNoise, WEIGHTS_FILE, action_of, empowerment};
use crate::rng::NoiseRng;
use crate::store::StoreError;

/// Noise for `rows` sampled next maps of `cells` cells (drawn after the action samples, so a
/// deterministic estimator's stream is unchanged).
pub fn next_map_noise(rows: usize, cells: usize, rng: &mut NoiseRng, device: &Device) -> NextMapNoise {
    let uniform: Vec<f32> = (0..rows * cells).map(|_| rng.uniform() as f32).collect();
    NextMapNoise {
        uniform: Tensor::<2>::from_data(TensorData::new(uniform, [rows, cells]), device),
        normal: Tensor::<2>::from_data(
            TensorData::new(rng.normals(rows * 2 * cells), [rows, 2 * cells]),
            device,
        ),
    }
}

/// The shipped estimators' folders in a models folder (`assets/models`): the paper's for the open
/// floor, the paper's whose maps see walls (scenes with walls), and the stochastic transition's.
pub const PAPER_FOLDER: &str = "empowerment";
pub const WALLS_FOLDER: &str = "empowerment-walls";
pub const STOCHASTIC_FOLDER: &str = "empowerment-stochastic";

/// The paper estimator's folder for a scene with walls or without.
pub fn paper_folder(walled: bool) -> &'static str {
    if walled { WALLS_FOLDER } else { PAPER_FOLDER }
}

/// The estimator, ready to score (no autodiff).
#[derive(Debug)]
pub struct Estimator {
    pub config: EstimatorConfig,
    model: EmpowermentModel,
    device: Device,
}

impl Estimator {
    pub fn new(config: EstimatorConfig, model: EmpowermentModel) -> Self {
        let device = Device::flex();
        Self { config, model: model.valid(), device }
    }

    /// The files of the model folder `dir` that its scores depend on.
    pub fn files(dir: &Path) -> [std::path::PathBuf; 2] {
        [dir.join(WEIGHTS_FILE), dir.join(crate::store::CONFIG_FILE)]
    }

    /// Loads a model folder (`store::load_model`: checksums, config ranges, fit, finite weights).
    /// The humans it was trained on (recorded, or CrowdNav's where the folder predates that).
    pub fn domain(&self) -> super::domain::TrainingDomain {
        let mut domain = self
            .config
            .domain
            .clone()
            .unwrap_or_else(|| super::domain::TrainingDomain::of(&crate::config::Config::default()));
        domain.sees_walls = self.config.map.walls;
        domain
    }

    pub fn load(dir: &Path) -> Result<Self, StoreError> {
        let device = Device::flex();
        let build = |c: &EstimatorConfig| EmpowermentModel::new(c, &device);
        let fix = "train one with `empowernav empowerment train`";
        let (model, config) =
            crate::store::load_model(dir, WEIGHTS_FILE, fix, EstimatorConfig::from_toml, build)?;
        Ok(Self { config, model, device })
    }

    /// An estimator compiled into the binary (the browser build): config text, weights and the
    /// folder's `SHA256SUMS` text.
    pub fn from_embedded(config_toml: &str, weights: &'static [u8], sums: &str) -> Result<Self, StoreError> {
        let device = Device::flex();
        let build = |c: &EstimatorConfig| EmpowermentModel::new(c, &device);
        let files = (config_toml, weights, sums);
        let (model, config) = crate::store::load_embedded_model(
            "shipped empowerment model",
            WEIGHTS_FILE,
            files,
            EstimatorConfig::from_toml,
            build,
        )?;
        Ok(Self { config, model, device })
    }

    /// E_hat (nats) for each of `n` humans: `maps` is [n, z_dim] row-major, `v_max` [n].
    /// `rng` draws the M action samples per human.
    pub fn estimate(&self, maps: &[f32], v_max: &[f32], rng: &mut NoiseRng) -> Vec<f32> {
        let n = v_max.len();
        if n == 0 {
            return Vec::new();
        }
        let z_dim = self.config.map.len();
        assert_eq!(maps.len(), n * z_dim, "maps should hold one map per human");
        let m = self.config.samples;
        let z = Tensor::<2>::from_data(TensorData::new(maps.to_vec(), [n, z_dim]), &self.device);
        let v = Tensor::<2>::from_data(TensorData::new(v_max.to_vec(), [n, 1]), &self.device);
        let eps = Tensor::<2>::from_data(
            TensorData::new(rng.normals(n * m * ACTION_DIM), [n * m, ACTION_DIM]),
            &self.device,
        );
        let next = self
            .model
            .transition
            .is_stochastic()
            .then(|| next_map_noise(n * m, self.config.map.cells(), rng, &self.device));
        empowerment(&self.model, z, v, eps, next, m, &self.config)
            .into_data()
            .try_to_vec::<f32>()
            .expect("the estimate should be f32")
    }

    /// One human's options, for the teaching view: `k` actions drawn from its source policy
    /// w(a | z) (in the map's frame) and, for each, the transition network's predicted next map
    /// T(z, a) (occupancies in [0, 1], then velocities, as [`super::occupancy_map`]).
    pub fn options(
        &self,
        map: &[f32],
        v_max: f32,
        k: usize,
        rng: &mut NoiseRng,
    ) -> Vec<([f32; 2], Vec<f32>)> {
        let z_dim = self.config.map.len();
        assert_eq!(map.len(), z_dim, "one map");
        if k == 0 {
            return Vec::new();
        }
        let z = Tensor::<2>::from_data(TensorData::new(map.repeat(k), [k, z_dim]), &self.device);
        let v = Tensor::<2>::from_data(TensorData::new(vec![v_max; k], [k, 1]), &self.device);
        let eps = Tensor::<2>::from_data(
            TensorData::new(rng.normals(k * ACTION_DIM), [k, ACTION_DIM]),
            &self.device,
        );
        let u = self.model.source.forward(z.clone(), self.config.sigma_min).sample(eps);
        let a = action_of(u, v, self.config.squash);
        let next = self.model.transition.forward(z, a.clone());
        let a = a.into_data().try_to_vec::<f32>().expect("f32 actions");
        let next = next.into_data().try_to_vec::<f32>().expect("f32 maps");
        (0..k).map(|i| ([a[2 * i], a[2 * i + 1]], next[i * z_dim..(i + 1) * z_dim].to_vec())).collect()
    }
}
