//! Training the three networks on recorded triples (the paper's Algorithm 1, with the planning
//! loss of EMPOWERMENT.md).
//!
//! Each step (all intervals in gradient steps):
//! 1. draw a mini-batch of triples (z_t, a_t, z_{t+1});
//! 2. transition loss: MSE between T(z_t, a_t) and z_{t+1};
//! 3. source loss: `behaviour`: -log w(a_t | z_t); `max`: -E_hat, through reparameterised samples
//!    (updating w only);
//! 4. planning loss: -log q(a | z_t, T(z_t, a)) for a ~ w(. | z_t), w and T held fixed. The
//!    paper's L_planning (+lambda H(q), with log w under q) is not used: it does not tighten the
//!    bound (see EMPOWERMENT.md);
//! 5. one Adam step per network; every `checkpoint_every` steps a checkpoint is written.

use std::path::Path;

use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::{EstimatorConfig, SourceMode};
use super::data::Triples;
use super::model::{ACTION_DIM, EmpowermentModel, action_of, squash_log_det};
use crate::rng::NoiseRng;
use crate::store::{self, StoreError};

pub use super::model::WEIGHTS_FILE;
const CHECKPOINT_WEIGHTS: &str = "checkpoint.bpk";
const CHECKPOINT_STATE: &str = "checkpoint.json";

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    #[error("no triples to train on in {0}; run `empowernav empowerment collect` first")]
    NoData(String),
}

/// The losses of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepLosses {
    pub source: f64,
    pub transition: f64,
    pub planning: f64,
    /// The bound E_hat on this batch (nats).
    pub bound: f64,
}

/// What a training run leaves beside the weights.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TrainingRecord {
    pub steps: usize,
    pub triples: usize,
    pub seconds: f64,
    pub resumed_from: Option<usize>,
    /// Every 100 steps: (step, losses averaged over those steps).
    pub history: Vec<(usize, StepLosses)>,
}

#[derive(Serialize, Deserialize)]
struct CheckpointState {
    step: usize,
    config: EstimatorConfig,
    record: TrainingRecord,
}

/// u for an observed action: atanh(a / v_max), clipped inside the box, when squashing.
fn observed_u(a: Tensor<2>, v_max: Tensor<2>, squash: bool) -> Tensor<2> {
    if !squash {
        return a;
    }
    let x = (a / v_max.repeat_dim(1, ACTION_DIM)).clamp(-0.999, 0.999);
    // atanh(x) = 0.5 ln((1 + x) / (1 - x))
    ((x.clone().add_scalar(1.0)) / (x.neg().add_scalar(1.0))).log().mul_scalar(0.5)
}

fn scalar(t: Tensor<1>) -> f64 {
    f64::from(t.into_scalar::<f32>())
}

/// One training step (numbered steps 2-5 above) on a batch; returns the updated model.
pub fn train_step(
    model: EmpowermentModel,
    optimizers: &mut [burn::optim::ModuleOptimizer; 3],
    batch: &super::data::Batch,
    eps: Tensor<2>,
    next: Option<super::model::NextMapNoise>,
    config: &EstimatorConfig,
) -> (EmpowermentModel, StepLosses) {
    let lr = config.training.learning_rate;
    let sigma_min = config.sigma_min;
    let squash = config.squash;
    let (z, a, z_next, v_max) = (batch.z.clone(), batch.a.clone(), batch.z_next.clone(), batch.v_max.clone());

    // 2. Transition: MSE of the point estimate, or the negative log-likelihood of the observed
    // next map under the stochastic transition.
    let transition_loss = match model.transition.distribution(z.clone(), a.clone()) {
        Some(d) => d.nll(z_next),
        None => (model.transition.forward(z.clone(), a.clone()) - z_next).square().mean(),
    };

    // 4. Planning, on actions sampled from w with w and T fixed: on next maps sampled from a
    // stochastic T, never on its mean (else q decodes a from the mean, as from a point estimate).
    let w = model.source.forward(z.clone(), sigma_min);
    let u = w.sample(eps.clone()).detach();
    let a_hat = action_of(u.clone(), v_max.clone(), squash);
    let z_hat = match (model.transition.distribution(z.clone(), a_hat.clone()), next) {
        (Some(d), Some(noise)) => d.sample(noise.uniform, noise.normal).detach(),
        _ => model.transition.forward(z.clone(), a_hat).detach(),
    };
    let q = model.planning.forward(z.clone(), z_hat, sigma_min);
    let log_q = q.log_prob(u.clone());
    let log_w = w.log_prob(u.clone());
    let bound = (log_q.clone() - log_w.clone()).mean().detach();
    let jacobian = if squash { squash_log_det(u, v_max.clone()) } else { log_q.zeros_like() };
    let planning_loss = (jacobian - log_q).mean();

    // 3. Source.
    let (source_loss, mut grads, source_grads) = match config.source {
        SourceMode::Behaviour => {
            let u_obs = observed_u(a, v_max.clone(), squash);
            let jacobian_obs = if squash {
                squash_log_det(u_obs.clone(), v_max)
            } else {
                u_obs.zeros_like().narrow(1, 0, 1)
            };
            let loss = (jacobian_obs - w.log_prob(u_obs)).mean();
            // The detached samples keep each loss's gradient on its own network: one backward.
            let mut grads = (transition_loss.clone() + planning_loss.clone() + loss.clone()).backward();
            let source_grads = GradientsParams::from_module(&mut grads, &model.source);
            (loss, grads, source_grads)
        }
        SourceMode::Max => {
            let grads = (transition_loss.clone() + planning_loss.clone()).backward();
            let w = model.source.forward(z.clone(), sigma_min);
            let u = w.sample(eps);
            let z_hat = model.transition.forward(z.clone(), action_of(u.clone(), v_max, squash));
            let q = model.planning.forward(z, z_hat, sigma_min);
            let loss = (w.log_prob(u.clone()) - q.log_prob(u)).mean();
            // Only w follows this gradient; T and q keep their own losses.
            let mut g = loss.backward();
            let source_grads = GradientsParams::from_module(&mut g, &model.source);
            (loss, grads, source_grads)
        }
    };
    let transition_grads = GradientsParams::from_module(&mut grads, &model.transition);
    let planning_grads = GradientsParams::from_module(&mut grads, &model.planning);

    let losses = StepLosses {
        source: scalar(source_loss.detach()),
        transition: scalar(transition_loss.detach()),
        planning: scalar(planning_loss.detach()),
        bound: scalar(bound),
    };
    // 5. One Adam step per network.
    let EmpowermentModel { source, transition, planning } = model;
    let [opt_source, opt_transition, opt_planning] = optimizers;
    let model = EmpowermentModel {
        source: opt_source.step(lr, source, source_grads),
        transition: opt_transition.step(lr, transition, transition_grads),
        planning: opt_planning.step(lr, planning, planning_grads),
    };
    (model, losses)
}

