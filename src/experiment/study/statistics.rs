//! The `statistics` stage, per visibility setting and per value (Mean Empowerment, the
//! empowerment cost): the paper's unpaired tests (Shapiro-Wilk, Kruskal-Wallis, Dunn) with
//! Cliff's delta, and the paired tests with seeds as blocks (Friedman, Kendall's W, Nemenyi,
//! Conover, Wilcoxon with rank-biserial correlations, bootstrap intervals of the median paired
//! difference). Read from `episodes.csv` through the same parsers as `empowernav stats --where`,
//! so the numbers are the command's on the same rows.

use serde::{Deserialize, Serialize};

use super::super::error::{ExperimentError, io};
use super::super::progress::ExperimentProgress;
use super::config::{ExperimentConfig, setting_name};
use super::stage_files::write;
use crate::stats::cliffs_delta;
use crate::stats::report::{BlockedData, GroupedData, PairedReport, StatsReport};

/// The values compared, as `episodes.csv` names them: each measure's episode mean and its cost
/// against the no-robot baseline, the paper's first.
pub fn values(config: &ExperimentConfig) -> Vec<&'static str> {
    crate::empowerment::Measure::reported_all()
        .filter(|m| config.measures.contains(m))
        .flat_map(|m| [m.episode_column(), m.cost_column()])
        .collect()
}

/// A value's name in sentences.
pub fn value_label(value: &str) -> String {
    match value {
        "mean_empowerment" => "Mean Empowerment".into(),
        "empowerment_cost" => "the empowerment cost".into(),
        v => match (v.strip_suffix("_cost"), v.strip_prefix("mean_")) {
            (Some(m), _) => format!("the {m} cost"),
            (None, Some(m)) => format!("mean {m}"),
            (None, None) => v.into(),
        },
    }
}

/// The bootstrap intervals' level.
pub const LEVEL: f64 = 0.95;

/// A k x k matrix of pairwise numbers, rows and columns in `groups` order (None on the diagonal
/// where a number of a group with itself means nothing).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairMatrix {
    pub groups: Vec<String>,
    pub values: Vec<Vec<Option<f64>>>,
}

pub use crate::stats::report::PairedDifferences;

/// Every test of one value in one setting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValueStatistics {
    /// The `where` of these rows: `visible = false` or `true`.
    pub rows: String,
    pub unpaired: StatsReport,
    /// Cliff's delta of row vs column (unpaired effect size beside Dunn's test).
    pub cliffs_delta: PairMatrix,
    pub paired: PairedReport,
    pub paired_differences: PairedDifferences,
}

fn bad(e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Stage(format!("episodes.csv: {e}"))
}

/// The tests of `value` over the rows of one setting of `episodes.csv`.
pub fn value_statistics(
    config: &ExperimentConfig,
    episodes_csv: &str,
    visible: bool,
    value: &str,
) -> Result<ValueStatistics, ExperimentError> {
    let filter = [("visible".to_string(), visible.to_string())];
    let grouped = GroupedData::from_csv_where(episodes_csv, "policy", value, &filter).map_err(bad)?;
    let blocked = BlockedData::from_csv_where(episodes_csv, "policy", value, "case", &filter).map_err(bad)?;
    let k = grouped.names.len();
    let cliffs: Vec<Vec<Option<f64>>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| (i != j).then(|| cliffs_delta(&grouped.groups[i], &grouped.groups[j])).flatten())
                .collect()
        })
        .collect();
    Ok(ValueStatistics {
        rows: format!("visible = {visible}"),
        unpaired: StatsReport::compute(&grouped),
        cliffs_delta: PairMatrix { groups: grouped.names.clone(), values: cliffs },
        paired: PairedReport::compute(&blocked, config.zero_method),
        paired_differences: PairedDifferences::compute(
            &blocked,
            config.bootstrap_resamples,
            config.bootstrap_seed,
            LEVEL,
        ),
    })
}

/// One value's tests in one setting, or why they cannot be computed on the run's data (an exact
/// reference can be constant over a small run: no option ever taken).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ValueResult {
    Computed(Box<ValueStatistics>),
    NotComputable { not_computable: String },
}

/// How the bootstrap intervals were drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    pub resamples: usize,
    pub seed: u64,
    pub level: f64,
    pub of: String,
}

/// `statistics.json`: `{settings, values, bootstrap, <setting>: {<value>: ...}}`, written by the
/// statistics stage and read back, typed, by the figures and the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    pub settings: Vec<String>,
    pub values: Vec<String>,
    pub bootstrap: Bootstrap,
    #[serde(flatten)]
    pub by_setting: std::collections::BTreeMap<String, std::collections::BTreeMap<String, ValueResult>>,
}

impl Statistics {
    /// Reads `out/statistics.json`; the error names the file.
    pub fn read(out: &std::path::Path) -> Result<Self, ExperimentError> {
        let path = out.join("statistics.json");
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        serde_json::from_str(&text).map_err(|e| {
            ExperimentError::Stage(format!(
                "{}: {e} (damaged, or from another version): rerun",
                path.display()
            ))
        })
    }

    /// One value's result in one setting; the error names what the file lacks.
    pub fn of(&self, setting: &str, value: &str) -> Result<&ValueResult, ExperimentError> {
        self.by_setting.get(setting).and_then(|s| s.get(value)).ok_or_else(|| {
            ExperimentError::Stage(format!("statistics.json has no {value} for the {setting} robot: rerun"))
        })
    }

    /// One value's tests in one setting, where they were computed.
    pub fn computed(&self, setting: &str, value: &str) -> Result<&ValueStatistics, ExperimentError> {
        match self.of(setting, value)? {
            ValueResult::Computed(s) => Ok(s),
            ValueResult::NotComputable { not_computable } => Err(ExperimentError::Stage(format!(
                "statistics.json: {value} for the {setting} robot is not computable ({not_computable})"
            ))),
        }
    }
}

/// Writes `statistics.json` ([`Statistics`]).
pub fn statistics_stage(
    config: &ExperimentConfig,
    out: &std::path::Path,
    progress: &dyn ExperimentProgress,
) -> Result<(), ExperimentError> {
    let values = values(config);
    progress.stage("statistics", (config.visible.len() * values.len()) as u64);
    let path = out.join("episodes.csv");
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let mut statistics = Statistics {
        settings: config.visible.iter().map(|&v| setting_name(v).to_string()).collect(),
        values: values.iter().map(|v| v.to_string()).collect(),
        bootstrap: Bootstrap {
            resamples: config.bootstrap_resamples,
            seed: config.bootstrap_seed,
            level: LEVEL,
            of: "the median over seeds of the paired difference, row minus column (percentile interval)"
                .into(),
        },
        by_setting: Default::default(),
    };
    for &visible in &config.visible {
        let mut per_value = std::collections::BTreeMap::new();
        for &value in &values {
            let result = match value_statistics(config, &text, visible, value) {
                Ok(stats) => ValueResult::Computed(Box::new(stats)),
                Err(e) if !matches!(value, "mean_empowerment" | "empowerment_cost") => {
                    ValueResult::NotComputable { not_computable: e.to_string() }
                }
                Err(e) => return Err(e),
            };
            per_value.insert(value.to_string(), result);
            progress.tick();
        }
        statistics.by_setting.insert(setting_name(visible).into(), per_value);
    }
    // Through a JSON value, as the file was always written: the same keys in the same order.
    let json = serde_json::to_value(&statistics).expect("serializes");
    let text = serde_json::to_string_pretty(&json).expect("serializes") + "\n";
    write(out, "statistics.json", &text)
}
