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

/// How an empowerment-aware SARL (`sarl-e`) uses the humans' empowerment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TermForm {
    /// SCR's value target (van der Heiden et al. 2020, `crowd_nav/policy/scr.py`):
    /// (1 - weight) y_TD + weight E(s'), E the humans' mean measure at the next state.
    Target,
    /// The reward less weight x the step's empowerment cost against the no-robot baseline (the
    /// same seed's crowd alone): the baseline's mean measure minus the episode's, at the next state.
    Reward,
}

/// The empowerment term of an empowerment-aware SARL (`[empowerment]`; absent: plain SARL).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmpowermentTerm {
    pub form: TermForm,
    /// The measure whose mean over the humans is used: paper, stochastic, reach or map_exact.
    pub measure: crate::metrics::Measure,
    /// beta (form `target`, 0..=1) or lambda (form `reward`, 0..=10).
    pub weight: f64,
    /// The estimator's model folder, for an estimated measure (default: `assets/models/empowerment`,
    /// or `assets/models/empowerment-stochastic` for `stochastic`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<std::path::PathBuf>,
}

impl EmpowermentTerm {
    /// The weight's allowed range for the form.
    pub fn weight_range(form: TermForm) -> (f64, f64) {
        match form {
            TermForm::Target => (0.0, 1.0),
            TermForm::Reward => (0.0, 10.0),
        }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let (lo, hi) = Self::weight_range(self.form);
        super::check_closed("empowerment.weight", self.weight, lo, hi)
    }
}

/// `train sarl-e --sweep`: the same training at a reduced budget, once per weight, each model
/// then measured on validation seeds (the trade-off curve).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// The weights (beta or lambda) trained, each in the form's range.
    pub weights: Vec<f64>,
    /// Each point's ORCA demonstrations and reinforcement episodes (the reduced budget).
    pub imitation_episodes: usize,
    pub episodes: usize,
    /// Validation seeds each point is measured on (CrowdNav's, from 0; never the test seeds).
    pub validation_episodes: usize,
}

/// Whether the humans see the robot in training: `false` (CrowdNav's invisible robot), `true`
/// (SCR's visible one), or the share of reinforcement episodes, in 0..=1, in which they see it,
/// spread evenly (0.5: every other episode), so a model learns both crowds. Demonstrations and
/// validation follow the same rule (validation measures each setting trained in).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TrainingVisibility {
    Always(bool),
    Share(f64),
}

impl Default for TrainingVisibility {
    fn default() -> Self {
        Self::Always(false)
    }
}

impl From<bool> for TrainingVisibility {
    fn from(visible: bool) -> Self {
        Self::Always(visible)
    }
}

impl TrainingVisibility {
    /// The share of episodes with a visible robot.
    pub fn share(self) -> f64 {
        match self {
            Self::Always(v) => f64::from(u8::from(v)),
            Self::Share(s) => s,
        }
    }

    /// Whether the robot is visible in episode `i`: exactly `floor(n s)` of the first n episodes
    /// have it, for every n.
    pub fn in_episode(self, i: usize) -> bool {
        let s = self.share();
        ((i + 1) as f64 * s).floor() > (i as f64 * s).floor()
    }

    /// The settings episodes are trained in: `[false]`, `[true]` or both.
    pub fn settings(self) -> Vec<bool> {
        let s = self.share();
        [false, true].into_iter().filter(|&v| if v { s > 0.0 } else { s < 1.0 }).collect()
    }

    fn is_never(&self) -> bool {
        *self == Self::Always(false)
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
    /// Whether the humans see the robot in training (react to it), as SCR trains ([`TrainingVisibility`]).
    /// Left out of a written config when false.
    #[serde(skip_serializing_if = "TrainingVisibility::is_never")]
    pub visible: TrainingVisibility,
    /// A SARL model folder whose value network starts reinforcement: it drives the
    /// `imitation.episodes` demonstrations that fill the replay memory (in ORCA's place), and
    /// imitation's fitting is skipped. Its network must be this config's; its weights' SHA-256 is
    /// kept in the record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub init: Option<std::path::PathBuf>,
    /// The empowerment term (`sarl-e`); absent: CrowdNav's SARL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub empowerment: Option<EmpowermentTerm>,
    /// The trade-off sweep (`train sarl-e --sweep`); not written beside a model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepConfig>,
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
            visible: TrainingVisibility::Always(false),
            init: None,
            empowerment: None,
            sweep: None,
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
        if let TrainingVisibility::Share(share) = self.visible {
            super::check_closed("visible", share, 0.0, 1.0)?;
        }
        if let Some(term) = &self.empowerment {
            term.validate()?;
        }
        if let Some(sweep) = &self.sweep {
            let Some(term) = &self.empowerment else {
                return Err(ConfigError::out_of_range(
                    "sweep",
                    "a table",
                    "a sweep only beside an [empowerment] table (the weights are its weight)",
                ));
            };
            let (lo, hi) = EmpowermentTerm::weight_range(term.form);
            let ok = |w: f64| w.is_finite() && (lo..=hi).contains(&w);
            let distinct = sweep.weights.iter().enumerate().all(|(i, w)| !sweep.weights[..i].contains(w));
            if sweep.weights.is_empty()
                || sweep.weights.len() > 20
                || !sweep.weights.iter().all(|&w| ok(w))
                || !distinct
            {
                return Err(ConfigError::out_of_range(
                    "sweep.weights",
                    format!("{:?}", sweep.weights),
                    &format!("1 to 20 distinct weights in {lo}..={hi}"),
                ));
            }
            int("sweep.imitation_episodes", sweep.imitation_episodes, 1, 1_000_000)?;
            int("sweep.episodes", sweep.episodes, 0, 10_000_000)?;
            int("sweep.validation_episodes", sweep.validation_episodes, 1, 10_000)?;
        }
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
