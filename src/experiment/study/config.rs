//! The `experiment` command's config (`assets/configs/paper.toml` holds the paper's).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::config::{Config, ConfigError, MAX_HUMANS, PolicySpec, RobotPolicyKind, check_count, check_int};
use crate::empowerment::Measure;
use crate::scenario::{ScenarioKind, SeedSpec};
use crate::stats::ZeroMethod;

/// Where the trained models are: the estimator's folder, and each learned policy's by its name
/// (`sarl = "DIR"`); a learned policy not named here is `assets/models/NAME`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelPaths {
    pub empowerment: PathBuf,
    /// Every other key: a learned policy's folder. `deny_unknown_fields` cannot sit beside a
    /// flattened map, so [`Self::policy_dirs`] refuses a key that names no learned policy.
    #[serde(flatten)]
    pub policies: std::collections::BTreeMap<String, PathBuf>,
}

impl Default for ModelPaths {
    fn default() -> Self {
        Self { empowerment: "assets/models/empowerment".into(), policies: Default::default() }
    }
}

impl ModelPaths {
    /// The learned policies' folders; the error names a key that is no learned policy.
    pub fn policy_dirs(&self) -> Result<crate::policy::ModelDirs, ConfigError> {
        let mut dirs = crate::policy::ModelDirs::default();
        for (name, dir) in &self.policies {
            dirs.set(name, dir.clone())
                .map_err(|why| ConfigError::out_of_range(&format!("models.{name}"), dir.display(), &why))?;
        }
        Ok(dirs)
    }
}

/// The paper's experiment (Sections V and VI).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentConfig {
    /// The simulation config (TOML) every episode runs under; none: CrowdNav's defaults.
    pub env: Option<PathBuf>,
    /// The robot policies compared, in the order tables and figures show them: built-ins by name,
    /// ONNX graphs as `onnx:PATH` (named `onnx:STEM` in tables).
    pub policies: Vec<PolicySpec>,
    /// Episodes per policy (the paper: 500).
    pub episodes: usize,
    /// Their seeds: `crowdnav-test` (1000 + i), `crowdnav-val`, `train` or an integer base.
    pub seeds: String,
    /// Humans in those episodes (the paper: 5).
    pub humans: i64,
    /// The crowd-size sweep (the paper: 5, 10, 15, 20).
    pub crowd_sizes: Vec<i64>,
    /// Episodes per policy and crowd size; seeds whose crowd cannot be placed are skipped (and
    /// counted) and the next ones used.
    pub crowd_size_episodes: usize,
    /// The episode of the paper's Fig. 6: this policy's case `example_case`.
    pub example_policy: RobotPolicyKind,
    pub example_case: usize,
    /// The visibility settings every policy runs under: `false` is the paper's (and CrowdNav's)
    /// invisible robot, which humans never react to; `true` a robot they see and avoid.
    pub visible: Vec<bool>,
    /// Resamples of the bootstrap interval of each pair's median paired difference.
    pub bootstrap_resamples: usize,
    /// The bootstrap's seed (quoted in the report).
    pub bootstrap_seed: u64,
    /// How the Wilcoxon signed-rank test treats zero differences: wilcox, pratt or zsplit.
    pub zero_method: ZeroMethod,
    /// Worker threads (0: all cores). Results do not depend on it.
    pub threads: usize,
    /// `experiment --threads N` (or Slurm's cores): this run's workers over `threads`. Not part
    /// of the config's record (`run.json`, slices), so slices run with other counts merge into
    /// the bytes of one run.
    #[serde(skip)]
    pub workers: Option<usize>,
    /// The measures reported: `paper` (always: the tables are built on it), and the exact
    /// references `reach` and `map_exact` (computed by the simulator, no model).
    pub measures: Vec<Measure>,
    /// Run the whole experiment once per scenario, into `OUT/<scenario>/`, with a report across
    /// them (`OUT/report.md`; `assets/configs/scenarios.toml`). Empty: the env config's scenario.
    /// (Left out of `run.json` when empty, so a run without it writes the bytes it always did.)
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<ScenarioKind>,
    /// The one scenario run (overrides the env config's `scenario.kind`; each of `scenarios` in
    /// turn). None: the env config's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<ScenarioKind>,
    pub models: ModelPaths,
}

/// A visibility setting's name in files and tables.
pub fn setting_name(visible: bool) -> &'static str {
    if visible { "visible" } else { "invisible" }
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            env: None,
            policies: [
                RobotPolicyKind::Orca,
                RobotPolicyKind::SAC,
                RobotPolicyKind::SARL,
                RobotPolicyKind::Linear,
            ]
            .map(PolicySpec::builtin)
            .into(),
            episodes: 500,
            seeds: "crowdnav-test".into(),
            humans: 5,
            crowd_sizes: vec![5, 10, 15, 20],
            crowd_size_episodes: 100,
            example_policy: RobotPolicyKind::Orca,
            example_case: 0,
            visible: vec![false, true],
            bootstrap_resamples: 10_000,
            bootstrap_seed: 2024,
            zero_method: ZeroMethod::Wilcox,
            threads: 0,
            workers: None,
            measures: Measure::reported_all().collect(),
            scenarios: Vec::new(),
            scenario: None,
            models: ModelPaths::default(),
        }
    }
}

