//! The estimator's settings (EMPOWERMENT.md's choices as defaults). Saved beside the weights.

use serde::{Deserialize, Serialize};

use super::occupancy::OccupancyMapConfig;
use crate::config::{ConfigError, check_count, check_int, check_open_closed};

/// How the source policy w(a | z) is trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceMode {
    /// The paper's L_policy: negative log-likelihood of the humans' observed actions.
    Behaviour,
    /// w maximises the bound (Mohamed & Rezende): empowerment proper.
    Max,
}

/// What the transition network gives for (z, a).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransitionKind {
    /// The paper's: a point estimate T(z, a) of the next map (planning learns to invert it, so
    /// E_hat measures how invertible T is, not the channel's information).
    #[default]
    Deterministic,
    /// A distribution over next maps: per-cell Bernoulli occupancy, Gaussian velocities with a
    /// learned variance (zero where the sampled cell is empty). The planning network is trained
    /// on maps sampled from it, and E_hat is the Barber-Agakov bound under that model.
    Stochastic,
}

impl TransitionKind {
    fn is_deterministic(&self) -> bool {
        *self == Self::Deterministic
    }
}

/// Layer widths of the three networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkWidths {
    /// Source: z -> hidden... -> (mean, log-std).
    pub source_hidden: Vec<usize>,
    /// Transition: a -> transition_action and z -> transition_state, joined, hidden... -> z'.
    pub transition_action: usize,
    pub transition_state: usize,
    pub transition_hidden: Vec<usize>,
    /// Planning: z -> planning_state and z' -> planning_next, joined, hidden... -> (mean, log-std).
    pub planning_state: usize,
    pub planning_next: usize,
    pub planning_hidden: Vec<usize>,
}

impl Default for NetworkWidths {
    /// About a fifth of van der Heiden et al.'s arithmetic, to fit the 2 ms scoring budget
    /// (20 humans x 32 samples); EMPOWERMENT.md's example has a 256-wide planning layer (2.0-2.2 ms).
    fn default() -> Self {
        Self {
            source_hidden: vec![256],
            transition_action: 128,
            transition_state: 128,
            transition_hidden: vec![],
            planning_state: 128,
            planning_next: 128,
            planning_hidden: vec![192],
        }
    }
}

impl NetworkWidths {
    /// van der Heiden et al.'s widths: source 48-400-4, planning [400, 400]-300-300-4,
    /// transition [400, 300]-48.
    pub fn van_der_heiden() -> Self {
        Self {
            source_hidden: vec![400],
            transition_action: 400,
            transition_state: 300,
            transition_hidden: vec![],
            planning_state: 400,
            planning_next: 400,
            planning_hidden: vec![300, 300],
        }
    }
}

/// Training settings (numbered steps in `training.rs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainingConfig {
    /// Gradient steps, 1..=10^7.
    pub steps: usize,
    /// Triples per mini-batch, 1..=65536.
    pub batch_size: usize,
    /// Adam's learning rate, (0, 1].
    pub learning_rate: f64,
    /// Write a checkpoint every this many steps (0: only at the end).
    pub checkpoint_every: usize,
    /// Seeds initial weights, batch order and action samples.
    pub seed: u64,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self { steps: 12000, batch_size: 256, learning_rate: 1e-3, checkpoint_every: 2000, seed: 0 }
    }
}

/// What `empowerment collect` runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollectConfig {
    /// Episodes per robot policy, 1..=100000 (training seeds 2000 + i, disjoint from the test set).
    pub episodes_per_policy: usize,
    /// Crowd sizes to pool (each 0..=50); episodes are split evenly over them.
    pub humans: Vec<i64>,
    /// Scenarios to pool (none: the environment's own); each crowd size's episodes are split
    /// evenly over them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<crate::scenario::ScenarioKind>,
}

impl Default for CollectConfig {
    fn default() -> Self {
        Self { episodes_per_policy: 800, humans: vec![5, 10, 15, 20], scenarios: Vec::new() }
    }
}

