//! SAC's config, saved beside its actor: the networks' sizes, how many humans the robot
//! observes, and everything its training uses (the paper's Appendix).

use serde::{Deserialize, Serialize};

use super::ConfigError;

/// Layer sizes and how many humans the robot observes (the paper's m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacNetworkConfig {
    /// The m nearest humans in the observation (fewer are padded with a far-away one).
    pub humans_observed: usize,
    pub actor: Vec<usize>,
    pub critic: Vec<usize>,
    /// Observes the walls: 16 rays after the humans (the ONNX contract 2's observation). Left
    /// out of a written config when false, so an open-floor model's files are what they were.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub sees_walls: bool,
}

impl Default for SacNetworkConfig {
    fn default() -> Self {
        Self { humans_observed: 5, actor: vec![256, 256], critic: vec![256, 256], sees_walls: false }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacRewards {
    /// r_s, on reaching the goal.
    pub success: f64,
    /// r_c, per human overlapped in a step.
    pub collision: f64,
    /// Weight of r_g = -d_g (the distance to the goal after the step).
    pub goal_distance: f64,
    /// Every reward is multiplied by this (keeps Q in a range the networks learn quickly).
    pub scale: f64,
}

impl Default for SacRewards {
    fn default() -> Self {
        Self { success: 20.0, collision: -20.0, goal_distance: 1.0, scale: 0.1 }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemonstrationConfig {
    /// ORCA episodes recorded into the replay memory before training.
    pub episodes: usize,
    /// The demonstrating ORCA robot's safety space (0 when the robot is visible).
    pub safety_space: f64,
    /// Gradient steps of pre-training on the demonstrations.
    pub pretrain_steps: usize,
}

impl Default for DemonstrationConfig {
    fn default() -> Self {
        Self { episodes: 200, safety_space: 0.15, pretrain_steps: 2000 }
    }
}

/// Everything SAC's training uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacTrainingConfig {
    pub network: SacNetworkConfig,
    /// The most humans in a training scene, 1..=50.
    pub humans: i64,
    /// The fewest, 0..=humans (absent: every scene has `humans`). Episode i has
    /// `humans_min + i mod (humans - humans_min + 1)` humans, so every size is trained on equally.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub humans_min: Option<i64>,
    /// The scenarios episodes cycle through (absent: the environment's, CrowdNav's circle
    /// crossing), so a model learns open floor and walls alike.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<crate::scenario::ScenarioKind>,
    /// Discount per step.
    pub gamma: f64,
    pub batch_size: usize,
    pub actor_learning_rate: f64,
    pub critic_learning_rate: f64,
    pub alpha_learning_rate: f64,
    /// Polyak factor of the target critics.
    pub tau: f64,
    /// H-bar (nats); -2 = -|A| as Haarnoja et al.
    pub target_entropy: f64,
    pub initial_alpha: f64,
    pub capacity: usize,
    pub rewards: SacRewards,
    pub demonstrations: DemonstrationConfig,
    /// SAC episodes after pre-training.
    pub episodes: usize,
    pub updates_per_step: f64,
    /// Validate the greedy policy every this many episodes (0: never) on CrowdNav's validation seeds.
    pub validate_every: usize,
    pub validation_cases: usize,
    /// Checkpoint every this many episodes (0: never).
    pub checkpoint_every: usize,
    /// Ship the actor of the best validation (the latest among ties) rather than the last one;
    /// SAC's greedy success moves a few points between validations.
    pub keep_best_validated: bool,
    pub seed: u64,
}

impl Default for SacTrainingConfig {
    fn default() -> Self {
        Self {
            network: SacNetworkConfig::default(),
            humans: 5,
            humans_min: None,
            scenarios: Vec::new(),
            gamma: 0.99,
            batch_size: 256,
            actor_learning_rate: 3e-4,
            critic_learning_rate: 3e-4,
            alpha_learning_rate: 3e-4,
            tau: 0.005,
            target_entropy: -2.0,
            initial_alpha: 0.1,
            capacity: 200_000,
            rewards: SacRewards::default(),
            demonstrations: DemonstrationConfig::default(),
            episodes: 3000,
            updates_per_step: 1.0,
            validate_every: 200,
            validation_cases: 100,
            checkpoint_every: 100,
            keep_best_validated: true,
            seed: 0,
        }
    }
}

impl SacTrainingConfig {
    /// The crowd sizes training cycles through.
    pub fn crowd_sizes(&self) -> std::ops::RangeInclusive<i64> {
        super::training_crowd(self.humans, self.humans_min)
    }

    /// Parses a TOML text (unknown keys refused) and checks every field's range.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        super::parse_checked(text, Self::validate)
    }

    /// Checks the fields a run relies on.
    pub fn validate(&self) -> Result<(), ConfigError> {
        use super::{check_closed, check_count as int, check_open_closed as num};
        int("network.humans_observed", self.network.humans_observed, 1, 50)?;
        for (field, list) in
            [("network.actor", &self.network.actor), ("network.critic", &self.network.critic)]
        {
            if list.is_empty() || list.iter().any(|&w| w == 0 || w > 4096) {
                return Err(ConfigError::out_of_range(
                    field,
                    format!("{list:?}"),
                    "a non-empty list of widths in 1..=4096",
                ));
            }
        }
        super::check_training_crowd(self.humans, self.humans_min)?;
        let r = &self.rewards;
        check_closed("rewards.success", r.success, -1e6, 1e6)?;
        check_closed("rewards.collision", r.collision, -1e6, 1e6)?;
        check_closed("rewards.goal_distance", r.goal_distance, -1e6, 1e6)?;
        int("validation_cases", self.validation_cases, 1, 1000)?;
        num("gamma", self.gamma, 0.0, 1.0)?;
        int("batch_size", self.batch_size, 1, 65_536)?;
        num("actor_learning_rate", self.actor_learning_rate, 0.0, 1.0)?;
        num("critic_learning_rate", self.critic_learning_rate, 0.0, 1.0)?;
        check_closed("alpha_learning_rate", self.alpha_learning_rate, 0.0, 1.0)?;
        num("tau", self.tau, 0.0, 1.0)?;
        check_closed("target_entropy", self.target_entropy, -100.0, 100.0)?;
        num("initial_alpha", self.initial_alpha, 0.0, 1e3)?;
        int("capacity", self.capacity, 1, 100_000_000)?;
        num("rewards.scale", self.rewards.scale, 0.0, 1e3)?;
        int("demonstrations.episodes", self.demonstrations.episodes, 0, 1_000_000)?;
        check_closed("demonstrations.safety_space", self.demonstrations.safety_space, 0.0, 2.0)?;
        int("episodes", self.episodes, 0, 10_000_000)?;
        check_closed("updates_per_step", self.updates_per_step, 0.0, 100.0)?;
        Ok(())
    }
}