/// Adam as torch sets it (epsilon 1e-8; burn's default is 1e-5).
pub fn optimizers() -> [burn::optim::ModuleOptimizer; 3] {
    let adam = || AdamConfig::new().with_epsilon(1e-8).init();
    [adam(), adam(), adam()]
}

/// The autodiff device training runs on.
pub fn training_device() -> Device {
    Device::flex().autodiff()
}

/// Loads weights into a model built from `config`, refusing missing, extra or mis-shaped tensors.
pub fn load_weights(
    config: &EstimatorConfig,
    path: &Path,
    device: &Device,
) -> Result<EmpowermentModel, TrainError> {
    let mut model = EmpowermentModel::new(config, device);
    store::load_weights(&mut model, path, "train one with `empowernav empowerment train`")?;
    Ok(model)
}

/// Trains on `triples`, writing checkpoints and the final model into `out`; resumes from a
/// checkpoint there made with the same config. `progress(step, losses)` is called every step.
pub fn train(
    config: &EstimatorConfig,
    triples: &Triples,
    out: &Path,
    progress: &mut dyn FnMut(usize, &StepLosses),
) -> Result<TrainingRecord, TrainError> {
    if triples.is_empty() {
        return Err(TrainError::NoData(out.display().to_string()));
    }
    std::fs::create_dir_all(out).map_err(StoreError::io(out))?;
    let device = training_device();
    let t = &config.training;
    let start = std::time::Instant::now();

    // Resume from a checkpoint of this very config, if there is one.
    let state_path = out.join(CHECKPOINT_STATE);
    let resume: Option<CheckpointState> = std::fs::read_to_string(&state_path)
        .ok()
        .and_then(|s| serde_json::from_str::<CheckpointState>(&s).ok())
        .filter(|s| &s.config == config && s.step < t.steps);
    device.seed(t.seed);
    let (mut model, first_step, mut record) = match resume {
        Some(state) => {
            let model = load_weights(config, &out.join(CHECKPOINT_WEIGHTS), &device)?;
            let mut record = state.record;
            record.resumed_from = Some(state.step);
            (model, state.step, record)
        }
        None => (EmpowermentModel::new(config, &device), 0, TrainingRecord::default()),
    };
    let mut optimizers = optimizers();
    // Batches depend only on (seed, step), so a resumed run draws what the uninterrupted one would.
    let mut window = (0usize, StepLosses::default());
    for step in first_step..t.steps {
        let mut rng = NoiseRng::new(t.seed ^ (step as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let rows = triples.sample_rows(&mut rng, t.batch_size);
        let batch = triples.batch(&rows, &device);
        let eps = Tensor::<2>::from_data(
            TensorData::new(rng.normals(rows.len() * ACTION_DIM), [rows.len(), ACTION_DIM]),
            &device,
        );
        let noise = (config.transition == super::TransitionKind::Stochastic)
            .then(|| super::inference::next_map_noise(rows.len(), config.map.cells(), &mut rng, &device));
        let (next, losses) = train_step(model, &mut optimizers, &batch, eps, noise, config);
        model = next;
        progress(step + 1, &losses);
        window.0 += 1;
        for (acc, x) in [
            (&mut window.1.source, losses.source),
            (&mut window.1.transition, losses.transition),
            (&mut window.1.planning, losses.planning),
            (&mut window.1.bound, losses.bound),
        ] {
            *acc += x;
        }
        if (step + 1) % 100 == 0 || step + 1 == t.steps {
            let n = window.0 as f64;
            let mean = StepLosses {
                source: window.1.source / n,
                transition: window.1.transition / n,
                planning: window.1.planning / n,
                bound: window.1.bound / n,
            };
            record.history.push((step + 1, mean));
            window = (0, StepLosses::default());
        }
        if t.checkpoint_every > 0 && (step + 1) % t.checkpoint_every == 0 && step + 1 < t.steps {
            store::save_weights(&model, &out.join(CHECKPOINT_WEIGHTS))?;
            let state = CheckpointState { step: step + 1, config: config.clone(), record: record.clone() };
            store::write_text(&state_path, &serde_json::to_string(&state).expect("state serializes"))?;
        }
    }
    record.steps = t.steps;
    record.triples = triples.len();
    record.seconds += start.elapsed().as_secs_f64();
    store::save_model_folder(out, WEIGHTS_FILE, &model, config, &record)?;
    for f in [CHECKPOINT_WEIGHTS, CHECKPOINT_STATE] {
        let _ = std::fs::remove_file(out.join(f));
    }
    Ok(record)
}
