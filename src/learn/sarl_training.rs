//! Training SARL as CrowdNav does: imitation learning from ORCA demonstrations, then value-based
//! reinforcement learning with a target network, epsilon-greedy exploration and replay memory.
//!
//! 1. Demonstrations: `il.episodes` episodes of the ORCA robot (safety space `il.safety_space`)
//!    on training seeds; every step's joint state gets the discounted return from that step.
//! 2. Imitation: `il.epochs` passes over them, MSE, SGD with momentum 0.9 (dampening 0, as torch).
//! 3. Reinforcement (intervals in episodes): each episode with the epsilon-greedy SARL robot adds
//!    (s_t, r_t + gamma^(dt v_pref) V_target(s_{t+1})) to the replay memory, then
//!    `rl.batches_per_episode` batches train V; the target copies V every `rl.target_update_every`.

use std::sync::Arc;

use burn::optim::{GradientsParams, ModuleOptimizer, SgdConfig, momentum::MomentumConfig};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::checkpoint::{self, TrainError};
use super::empowerment_term::Term;
use crate::config::sarl::{SarlTrainingConfig, TrainingVisibility};
use crate::config::{Config, RobotPolicyKind};
use crate::policy::orca::OrcaRobot;
use crate::policy::sarl::Sarl;
use crate::policy::sarl_network::{JOINT_STATE_DIM, ValueNetwork};
use crate::policy::{FullState, ObservableState, RobotPolicy};
use crate::rng::NoiseRng;
use crate::scenario::{Scene, SeedSpec};
use crate::sim::Env;

/// Replay memory of (joint states [humans x (13 + rays)], value target); states of different
/// crowd sizes live side by side (a batch is fitted one crowd size at a time).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Memory {
    pub capacity: usize,
    /// A joint state's width (the network's `state_dim`; set again on resuming).
    #[serde(default)]
    pub state_dim: usize,
    states: Vec<Vec<f32>>,
    values: Vec<f32>,
    next: usize,
}

impl Memory {
    pub fn new(capacity: usize, state_dim: usize) -> Self {
        Self { capacity, state_dim, ..Default::default() }
    }

    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Adds a pair, overwriting the oldest when full.
    pub fn push(&mut self, state: Vec<f32>, value: f32) {
        if self.values.len() < self.capacity {
            self.states.push(state);
            self.values.push(value);
        } else {
            self.states[self.next] = state;
            self.values[self.next] = value;
            self.next = (self.next + 1) % self.capacity;
        }
    }

    /// The crowd size of row `r`'s joint state.
    pub fn humans_of(&self, r: usize) -> usize {
        self.states[r].len() / self.state_dim
    }

    /// `n` rows drawn uniformly among those of one crowd size, the size that of a uniformly drawn
    /// row (so sizes are met in proportion to their share of the memory).
    pub fn sample_one_size(&self, rng: &mut NoiseRng, n: usize) -> Vec<usize> {
        let humans = self.humans_of(rng.below(self.len()));
        let mut rows = Vec::with_capacity(n);
        while rows.len() < n {
            let r = rng.below(self.len());
            if self.humans_of(r) == humans {
                rows.push(r);
            }
        }
        rows
    }

    /// The rows as batches of one crowd size each: ([n, humans, 13 + rays] states, [n, 1]
    /// targets), in the order each size first appears among `rows`.
    fn batches(&self, rows: &[usize], device: &Device) -> Vec<(Tensor<3>, Tensor<2>)> {
        let dim = self.state_dim;
        let mut sizes: Vec<usize> = Vec::new();
        for &r in rows {
            let humans = self.humans_of(r);
            if !sizes.contains(&humans) {
                sizes.push(humans);
            }
        }
        sizes
            .into_iter()
            .map(|humans| {
                let rows: Vec<usize> =
                    rows.iter().copied().filter(|&r| self.states[r].len() == humans * dim).collect();
                let s: Vec<f32> = rows.iter().flat_map(|&r| self.states[r].iter().copied()).collect();
                let v: Vec<f32> = rows.iter().map(|&r| self.values[r]).collect();
                (
                    Tensor::from_data(TensorData::new(s, [rows.len(), humans, dim]), device),
                    Tensor::from_data(TensorData::new(v, [rows.len(), 1]), device),
                )
            })
            .collect()
    }
}

