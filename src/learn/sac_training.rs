//! Training SAC as the paper's Appendix does: ORCA demonstrations, pre-training on them (actor: L2
//! to the expert action; critic: Bellman error with the expert's next action), then soft
//! actor-critic with twin Q networks, Polyak-averaged targets and automatic entropy tuning.
//!
//! Rewards (the paper's r_g, r_c, r_s): +success on reaching the goal, else -d_g plus `collision`
//! per human overlapped; all times `rewards.scale`. Training episodes continue through a collision
//! (the paper penalises "each collision"; ending the episode would make a collision cheaper than
//! the remaining -d_g) and a timeout is a truncation, not a terminal state. Evaluation and
//! validation use CrowdNav's rules: a collision ends the episode.
//!
//! Each episode is run with the policy as it was at its start; then `updates_per_step` gradient
//! updates per step it took. Every `checkpoint_every` episodes everything the loop needs (networks,
//! optimizer states, replay memory, noise state) is checkpointed; a rerun with the same config
//! resumes from there and ends with the same weights as an uninterrupted run.

use std::path::Path;
use std::sync::{Arc, Mutex};

use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::checkpoint::{self, TrainError};
use crate::config::sac::SacTrainingConfig;
use crate::config::{CollisionRule, Config, RobotPolicyKind};
use crate::metrics::{Outcome, StepEvent};
use crate::policy::RobotPolicy;
use crate::policy::orca::OrcaRobot;
use crate::policy::sac::{self, ActionLog, Sac};
use crate::policy::sac_network::{ACTION_DIM, Actor, TwinCritic};
use crate::rng::NoiseRng;
use crate::scenario::{Scene, SeedSpec};
use crate::sim::Env;

/// One step of experience.
#[derive(Clone, Debug)]
pub struct Transition {
    pub observation: Vec<f32>,
    pub action: [f32; ACTION_DIM],
    pub reward: f32,
    /// The goal was reached (no bootstrapping past it).
    pub terminal: bool,
    pub next_observation: Vec<f32>,
    /// The action taken next (the expert's, for pre-training's Bellman target).
    pub next_action: [f32; ACTION_DIM],
}

/// A ring buffer of transitions, stored column-wise as f32.
#[derive(Clone, Debug, Default)]
pub struct Replay {
    dim: usize,
    capacity: usize,
    columns: [Vec<f32>; 6],
    len: usize,
    next: usize,
}

/// Column widths: observation, action, reward, terminal, next observation, next action.
fn widths(dim: usize) -> [usize; 6] {
    [dim, ACTION_DIM, 1, 1, dim, ACTION_DIM]
}

/// A batch as tensors.
pub struct SacBatch {
    pub observations: Tensor<2>,
    pub actions: Tensor<2>,
    pub rewards: Tensor<2>,
    pub terminals: Tensor<2>,
    pub next_observations: Tensor<2>,
    pub next_actions: Tensor<2>,
}

