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
    let (uniform, normal) = next_map_draws(rows, cells, rng);
    next_map_tensors(uniform, normal, rows, cells, device)
}

/// The numbers of [`next_map_noise`], in the order it draws them: uniforms, then normals.
fn next_map_draws(rows: usize, cells: usize, rng: &mut NoiseRng) -> (Vec<f32>, Vec<f32>) {
    let uniform: Vec<f32> = (0..rows * cells).map(|_| rng.uniform() as f32).collect();
    (uniform, rng.normals(rows * 2 * cells))
}

fn next_map_tensors(
    uniform: Vec<f32>,
    normal: Vec<f32>,
    rows: usize,
    cells: usize,
    device: &Device,
) -> NextMapNoise {
    NextMapNoise {
        uniform: Tensor::<2>::from_data(TensorData::new(uniform, [rows, cells]), device),
        normal: Tensor::<2>::from_data(TensorData::new(normal, [rows, 2 * cells]), device),
    }
}

/// One world's humans for [`Estimator::estimate_batches`]: their maps ([n, z_dim] row-major),
/// v_max ([n]) and the world's noise stream.
pub type EstimateBatch<'a> = (&'a [f32], &'a [f32], &'a mut NoiseRng);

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
        self.estimate_batches(&mut [(maps, v_max, rng)]).pop().expect("one batch in, one out")
    }

    /// [`Self::estimate`] for the humans of several worlds in one forward pass (a vector env's):
    /// each batch draws its noise from its own stream as `estimate` would, and every row of the
    /// networks is computed on its own, so each world gets exactly what `estimate` gives it alone.
    pub fn estimate_batches(&self, batches: &mut [EstimateBatch<'_>]) -> Vec<Vec<f32>> {
        let (z_dim, m, cells) = (self.config.map.len(), self.config.samples, self.config.map.cells());
        let stochastic = self.model.transition.is_stochastic();
        let (mut maps, mut v_max, mut eps) = (Vec::new(), Vec::new(), Vec::new());
        let (mut uniform, mut normal) = (Vec::new(), Vec::new());
        for (z, v, rng) in batches.iter_mut() {
            let n = v.len();
            assert_eq!(z.len(), n * z_dim, "maps should hold one map per human");
            if n == 0 {
                continue;
            }
            maps.extend_from_slice(z);
            v_max.extend_from_slice(v);
            eps.extend(rng.normals(n * m * ACTION_DIM));
            if stochastic {
                let (u, g) = next_map_draws(n * m, cells, rng);
                uniform.extend(u);
                normal.extend(g);
            }
        }
        let n = v_max.len();
        let values: Vec<f32> = if n == 0 {
            Vec::new()
        } else {
            let z = Tensor::<2>::from_data(TensorData::new(maps, [n, z_dim]), &self.device);
            let v = Tensor::<2>::from_data(TensorData::new(v_max, [n, 1]), &self.device);
            let eps = Tensor::<2>::from_data(TensorData::new(eps, [n * m, ACTION_DIM]), &self.device);
            let next = stochastic.then(|| next_map_tensors(uniform, normal, n * m, cells, &self.device));
            empowerment(&self.model, z, v, eps, next, m, &self.config)
                .into_data()
                .try_to_vec::<f32>()
                .expect("the estimate should be f32")
        };
        let mut rest = values.as_slice();
        batches
            .iter()
            .map(|(_, v, _)| {
                let (mine, others) = rest.split_at(v.len());
                rest = others;
                mine.to_vec()
            })
            .collect()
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