/// One recorded step: the state at its start (the robot's goal its waypoint, as SARL observes
/// it), its rays where the network sees walls, and its reward.
struct Step {
    robot: FullState,
    humans: Vec<ObservableState>,
    rays: Vec<f32>,
    reward: f64,
}

impl Step {
    fn joint_states(&self) -> Vec<f32> {
        Sarl::joint_states(&self.robot, &self.humans, &self.rays)
    }
}

/// Runs one episode to its end, recording every step (with `rays` rays where the network sees
/// walls).
fn run_recorded(
    runner: &mut Env,
    scene: &Scene,
    policy: Box<dyn RobotPolicy>,
    visible: bool,
    rays: usize,
) -> Vec<Step> {
    let mut observation = runner.reset(scene, policy, visible);
    let walls = runner.world().resource::<crate::sim::SceneWalls>().0.clone();
    let mut steps = Vec::new();
    while !runner.is_done() {
        let robot = FullState { goal: observation.waypoint, ..observation.robot };
        let rays = Sarl::rays_of(rays, &robot, &walls);
        let step = runner.step();
        steps.push(Step { robot, humans: observation.humans, rays, reward: step.reward });
        observation = step.observation;
    }
    steps
}

/// SGD with momentum 0.9 and no dampening, as torch's (burn's default dampening is 0.1); the
/// learning rate is given per step.
fn sgd() -> ModuleOptimizer {
    SgdConfig::new()
        .with_momentum(Some(MomentumConfig { momentum: 0.9, dampening: 0.0, nesterov: false }))
        .init()
}

/// One SGD step on a batch; returns the model and the batch's MSE.
fn fit_batch(
    model: ValueNetwork,
    optimizer: &mut ModuleOptimizer,
    memory: &Memory,
    rows: &[usize],
    lr: f64,
    device: &Device,
) -> (ValueNetwork, f64) {
    // The batch's mean squared error, summed over its crowd sizes.
    let n = rows.len() as f64;
    let loss = memory
        .batches(rows, device)
        .into_iter()
        .map(|(states, values)| (model.forward(states) - values).square().sum())
        .reduce(|a, b| a + b)
        .expect("a batch has rows")
        .div_scalar(n);
    let value = f64::from(loss.clone().into_scalar::<f32>());
    let grads = GradientsParams::from_grads(loss.backward(), &model);
    (optimizer.step(lr, model, grads), value)
}

/// Progress of a training run.
#[derive(Clone, Copy, Debug, Default)]
pub struct SarlProgress {
    pub phase: &'static str,
    pub done: usize,
    pub total: usize,
    pub loss: f64,
    /// Training episodes' success rate so far (with exploration).
    pub success_rate: Option<f64>,
    /// The greedy policy's success rate at the last validation.
    pub validation_success: Option<f64>,
}

/// The greedy policy's success on CrowdNav's validation seeds: the worse of the settings it is
/// trained in (the robot visible, invisible, or both).
fn validate(
    model: &ValueNetwork,
    config: &SarlTrainingConfig,
    env: &Config,
    visibility: TrainingVisibility,
    runner: &mut Env,
) -> f64 {
    let model = Arc::new(model.clone());
    let drawn = super::Drawn { sizes: config.crowd_sizes(), scenarios: &config.scenarios };
    let mut env = env.clone();
    let mut worst = f64::INFINITY;
    for visible in visibility.settings() {
        env.robot.visible = visible;
        let rate =
            super::success_rate(runner, &env, config.reinforcement.validation_cases, &drawn, &mut || {
                Box::new(Sarl::new(model.clone(), config.gamma, config.query_env))
            });
        worst = worst.min(rate);
    }
    worst
}