impl Replay {
    pub fn new(dim: usize, capacity: usize) -> Self {
        Self { dim, capacity, ..Default::default() }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn push(&mut self, t: &Transition) {
        let values: [&[f32]; 6] = [
            &t.observation,
            &t.action,
            &[t.reward],
            &[if t.terminal { 1.0 } else { 0.0 }],
            &t.next_observation,
            &t.next_action,
        ];
        let w = widths(self.dim);
        for ((column, v), width) in self.columns.iter_mut().zip(values).zip(w) {
            debug_assert_eq!(v.len(), width);
            if self.len < self.capacity {
                column.extend_from_slice(v);
            } else {
                column[self.next * width..(self.next + 1) * width].copy_from_slice(v);
            }
        }
        if self.len < self.capacity {
            self.len += 1;
        } else {
            self.next = (self.next + 1) % self.capacity;
        }
    }

    pub fn batch(&self, rows: &[usize], device: &Device) -> SacBatch {
        let w = widths(self.dim);
        let mut tensors = self.columns.iter().zip(w).map(|(column, width)| {
            let mut data = Vec::with_capacity(rows.len() * width);
            for &r in rows {
                data.extend_from_slice(&column[r * width..(r + 1) * width]);
            }
            Tensor::<2>::from_data(TensorData::new(data, [rows.len(), width]), device)
        });
        let mut next = || tensors.next().expect("six columns");
        SacBatch {
            observations: next(),
            actions: next(),
            rewards: next(),
            terminals: next(),
            next_observations: next(),
            next_actions: next(),
        }
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        for (k, column) in self.columns.iter().enumerate() {
            checkpoint::write_f32s(&dir.join(format!("replay{k}.f32")), column)?;
        }
        Ok(())
    }

    fn load(dim: usize, capacity: usize, len: usize, next: usize, dir: &Path) -> Result<Self, TrainError> {
        let mut replay = Self { dim, capacity, len, next, ..Default::default() };
        for (k, width) in widths(dim).into_iter().enumerate() {
            let column = checkpoint::read_f32s(&dir.join(format!("replay{k}.f32")))?;
            if column.len() != len * width {
                return Err(TrainError::Checkpoint {
                    path: dir.display().to_string(),
                    message: "replay memory is truncated".into(),
                });
            }
            replay.columns[k] = column;
        }
        Ok(replay)
    }
}

/// Writes a checkpoint whole: the learner, the best actor so far, the replay buffer and the loop's
/// state.
fn save_checkpoint(
    out: &Path,
    learner: &Learner,
    best: Option<&Actor>,
    replay: &Replay,
    state: &LoopState,
) -> Result<(), TrainError> {
    let dir = checkpoint::begin(out)?;
    learner.save(&dir)?;
    if let Some(actor) = best {
        crate::store::save_weights(actor, &dir.join("best_actor.bpk"))?;
    }
    replay.save(&dir)?;
    crate::store::write_text(
        &dir.join("state.json"),
        &serde_json::to_string(state).expect("state serializes"),
    )?;
    checkpoint::commit(out)?;
    Ok(())
}

/// A resumed run's best-validated actor so far (none on a fresh run).
fn best_so_far(
    config: &SacTrainingConfig,
    record: &SacRecord,
    out: &Path,
) -> Result<Option<(f64, Actor)>, TrainError> {
    if record.kept_episode.is_none() {
        return Ok(None);
    }
    let mut actor = Actor::new(&config.network, &Device::flex());
    checkpoint::load_module(&mut actor, &checkpoint::dir(out).join("best_actor.bpk"))?;
    Ok(Some((record.validation.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max), actor)))
}

/// The updates an episode's steps earn (`updates_per_step` each, the fraction carried over);
/// returns the learner, the summed critic and actor losses and the count to average them by.
fn sac_updates(
    mut learner: Learner,
    config: &SacTrainingConfig,
    replay: &Replay,
    rng: &mut NoiseRng,
    device: &Device,
    updates_owed: &mut f64,
) -> (Learner, f64, f64, f64) {
    let (mut critic_sum, mut actor_sum, mut count) = (0.0, 0.0, 0usize);
    while *updates_owed >= 1.0 {
        *updates_owed -= 1.0;
        let rows: Vec<usize> = (0..config.batch_size).map(|_| rng.below(replay.len())).collect();
        let (next, c, a) = learner.update(config, replay.batch(&rows, device), rng, false);
        learner = next;
        critic_sum += c;
        actor_sum += a;
        count += 1;
    }
    (learner, critic_sum, actor_sum, count.max(1) as f64)
}

/// Step 1, demonstrations by the ORCA robot, into a fresh replay buffer.
fn demonstrations(
    config: &SacTrainingConfig,
    env: &Config,
    scenes: &[Scene],
    training: &mut Env,
    dim: usize,
    progress: &mut dyn FnMut(SacProgress),
) -> Replay {
    let mut demo_env = env.clone();
    demo_env.robot.policy = RobotPolicyKind::Orca;
    demo_env.robot.safety_space = if env.robot.visible { 0.0 } else { config.demonstrations.safety_space };
    let mut replay = Replay::new(dim, config.capacity);
    for (i, scene) in scenes.iter().enumerate() {
        let expert = Box::new(OrcaRobot::from_config(&demo_env));
        let (steps, _) = training_episode(training, &demo_env, config, scene, expert, None);
        steps.iter().for_each(|t| replay.push(t));
        progress(SacProgress {
            phase: "demonstrations",
            done: i + 1,
            total: scenes.len(),
            ..Default::default()
        });
    }
    replay
}

