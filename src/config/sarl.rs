//! SARL's config, saved beside its weights: the value network's layer sizes and everything
//! its training uses (CrowdNav's policy.config and train.config in [`Default`]).

use serde::{Deserialize, Serialize};

use super::ConfigError;

/// Layer sizes (CrowdNav's sarl config in [`Default`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValueNetworkConfig {
    pub mlp1: Vec<usize>,
    pub mlp2: Vec<usize>,
    pub attention: Vec<usize>,
    pub mlp3: Vec<usize>,
    /// Observes the walls: 16 rays in the robot's own state (beside its 6 numbers). Left out of
    /// a written config when false, so an open-floor model's files are what they were.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub sees_walls: bool,
}

impl Default for ValueNetworkConfig {
    fn default() -> Self {
        Self {
            mlp1: vec![150, 100],
            mlp2: vec![100, 50],
            attention: vec![100, 100, 1],
            mlp3: vec![150, 100, 100, 1],
            sees_walls: false,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImitationConfig {
    pub episodes: usize,
    pub epochs: usize,
    pub learning_rate: f64,
    /// The demonstrating ORCA robot's safety space (CrowdNav: 0.15 when the robot is invisible).
    pub safety_space: f64,
}

impl Default for ImitationConfig {
    fn default() -> Self {
        Self { episodes: 3000, epochs: 50, learning_rate: 0.01, safety_space: 0.15 }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReinforcementConfig {
    pub episodes: usize,
    pub batches_per_episode: usize,
    pub learning_rate: f64,
    pub capacity: usize,
    pub epsilon_start: f64,
    pub epsilon_end: f64,
    /// Episodes over which epsilon falls linearly.
    pub epsilon_decay: usize,
    pub target_update_every: usize,
    /// Validate the greedy policy every this many episodes (0: never), on CrowdNav's validation
    /// seeds (the first `validation_cases` placeable ones from 0). It does not change training.
    pub validate_every: usize,
    pub validation_cases: usize,
    /// Checkpoint every this many episodes (0: never); a rerun with the same config resumes.
    pub checkpoint_every: usize,
}

impl Default for ReinforcementConfig {
    fn default() -> Self {
        Self {
            episodes: 10_000,
            batches_per_episode: 100,
            learning_rate: 0.001,
            capacity: 100_000,
            epsilon_start: 0.5,
            epsilon_end: 0.1,
            epsilon_decay: 4000,
            target_update_every: 50,
            validate_every: 1000,
            validation_cases: 100,
            checkpoint_every: 250,
        }
    }
}

/// Everything SARL's training uses (CrowdNav's policy.config and train.config in [`Default`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SarlTrainingConfig {
    pub network: ValueNetworkConfig,
    pub gamma: f64,
    pub batch_size: usize,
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
    pub query_env: bool,
    pub imitation: ImitationConfig,
    pub reinforcement: ReinforcementConfig,
    pub seed: u64,
}

impl Default for SarlTrainingConfig {
    fn default() -> Self {
        Self {
            network: ValueNetworkConfig::default(),
            gamma: 0.9,
            batch_size: 100,
            humans: 5,
            humans_min: None,
            scenarios: Vec::new(),
            query_env: true,
            imitation: ImitationConfig::default(),
            reinforcement: ReinforcementConfig::default(),
            seed: 0,
        }
    }
}

impl SarlTrainingConfig {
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
        use super::{check_count as int, check_open_closed as num};
        num("gamma", self.gamma, 0.0, 1.0)?;
        int("batch_size", self.batch_size, 1, 65_536)?;
        super::check_training_crowd(self.humans, self.humans_min)?;
        let rl = &self.reinforcement;
        super::check_closed("reinforcement.epsilon_start", rl.epsilon_start, 0.0, 1.0)?;
        super::check_closed("reinforcement.epsilon_end", rl.epsilon_end, 0.0, 1.0)?;
        int("reinforcement.batches_per_episode", rl.batches_per_episode, 0, 100_000)?;
        int("reinforcement.validation_cases", rl.validation_cases, 1, 1000)?;
        int("imitation.episodes", self.imitation.episodes, 1, 1_000_000)?;
        int("imitation.epochs", self.imitation.epochs, 0, 10_000)?;
        num("imitation.learning_rate", self.imitation.learning_rate, 0.0, 10.0)?;
        int("reinforcement.episodes", self.reinforcement.episodes, 0, 10_000_000)?;
        int("reinforcement.capacity", self.reinforcement.capacity, 1, 100_000_000)?;
        num("reinforcement.learning_rate", self.reinforcement.learning_rate, 0.0, 10.0)?;
        for (field, list) in [
            ("network.mlp1", &self.network.mlp1),
            ("network.mlp2", &self.network.mlp2),
            ("network.attention", &self.network.attention),
            ("network.mlp3", &self.network.mlp3),
        ] {
            if list.is_empty() || list.iter().any(|&w| w == 0 || w > 4096) {
                return Err(ConfigError::out_of_range(
                    field,
                    format!("{list:?}"),
                    "a non-empty list of widths in 1..=4096",
                ));
            }
        }
        for (field, list) in
            [("network.attention", &self.network.attention), ("network.mlp3", &self.network.mlp3)]
        {
            if list.last() != Some(&1) {
                return Err(ConfigError::out_of_range(
                    field,
                    format!("{list:?}"),
                    "a list ending in 1 (one score or value)",
                ));
            }
        }
        Ok(())
    }
}