/// The network `init` names, loaded once, on the training device, as every model folder is
/// (`store::load_model`: checksums, config, fit, finite weights), its network required to be
/// `config`'s; and the SHA-256 of its weights.
fn initial_network(
    dir: &std::path::Path,
    config: &SarlTrainingConfig,
    device: &Device,
) -> Result<(ValueNetwork, String), TrainError> {
    use crate::store::ModelKind;
    type Kind = crate::policy::sarl::SarlFolder;
    let build = |c: &SarlTrainingConfig| ValueNetwork::new(&c.network, device);
    let (model, init_config) =
        crate::store::load_model(dir, Kind::WEIGHTS_FILE, Kind::FIX, Kind::parse, build)?;
    if init_config.network != config.network {
        return Err(crate::config::ConfigError::out_of_range(
            "init",
            dir.display(),
            "a SARL model folder whose [network] is this config's",
        )
        .into());
    }
    let weights = dir.join(Kind::WEIGHTS_FILE);
    let bytes = std::fs::read(&weights).map_err(crate::store::StoreError::io(&weights))?;
    Ok((model, crate::store::sha256_hex(&bytes)))
}

/// What `record.json` keeps of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SarlRecord {
    pub demonstration_states: usize,
    /// Mean imitation loss per epoch.
    pub imitation: Vec<f64>,
    /// (episode, mean loss, training success so far) every 10 reinforcement episodes.
    pub reinforcement: Vec<(usize, f64, f64)>,
    /// (episode, validation success; with both settings trained in, the worse of the two).
    pub validation: Vec<(usize, f64)>,
    pub seconds: f64,
    pub resumed_from: Option<usize>,
    /// The settings trained and validated in (false: invisible robot); absent in older records.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settings: Vec<bool>,
    /// The SHA-256 of the `init` network's weights, when training started from one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_sha256: Option<String>,
}

/// What a checkpoint holds beside the networks and the optimizer: taken between reinforcement
/// episodes, after imitation.
#[derive(Serialize, Deserialize)]
struct LoopState {
    record: SarlRecord,
    config: SarlTrainingConfig,
    episode: usize,
    rng: NoiseRng,
    successes: usize,
    validation_success: Option<f64>,
}

fn save_checkpoint(
    out: &std::path::Path,
    state: &LoopState,
    model: &ValueNetwork,
    target: &ValueNetwork,
    optimizer: &ModuleOptimizer,
    memory: &Memory,
) -> Result<(), TrainError> {
    let dir = checkpoint::begin(out)?;
    crate::store::save_weights(model, &dir.join("model.bpk"))?;
    crate::store::save_weights(target, &dir.join("target.bpk"))?;
    checkpoint::save_optimizer(optimizer, &dir.join("optimizer.bpk"))?;
    let write = |name: &str, bytes: Vec<u8>| crate::store::write_atomic(&dir.join(name), &bytes);
    write("memory.json", serde_json::to_vec(memory).expect("memory serializes"))?;
    write("state.json", serde_json::to_vec(state).expect("state serializes"))?;
    checkpoint::commit(out)
}

type Resumed = (LoopState, ValueNetwork, ValueNetwork, ModuleOptimizer, Memory);

fn load_checkpoint(out: &std::path::Path, config: &SarlTrainingConfig, device: &Device) -> Option<Resumed> {
    let dir = checkpoint::dir(out);
    let state: LoopState = serde_json::from_slice(&std::fs::read(dir.join("state.json")).ok()?).ok()?;
    if &state.config != config {
        return None;
    }
    let mut model = ValueNetwork::new(&config.network, device);
    checkpoint::load_module(&mut model, &dir.join("model.bpk")).ok()?;
    let mut target = ValueNetwork::new(&config.network, &Device::flex());
    checkpoint::load_module(&mut target, &dir.join("target.bpk")).ok()?;
    let optimizer = checkpoint::load_optimizer(sgd(), &dir.join("optimizer.bpk")).ok()?;
    let mut memory: Memory = serde_json::from_slice(&std::fs::read(dir.join("memory.json")).ok()?).ok()?;
    memory.state_dim = model.state_dim();
    Some((state, model, target, optimizer, memory))
}

/// An episode's joint states with their targets from the target network:
/// r_t + gamma_bar V_target(s_{t+1}), the last one r_T.
fn td_targets(steps: &[Step], target: &ValueNetwork, gamma_bar: f64, dim: usize) -> Vec<(Vec<f32>, f32)> {
    let states: Vec<Vec<f32>> = steps.iter().map(Step::joint_states).collect();
    let next_values: Vec<f32> = if states.len() > 1 {
        let data: Vec<f32> = states[1..].iter().flatten().copied().collect();
        let input = Tensor::<3>::from_data(
            TensorData::new(data, [states.len() - 1, states[1].len() / dim, dim]),
            &Device::flex(),
        );
        target.forward(input).into_data().try_to_vec::<f32>().expect("f32 values")
    } else {
        Vec::new()
    };
    let value = |t: usize, step: &Step| match next_values.get(t) {
        Some(v) => step.reward + gamma_bar * f64::from(*v),
        None => step.reward,
    };
    states
        .into_iter()
        .zip(steps)
        .enumerate()
        .map(|(t, (state, step))| (state, value(t, step) as f32))
        .collect()
}