/// Step 2, pre-training on the demonstrations; returns the learner, the sampling stream (SAC goes on
/// with it) and the record so far.
fn pretrain(
    config: &SacTrainingConfig,
    replay: &Replay,
    device: &Device,
    progress: &mut dyn FnMut(SacProgress),
) -> (Learner, NoiseRng, SacRecord) {
    let mut record = SacRecord { demonstration_transitions: replay.len(), ..Default::default() };
    let mut learner = Learner::new(config, device);
    let mut rng = NoiseRng::new(config.seed);
    let steps = config.demonstrations.pretrain_steps;
    for step in 0..if replay.is_empty() { 0 } else { steps } {
        let rows: Vec<usize> = (0..config.batch_size).map(|_| rng.below(replay.len())).collect();
        let (next, c, a) = learner.update(config, replay.batch(&rows, device), &mut rng, true);
        learner = next;
        if (step + 1) % 100 == 0 || step + 1 == steps {
            record.history.push((0, c, a, learner.log_alpha.exp(), 0.0));
        }
        progress(SacProgress {
            phase: "pre-training",
            done: step + 1,
            total: steps,
            critic_loss: c,
            actor_loss: a,
            alpha: learner.log_alpha.exp(),
            ..Default::default()
        });
    }
    (learner, rng, record)
}

/// Runs one training episode (collisions do not end it), returning its transitions and whether
/// the goal was reached. With `log`, the policy's raw actions are read from it; else the executed
/// velocity over v_pref is the action (the ORCA expert).
fn training_episode(
    runner: &mut Env,
    env: &Config,
    config: &SacTrainingConfig,
    scene: &Scene,
    policy: Box<dyn RobotPolicy>,
    log: Option<&ActionLog>,
) -> (Vec<Transition>, bool) {
    debug_assert_eq!(runner.config().env.collision, CollisionRule::Continue);
    let mut observation = runner.reset(scene, policy, env.robot.visible);
    let walls = runner.world().resource::<crate::sim::SceneWalls>().0.clone();
    let route = runner.world().resource::<crate::sim::RobotRoute>().clone();
    let (m, sees_walls) = (config.network.humans_observed, config.network.sees_walls);
    let observe = |o: &crate::sim::env::Observation| {
        sac::observation_for(m, sees_walls, &o.robot, &o.humans, &walls, o.waypoint)
    };
    let r = &config.rewards;
    let dt = env.env.time_step;
    let mut steps: Vec<Transition> = Vec::new();
    let mut reached = false;
    while !runner.is_done() {
        let step = runner.step();
        let robot = observation.robot;
        let obs = observe(&observation);
        let human_hits = step.gaps.iter().filter(|&&g| g < 0.0).count();
        // A wall touched is a collision too (the judge's, where no human was hit).
        let wall_hit = matches!(step.event, StepEvent::Done(Outcome::Collision)) && human_hits == 0;
        let collisions = human_hits + usize::from(wall_hit);
        let success = matches!(step.event, StepEvent::Done(Outcome::Success));
        // The distance left along the way past the walls (straight on the open floor).
        let d_g = route.distance(&walls, robot.position + step.action * dt, robot.goal);
        let reward =
            if success { r.success } else { -r.goal_distance * d_g + r.collision * collisions as f64 }
                * r.scale;
        let action = match log {
            Some(log) => log.lock().expect("the action log is not poisoned")[steps.len()],
            None => {
                let a = step.action / robot.v_pref;
                [a.x as f32, a.y as f32]
            }
        };
        if let Some(last) = steps.last_mut() {
            last.next_observation = obs.clone();
            last.next_action = action;
        }
        steps.push(Transition {
            observation: obs,
            action,
            reward: reward as f32,
            terminal: success,
            next_observation: Vec::new(),
            next_action: action,
        });
        reached |= success;
        observation = step.observation;
    }
    // The state after the last step (bootstrapped from on a timeout).
    if let Some(last) = steps.last_mut() {
        last.next_observation = observe(&observation);
    }
    (steps, reached)
}

/// The greedy policy's success rate under CrowdNav's rules on the validation seeds.
fn validate(actor: &Actor, config: &SacTrainingConfig, env: &Config, runner: &mut Env) -> f64 {
    let actor = Arc::new(actor.clone());
    let drawn = super::Drawn { sizes: config.crowd_sizes(), scenarios: &config.scenarios };
    super::success_rate(runner, env, config.validation_cases, &drawn, &mut || {
        Box::new(Sac::new(actor.clone(), &config.network))
    })
}