impl ExperimentConfig {
    /// Whether the exact references are computed.
    pub fn exact(&self) -> bool {
        self.measures.iter().any(|m| m.is_exact())
    }

    /// The policies compared, as tables name them.
    pub fn policy_kinds(&self) -> Vec<RobotPolicyKind> {
        self.policies.iter().map(|p| p.kind).collect()
    }

    pub fn validate(&self) -> Result<SeedSpec, ConfigError> {
        if !self.measures.contains(&Measure::Paper) || self.measures.iter().any(|m| !m.reported()) {
            let names: Vec<&str> = Measure::reported_all().map(Measure::name).collect();
            return Err(ConfigError::out_of_range(
                "measures",
                format!("{:?}", self.measures.iter().map(|m| m.name()).collect::<Vec<_>>()),
                &format!("a list of {} that holds paper (the tables are built on it)", names.join(", ")),
            ));
        }
        let kinds = self.policy_kinds();
        for p in &kinds {
            crate::policy::registry::check(*p)
                .map_err(|why| ConfigError::out_of_range("policies", p.name(), &why))?;
        }
        if kinds.len() < 3 {
            let names: Vec<&str> = kinds.iter().map(|p| p.name()).collect();
            return Err(ConfigError::out_of_range(
                "policies",
                format!("{names:?}"),
                &format!(
                    "at least 3 of {} (Friedman's test compares 3 or more; for 2, run `eval` on each and \
                     `stats --block` on the rows)",
                    crate::policy::registry::names_allowed()
                ),
            ));
        }
        for (i, p) in kinds.iter().enumerate() {
            if kinds[..i].contains(p) {
                let allowed = if p.is_onnx() {
                    "each name at most once (two ONNX files with one name: rename one)"
                } else {
                    "each policy at most once"
                };
                return Err(ConfigError::out_of_range("policies", p.name(), allowed));
            }
        }
        self.models.policy_dirs()?;
        check_count("episodes", self.episodes, 3, 100_000)?;
        let seeds = SeedSpec::parse(&self.seeds).map_err(|_| {
            ConfigError::out_of_range(
                "seeds",
                &self.seeds,
                "crowdnav-test, crowdnav-val, train or an integer",
            )
        })?;
        seeds.check(self.episodes).map_err(|_| {
            let allowed = format!("1..={} for seeds = {:?}", seeds.capacity(), self.seeds);
            ConfigError::out_of_range("episodes", self.episodes, &allowed)
        })?;
        check_int("humans", self.humans, 1, MAX_HUMANS)?;
        for &n in &self.crowd_sizes {
            check_int("crowd_sizes", n, 1, MAX_HUMANS)?;
        }
        check_count("crowd_size_episodes", self.crowd_size_episodes, 1, 100_000)?;
        if !kinds.contains(&self.example_policy) {
            return Err(ConfigError::out_of_range(
                "example_policy",
                self.example_policy.name(),
                "one of the policies listed in `policies`",
            ));
        }
        check_count("example_case", self.example_case, 0, self.episodes - 1)?;
        let v = &self.visible;
        if !(1..=2).contains(&v.len()) || (v.len() == 2 && v[0] == v[1]) {
            return Err(ConfigError::out_of_range(
                "visible",
                format!("{:?}", self.visible),
                "[false], [true] or [false, true] (each setting once)",
            ));
        }
        check_count("bootstrap_resamples", self.bootstrap_resamples, 100, 1_000_000)?;
        check_count("threads", self.threads, 0, 1024)?;
        if !self.scenarios.is_empty() && self.scenario.is_some() {
            return Err(ConfigError::out_of_range(
                "scenario",
                format!("{:?}", self.scenario.map(ScenarioKind::name)),
                "none where `scenarios` lists the scenarios run",
            ));
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            if self.scenarios[..i].contains(s) {
                return Err(ConfigError::out_of_range("scenarios", s.name(), "each scenario at most once"));
            }
        }
        Ok(seeds)
    }

    /// The simulation config of the policy comparison.
    pub fn base_config(&self) -> Result<Config, ConfigError> {
        let mut config = match &self.env {
            Some(path) => Config::load(path)?,
            None => Config::default(),
        };
        config.scenario.humans = self.humans;
        if let Some(kind) = self.scenario {
            config.scenario.kind = kind;
        }
        config.validate()?;
        // A crowd the circle cannot hold would search seeds for minutes: refuse it up front.
        if config.scenario.kind == crate::scenario::ScenarioKind::CircleCrossing {
            for (field, n) in std::iter::once(("humans", self.humans))
                .chain(self.crowd_sizes.iter().map(|&n| ("crowd_sizes", n)))
            {
                let mut sized = config.clone();
                sized.scenario.humans = n;
                let max = sized.scenario_spec().max_circle_crowd();
                if n as usize > max {
                    return Err(ConfigError::out_of_range(
                        field,
                        n,
                        &format!(
                            "at most {max} humans on a circle of radius {} m (raise scenario.circle_radius in the env config)",
                            config.scenario.circle_radius
                        ),
                    ));
                }
            }
        }
        Ok(config)
    }
}