/// Trains SARL, checkpointing into `out` (and resuming from a checkpoint there made with the
/// same config); returns the value network (on the plain device, ready to act).
pub fn train_sarl(
    config: &SarlTrainingConfig,
    env: &Config,
    out: &std::path::Path,
    progress: &mut dyn FnMut(SarlProgress),
) -> Result<(ValueNetwork, SarlRecord), TrainError> {
    std::fs::create_dir_all(out).map_err(crate::store::StoreError::io(out))?;
    let start = std::time::Instant::now();
    let device = Device::flex().autodiff();
    device.seed(config.seed);
    let mut env = env.clone();
    // Which episodes the humans see the robot in; an environment whose robot is visible keeps it so.
    let visibility = if env.robot.visible { TrainingVisibility::Always(true) } else { config.visible };
    env.robot.visible = false;
    // The empowerment term's estimator and the starting network are loaded (and refused) before
    // any episode runs.
    let mut term = config.empowerment.as_ref().map(|t| Term::new(t, &env)).transpose()?;
    let init = config.init.as_deref().map(|dir| initial_network(dir, config, &device)).transpose()?;
    let init_sha256 = init.as_ref().map(|(_, digest)| digest.clone());
    let episodes = config.imitation.episodes + config.reinforcement.episodes;
    let drawn = super::Drawn { sizes: config.crowd_sizes(), scenarios: &config.scenarios };
    let scenes = super::scenes(&env, SeedSpec::CrowdNavTrain, &drawn, episodes);
    let mut runner = Env::new(env.clone());
    let gamma_bar = gamma_bar(config, &env);

    let rl = &config.reinforcement;
    let (state, mut model, target, mut optimizer, mut memory) = match load_checkpoint(out, config, &device) {
        Some(resumed) if resumed.0.record.init_sha256 != init_sha256 => {
            return Err(TrainError::Checkpoint {
                path: checkpoint::dir(out).display().to_string(),
                message: format!(
                    "was made from another `init` network (sha256 {:?}, now {:?}); remove it to start again",
                    resumed.0.record.init_sha256, init_sha256
                ),
            });
        }
        Some(resumed) => resumed,
        None => {
            let demos = &scenes[..config.imitation.episodes];
            first_phases(config, &env, visibility, init, demos, &mut runner, &device, progress)
        }
    };
    let LoopState {
        episode: first_episode, mut rng, mut successes, mut validation_success, mut record, ..
    } = state;
    if first_episode > 0 {
        record.resumed_from = Some(first_episode);
    }
    let mut target = Arc::new(target);

    // 3. Reinforcement.
    for (episode, scene) in scenes[config.imitation.episodes..].iter().enumerate().skip(first_episode) {
        let seed = scene.seed;
        let fraction = (episode as f64 / rl.epsilon_decay.max(1) as f64).min(1.0);
        let epsilon = rl.epsilon_start + (rl.epsilon_end - rl.epsilon_start) * fraction;
        let policy = Sarl::new(Arc::new(model.valid()), config.gamma, config.query_env)
            .with_exploration(epsilon, config.seed ^ u64::from(seed));
        let shaped = term.is_some();
        let world = term.as_mut().map_or(&mut runner, |t| &mut t.world);
        let visible = visibility.in_episode(episode);
        let mut steps = run_recorded(world, scene, Box::new(policy), visible, config.network.rays());
        if world.outcome() == Some(crate::metrics::Outcome::Success) {
            successes += 1;
        }
        let scored = shaped.then(|| world.result().metrics);
        let mut targets = match (term.as_mut(), &scored) {
            (Some(term), Some(metrics)) => {
                term_targets(term, scene, metrics, &mut steps, &target, gamma_bar, memory.state_dim)
            }
            _ => td_targets(&steps, &target, gamma_bar, memory.state_dim),
        };
        for (state, value) in targets.drain(..) {
            memory.push(state, value);
        }
        let mut loss = 0.0;
        for _ in 0..rl.batches_per_episode {
            let rows = memory.sample_one_size(&mut rng, config.batch_size);
            let (m, l) = fit_batch(model, &mut optimizer, &memory, &rows, rl.learning_rate, &device);
            model = m;
            loss += l;
        }
        if (episode + 1) % rl.target_update_every.max(1) == 0 {
            target = Arc::new(model.valid());
        }
        if rl.validate_every > 0 && (episode + 1) % rl.validate_every == 0 {
            let v = validate(&model.valid(), config, &env, visibility, &mut runner);
            record.validation.push((episode + 1, v));
            validation_success = Some(v);
        }
        if (episode + 1) % 10 == 0 || episode + 1 == rl.episodes {
            let success = successes as f64 / (episode + 1) as f64;
            record.reinforcement.push((episode + 1, loss / rl.batches_per_episode.max(1) as f64, success));
        }
        progress(SarlProgress {
            phase: "reinforcement",
            done: episode + 1,
            total: rl.episodes,
            loss: loss / rl.batches_per_episode.max(1) as f64,
            success_rate: Some(successes as f64 / (episode + 1) as f64),
            validation_success,
        });
        let next = episode + 1;
        if rl.checkpoint_every > 0 && next % rl.checkpoint_every == 0 && next < rl.episodes {
            let mut record = record.clone();
            record.seconds += start.elapsed().as_secs_f64();
            let state = LoopState {
                record,
                config: config.clone(),
                episode: next,
                rng: rng.clone(),
                successes,
                validation_success,
            };
            save_checkpoint(out, &state, &model, &target, &optimizer, &memory)?;
        }
    }
    record.seconds += start.elapsed().as_secs_f64();
    Ok((model.valid(), record))
}