/// Progress of a SAC run.
#[derive(Clone, Copy, Debug, Default)]
pub struct SacProgress {
    pub phase: &'static str,
    pub done: usize,
    pub total: usize,
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub alpha: f64,
    /// Training episodes that reached the goal, over the last 100.
    pub success_rate: Option<f64>,
    pub validation_success: Option<f64>,
}

/// What `record.json` keeps of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SacRecord {
    pub demonstration_transitions: usize,
    /// (episode, mean critic loss, mean actor loss, alpha, training success over the window).
    pub history: Vec<(usize, f64, f64, f64, f64)>,
    /// (episode, validation success).
    pub validation: Vec<(usize, f64)>,
    /// The episode whose actor was kept, when `keep_best_validated`.
    pub kept_episode: Option<usize>,
    pub seconds: f64,
    pub resumed_from: Option<usize>,
}

/// The loop's state in a checkpoint (beside the networks, optimizers and replay memory).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct LoopState {
    config: SacTrainingConfig,
    episode: usize,
    log_alpha: f64,
    alpha_adam: (f64, f64, u64),
    rng: NoiseRng,
    recent: Vec<bool>,
    replay_len: usize,
    replay_next: usize,
    updates_owed: f64,
    record: SacRecord,
    validation_success: Option<f64>,
}

/// The networks and optimizers being trained.
struct Learner {
    actor: Actor,
    critic: TwinCritic,
    target: TwinCritic,
    actor_optimizer: ModuleOptimizer,
    critic_optimizer: ModuleOptimizer,
    log_alpha: f64,
    /// Adam's first and second moments and step count for log alpha.
    alpha_adam: (f64, f64, u64),
    device: Device,
}

fn adam() -> ModuleOptimizer {
    AdamConfig::new().with_epsilon(1e-8).init()
}

fn scalar(t: Tensor<1>) -> f64 {
    f64::from(t.into_scalar::<f32>())
}

impl Learner {
    fn new(config: &SacTrainingConfig, device: &Device) -> Self {
        let critic = TwinCritic::new(&config.network, device);
        Self {
            actor: Actor::new(&config.network, device),
            target: critic.valid(),
            critic,
            actor_optimizer: adam(),
            critic_optimizer: adam(),
            log_alpha: config.initial_alpha.ln(),
            alpha_adam: (0.0, 0.0, 0),
            device: device.clone(),
        }
    }

    /// One update. Pre-training (`expert`) fits the actor to the expert's actions and the critic
    /// to r + gamma min Q'(o', a'_expert); SAC uses a' ~ pi and the entropy terms. Returns the
    /// critic's and the actor's loss.
    fn update(
        mut self,
        config: &SacTrainingConfig,
        batch: SacBatch,
        rng: &mut NoiseRng,
        expert: bool,
    ) -> (Self, f64, f64) {
        let n = batch.rewards.dims()[0];
        let plain = Device::flex();
        let alpha = self.log_alpha.exp();
        let normals = |rng: &mut NoiseRng, device: &Device| {
            Tensor::<2>::from_data(TensorData::new(rng.normals(n * ACTION_DIM), [n, ACTION_DIM]), device)
        };
        // The Bellman target, without gradients.
        let to_plain = |t: Tensor<2>| Tensor::<2>::from_data(t.into_data(), &plain);
        let next_obs = to_plain(batch.next_observations.clone());
        let next_value = if expert {
            self.target.min(next_obs, to_plain(batch.next_actions.clone()))
        } else {
            let (next_a, next_logp) = self.actor.valid().sample(next_obs.clone(), normals(rng, &plain));
            self.target.min(next_obs, next_a) - next_logp * alpha
        };
        let not_terminal = to_plain(batch.terminals.clone()).neg() + 1.0;
        let y = to_plain(batch.rewards.clone()) + next_value * not_terminal * config.gamma;
        let y = Tensor::<2>::from_data(y.into_data(), &self.device);

        let q1 = self.critic.q1.forward(batch.observations.clone(), batch.actions.clone());
        let q2 = self.critic.q2.forward(batch.observations.clone(), batch.actions.clone());
        let critic_loss = (q1 - y.clone()).square().mean() + (q2 - y).square().mean();
        let critic_value = scalar(critic_loss.clone().detach());
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critic);
        self.critic = self.critic_optimizer.step(config.critic_learning_rate, self.critic, grads);