/// The whole estimator configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    pub map: OccupancyMapConfig,
    pub source: SourceMode,
    /// Monte Carlo samples M per estimate, 1..=4096. More is smoother and slower.
    pub samples: usize,
    /// Floor on both standard deviations (pre-squash, as a fraction of v_max), (0, 10].
    pub sigma_min: f64,
    /// Squash actions by tanh into [-v_max, v_max]^2 (the exact log-density correction is applied).
    pub squash: bool,
    /// `deterministic` (the paper's) or `stochastic` (a true lower bound on the model's information).
    #[serde(skip_serializing_if = "TransitionKind::is_deterministic")]
    pub transition: TransitionKind,
    pub widths: NetworkWidths,
    pub training: TrainingConfig,
    pub collect: CollectConfig,
    /// The humans of the training data (written by `empowerment train`; none in folders trained
    /// before it was recorded: CrowdNav's humans are assumed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub domain: Option<super::domain::TrainingDomain>,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            map: OccupancyMapConfig::default(),
            source: SourceMode::Behaviour,
            samples: 32,
            sigma_min: 0.05,
            squash: true,
            transition: TransitionKind::Deterministic,
            widths: NetworkWidths::default(),
            training: TrainingConfig::default(),
            collect: CollectConfig::default(),
            domain: None,
        }
    }
}

impl EstimatorConfig {
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        crate::config::parse_checked(text, Self::validate)
    }

    pub fn load(path: &std::path::Path) -> Result<Self, ConfigError> {
        crate::config::load_toml(path, Self::from_toml)
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let Self {
            map,
            source: _,
            samples,
            sigma_min,
            squash: _,
            transition,
            widths,
            training,
            collect,
            domain,
        } = self;
        if let Some(d) = domain {
            for (field, [lo, hi], max) in [("domain.v_pref", d.v_pref, 5.0), ("domain.radius", d.radius, 2.0)]
            {
                if !(lo > 0.0 && lo <= hi && hi <= max) {
                    return Err(ConfigError::out_of_range(
                        field,
                        format!("[{lo}, {hi}]"),
                        &format!("[least, most] within (0, {max}]"),
                    ));
                }
            }
        }
        check_count("map.cells_x", map.cells_x, 1, 32)?;
        check_count("map.cells_y", map.cells_y, 1, 32)?;
        check_open_closed("map.cell_size", map.cell_size, 0.0, 10.0)?;
        if map.walls && *transition == TransitionKind::Stochastic {
            // The stochastic transition models occupancy and velocity only (NextMapDistribution).
            return Err(ConfigError::out_of_range(
                "map.walls",
                "true",
                "false with transition = \"stochastic\" (its next-map distribution has no walls channel)",
            ));
        }
        check_count("samples", *samples, 1, 4096)?;
        check_open_closed("sigma_min", *sigma_min, 0.0, 10.0)?;
        for (field, w) in [
            ("widths.transition_action", widths.transition_action),
            ("widths.transition_state", widths.transition_state),
            ("widths.planning_state", widths.planning_state),
            ("widths.planning_next", widths.planning_next),
        ] {
            check_count(field, w, 1, 4096)?;
        }
        for (field, list) in [
            ("widths.source_hidden", &widths.source_hidden),
            ("widths.transition_hidden", &widths.transition_hidden),
            ("widths.planning_hidden", &widths.planning_hidden),
        ] {
            for &w in list {
                check_count(field, w, 1, 4096)?;
            }
        }
        check_count("training.steps", training.steps, 1, 10_000_000)?;
        check_count("training.batch_size", training.batch_size, 1, 65_536)?;
        check_open_closed("training.learning_rate", training.learning_rate, 0.0, 1.0)?;
        check_count("collect.episodes_per_policy", collect.episodes_per_policy, 1, 100_000)?;
        if collect.humans.is_empty() {
            return Err(ConfigError::out_of_range("collect.humans", "[]", "a list of crowd sizes in 0..=50"));
        }
        for &h in &collect.humans {
            check_int("collect.humans", h, 0, crate::config::MAX_HUMANS)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_config_is_the_default() {
        let text = include_str!("../../assets/configs/empowerment.toml");
        assert_eq!(EstimatorConfig::from_toml(text).unwrap(), EstimatorConfig::default());
    }

    #[test]
    fn bad_values_name_the_field() {
        let err = EstimatorConfig::from_toml("samples = 0").unwrap_err().to_string();
        assert_eq!(err, "samples = 0 is out of range: allowed an integer in 1..=4096");
        let err = EstimatorConfig::from_toml("[map]\ncell_size = nan").unwrap_err().to_string();
        assert!(err.starts_with("map.cell_size = NaN is out of range"), "{err}");
        assert!(
            EstimatorConfig::from_toml("[training]\nstepz = 3").unwrap_err().to_string().contains("stepz")
        );
    }
}