/// Steps 1 and 2 of a fresh run: the demonstrations (by ORCA, or by the `init` network), then
/// imitation (skipped for an `init` network, which already acts); the loop's state at episode 0.
#[allow(clippy::too_many_arguments)]
fn first_phases(
    config: &SarlTrainingConfig,
    env: &Config,
    visibility: TrainingVisibility,
    init: Option<(ValueNetwork, String)>,
    demos: &[Scene],
    runner: &mut Env,
    device: &Device,
    progress: &mut dyn FnMut(SarlProgress),
) -> Resumed {
    let demonstrator = init.as_ref().map(|(model, _)| Arc::new(model.valid()));
    let memory = demonstrations(config, env, visibility, demonstrator, demos, runner, progress);
    let (model, rng, mut record) = match init {
        // A network that already acts: its own episodes fill the memory, and it is not fitted to
        // them (ORCA's returns would pull it toward ORCA's values).
        Some((model, digest)) => {
            let record = SarlRecord {
                demonstration_states: memory.len(),
                init_sha256: Some(digest),
                ..Default::default()
            };
            (model, NoiseRng::new(config.seed), record)
        }
        None => imitate(config, &memory, device, progress),
    };
    record.settings = visibility.settings();
    let state =
        LoopState { record, config: config.clone(), episode: 0, rng, successes: 0, validation_success: None };
    let target = model.valid();
    (state, model, target, sgd(), memory)
}

/// An episode's value targets with the empowerment term: its rewards shaped (form `reward`),
/// then its TD targets mixed (form `target`).
fn term_targets(
    term: &mut Term,
    scene: &Scene,
    metrics: &crate::metrics::EpisodeMetrics,
    steps: &mut [Step],
    target: &ValueNetwork,
    gamma_bar: f64,
    state_dim: usize,
) -> Vec<(Vec<f32>, f32)> {
    let mut rewards: Vec<f64> = steps.iter().map(|s| s.reward).collect();
    term.shape_rewards(scene, metrics, &mut rewards);
    steps.iter_mut().zip(rewards).for_each(|(s, r)| s.reward = r);
    let mut targets = td_targets(steps, target, gamma_bar, state_dim);
    let mut ys: Vec<f32> = targets.iter().map(|t| t.1).collect();
    term.mix_targets(metrics, &mut ys);
    targets.iter_mut().zip(ys).for_each(|(t, y)| t.1 = y);
    targets
}