        let (a, logp) = self.actor.sample(batch.observations.clone(), normals(rng, &self.device));
        let actor_loss = if expert {
            (a - batch.actions).square().sum_dim(1).mean()
        } else {
            (logp.clone() * alpha - self.critic.min(batch.observations, a)).mean()
        };
        let actor_value = scalar(actor_loss.clone().detach());
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
        self.actor = self.actor_optimizer.step(config.actor_learning_rate, self.actor, grads);

        if !expert && config.alpha_learning_rate > 0.0 {
            // J(alpha) = E[-alpha (log pi + H-bar)], minimised over log alpha by Adam.
            let grad = -(scalar(logp.detach().mean()) + config.target_entropy);
            let (m, v, t) = &mut self.alpha_adam;
            *t += 1;
            *m = 0.9 * *m + 0.1 * grad;
            *v = 0.999 * *v + 0.001 * grad * grad;
            let m_hat = *m / (1.0 - 0.9f64.powi(*t as i32));
            let v_hat = *v / (1.0 - 0.999f64.powi(*t as i32));
            self.log_alpha -= config.alpha_learning_rate * m_hat / (v_hat.sqrt() + 1e-8);
        }
        self.target = self.target.polyak(&self.critic.valid(), config.tau);
        (self, critic_value, actor_value)
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        crate::store::save_weights(&self.actor, &dir.join("actor.bpk"))?;
        crate::store::save_weights(&self.critic, &dir.join("critic.bpk"))?;
        crate::store::save_weights(&self.target, &dir.join("target.bpk"))?;
        checkpoint::save_optimizer(&self.actor_optimizer, &dir.join("actor_optimizer.bpk"))?;
        checkpoint::save_optimizer(&self.critic_optimizer, &dir.join("critic_optimizer.bpk"))
    }

    fn load(
        config: &SacTrainingConfig,
        dir: &Path,
        state: &LoopState,
        device: &Device,
    ) -> Result<Self, TrainError> {
        let mut learner = Self::new(config, device);
        checkpoint::load_module(&mut learner.actor, &dir.join("actor.bpk"))?;
        checkpoint::load_module(&mut learner.critic, &dir.join("critic.bpk"))?;
        let mut target = TwinCritic::new(&config.network, &Device::flex());
        checkpoint::load_module(&mut target, &dir.join("target.bpk"))?;
        learner.target = target;
        learner.actor_optimizer = checkpoint::load_optimizer(adam(), &dir.join("actor_optimizer.bpk"))?;
        learner.critic_optimizer = checkpoint::load_optimizer(adam(), &dir.join("critic_optimizer.bpk"))?;
        learner.log_alpha = state.log_alpha;
        learner.alpha_adam = state.alpha_adam;
        Ok(learner)
    }
}