/// The discount of one step, gamma^(dt v_pref) (CrowdNav's), for returns and targets alike.
fn gamma_bar(config: &SarlTrainingConfig, env: &Config) -> f64 {
    config.gamma.powf(env.env.time_step * env.robot.v_pref)
}

/// Step 1, demonstrations: ORCA (or the `init` network) drives `scenes`; every state is kept with
/// its discounted return.
fn demonstrations(
    config: &SarlTrainingConfig,
    env: &Config,
    visibility: TrainingVisibility,
    init: Option<Arc<ValueNetwork>>,
    scenes: &[Scene],
    runner: &mut Env,
    progress: &mut dyn FnMut(SarlProgress),
) -> Memory {
    let gamma_bar = gamma_bar(config, env);
    let mut demo_env = env.clone();
    demo_env.robot.policy = RobotPolicyKind::Orca;
    let rays = config.network.rays();
    let mut memory = Memory::new(config.reinforcement.capacity.max(1), JOINT_STATE_DIM + rays);
    for (i, scene) in scenes.iter().enumerate() {
        let visible = visibility.in_episode(i);
        // CrowdNav's demonstrator keeps a safety space from humans who cannot see it.
        demo_env.robot.safety_space = if visible { 0.0 } else { config.imitation.safety_space };
        let expert: Box<dyn RobotPolicy> = match &init {
            Some(model) => Box::new(Sarl::new(model.clone(), config.gamma, config.query_env)),
            None => Box::new(OrcaRobot::from_config(&demo_env)),
        };
        let steps = run_recorded(runner, scene, expert, visible, rays);
        let mut value = 0.0;
        let mut values = vec![0.0; steps.len()];
        for t in (0..steps.len()).rev() {
            value = steps[t].reward + gamma_bar * value;
            values[t] = value;
        }
        for (s, v) in steps.iter().zip(values) {
            memory.push(s.joint_states(), v as f32);
        }
        progress(SarlProgress {
            phase: "demonstrations",
            done: i + 1,
            total: scenes.len(),
            ..Default::default()
        });
    }
    memory
}

/// Step 2, imitation: the value network fitted to the demonstrations' returns; returns it, the
/// shuffling stream (the reinforcement phase goes on with it) and the record so far.
fn imitate(
    config: &SarlTrainingConfig,
    memory: &Memory,
    device: &Device,
    progress: &mut dyn FnMut(SarlProgress),
) -> (ValueNetwork, NoiseRng, SarlRecord) {
    let mut record = SarlRecord { demonstration_states: memory.len(), ..Default::default() };
    let mut model = ValueNetwork::new(&config.network, device);
    let mut optimizer = sgd();
    let mut rng = NoiseRng::new(config.seed);
    for epoch in 0..config.imitation.epochs {
        let mut order: Vec<usize> = (0..memory.len()).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        // Shuffled within each crowd size, so (nearly) every batch is one size: one forward
        // pass per batch.
        order.sort_by_key(|&r| memory.humans_of(r));
        let mut total = 0.0;
        let mut batches = 0;
        for rows in order.chunks(config.batch_size) {
            let lr = config.imitation.learning_rate;
            let (m, loss) = fit_batch(model, &mut optimizer, memory, rows, lr, device);
            model = m;
            total += loss;
            batches += 1;
        }
        let loss = total / batches.max(1) as f64;
        record.imitation.push(loss);
        progress(SarlProgress {
            phase: "imitation",
            done: epoch + 1,
            total: config.imitation.epochs,
            loss,
            ..Default::default()
        });
    }
    (model, rng, record)
}

/// Writes the value network, the config it was trained with and the run's record into `dir`.
pub fn save_sarl(
    model: &ValueNetwork,
    config: &SarlTrainingConfig,
    record: &SarlRecord,
    dir: &std::path::Path,
) -> Result<(), crate::store::StoreError> {
    // A sweep is how models are made, not part of one: the model's config is what trained it.
    let config = SarlTrainingConfig { sweep: None, ..config.clone() };
    crate::store::save_model_folder(dir, crate::policy::sarl::WEIGHTS_FILE, model, &config, record)?;
    checkpoint::remove(dir);
    Ok(())
}