/// Trains SAC, checkpointing into `out` and resuming from a checkpoint there made with the same
/// config; returns the actor (plain device) and the run's record.
pub fn train_sac(
    config: &SacTrainingConfig,
    env: &Config,
    out: &Path,
    progress: &mut dyn FnMut(SacProgress),
) -> Result<(Actor, SacRecord), TrainError> {
    config.validate()?;
    std::fs::create_dir_all(out).map_err(crate::store::StoreError::io(out))?;
    let start = std::time::Instant::now();
    let device = Device::flex().autodiff();
    device.seed(config.seed);
    let env = env.clone();
    let demos = config.demonstrations.episodes;
    let drawn = super::Drawn { sizes: config.crowd_sizes(), scenarios: &config.scenarios };
    let scenes = super::scenes(&env, SeedSpec::CrowdNavTrain, &drawn, demos + config.episodes);
    // Training episodes go on through a collision; validation ends them, as CrowdNav does.
    let mut training = {
        let mut env = env.clone();
        env.env.collision = CollisionRule::Continue;
        Env::new(env)
    };
    let mut runner = Env::new(env.clone());
    let dim = config.network.observation_dim();

    let resume = std::fs::read_to_string(checkpoint::dir(out).join("state.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<LoopState>(&s).ok())
        .filter(|s| &s.config == config);
    let mut updates_owed = 0.0;
    let (mut learner, mut replay, mut rng, first_episode, mut recent, mut record, mut validation_success) =
        match resume {
            Some(state) => {
                let dir = checkpoint::dir(out);
                let learner = Learner::load(config, &dir, &state, &device)?;
                let replay = Replay::load(dim, config.capacity, state.replay_len, state.replay_next, &dir)?;
                let mut record = state.record;
                record.resumed_from = Some(state.episode);
                updates_owed = state.updates_owed;
                (learner, replay, state.rng, state.episode, state.recent, record, state.validation_success)
            }
            None => {
                let replay = demonstrations(config, &env, &scenes[..demos], &mut training, dim, progress);
                let (learner, rng, record) = pretrain(config, &replay, &device, progress);
                (learner, replay, rng, 0, Vec::new(), record, None)
            }
        };

    // 3. Soft actor-critic. `best` is the best-validated actor so far.
    let mut best = best_so_far(config, &record, out)?;
    for episode in first_episode..config.episodes {
        let scene = &scenes[demos + episode];
        let seed = scene.seed;
        let log: ActionLog = Arc::new(Mutex::new(Vec::new()));
        let policy = Sac::new(Arc::new(learner.actor.valid()), &config.network)
            .with_exploration(config.seed ^ (u64::from(seed) << 20), log.clone());
        let (steps, reached) =
            training_episode(&mut training, &env, config, scene, Box::new(policy), Some(&log));
        steps.iter().for_each(|t| replay.push(t));
        recent.push(reached);
        if recent.len() > 100 {
            recent.remove(0);
        }
        updates_owed += config.updates_per_step * steps.len() as f64;
        let (next, critic_sum, actor_sum, n) =
            sac_updates(learner, config, &replay, &mut rng, &device, &mut updates_owed);
        learner = next;
        let success = recent.iter().filter(|&&s| s).count() as f64 / recent.len() as f64;
        record.history.push((episode + 1, critic_sum / n, actor_sum / n, learner.log_alpha.exp(), success));
        if config.validate_every > 0 && (episode + 1) % config.validate_every == 0 {
            let v = validate(&learner.actor.valid(), config, &env, &mut runner);
            record.validation.push((episode + 1, v));
            validation_success = Some(v);
            if config.keep_best_validated && best.as_ref().is_none_or(|(b, _)| v >= *b) {
                best = Some((v, learner.actor.valid()));
                record.kept_episode = Some(episode + 1);
            }
        }
        progress(SacProgress {
            phase: "soft actor-critic",
            done: episode + 1,
            total: config.episodes,
            critic_loss: critic_sum / n,
            actor_loss: actor_sum / n,
            alpha: learner.log_alpha.exp(),
            success_rate: Some(success),
            validation_success,
        });
        if config.checkpoint_every > 0
            && (episode + 1) % config.checkpoint_every == 0
            && episode + 1 < config.episodes
        {
            let mut record = record.clone();
            record.seconds += start.elapsed().as_secs_f64();
            let state = LoopState {
                config: config.clone(),
                episode: episode + 1,
                log_alpha: learner.log_alpha,
                alpha_adam: learner.alpha_adam,
                rng: rng.clone(),
                recent: recent.clone(),
                replay_len: replay.len,
                replay_next: replay.next,
                updates_owed,
                record,
                validation_success,
            };
            save_checkpoint(out, &learner, best.as_ref().map(|(_, a)| a), &replay, &state)?;
        }
    }
    record.seconds += start.elapsed().as_secs_f64();
    let actor = match best {
        Some((_, actor)) => actor,
        None => learner.actor.valid(),
    };
    Ok((actor, record))
}

/// Writes the actor, its config and the record into `dir`, and drops the checkpoint.
pub fn save_sac(
    actor: &Actor,
    config: &SacTrainingConfig,
    record: &SacRecord,
    dir: &Path,
) -> Result<(), crate::store::StoreError> {
    crate::store::save_model_folder(dir, crate::policy::sac::WEIGHTS_FILE, actor, config, record)?;
    checkpoint::remove(dir);
    Ok(())
}
