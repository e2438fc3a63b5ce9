//! What an empowerment-aware robot (`sarl-e`, issue 27) gains and costs: a model measured on
//! validation seeds (never the test seeds) with each seed's no-robot baseline, its success,
//! navigation time, discomfort and every measure's empowerment cost with 95 % intervals, the
//! paired test of two models' costs on the same seeds, and the trade-off curve over the trained
//! weights (`sweep.csv` and `figures/sweep.{png,svg}`).

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::error::ExperimentError;
use super::eval::{EvalOptions, run_eval};
use crate::config::Config;
use crate::empowerment::{Estimator, Measure, Measures};
use crate::policy::LearnedModels;
use crate::scenario::SeedSpec;
use crate::stats::{WilcoxonMethod, ZeroMethod, mean_interval, wilcoxon, wilson};

/// The intervals' level.
pub const LEVEL: f64 = 0.95;

/// One model's episodes in one setting, per validation case.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub visible: bool,
    pub success: Vec<bool>,
    /// Each episode's time (s); the navigation time is its mean over the successful ones.
    pub time: Vec<f64>,
    /// Each episode's share of human-steps closer than `discomfort_dist`.
    pub discomfort: Vec<f64>,
    /// Per reported measure, each episode's cost against its seed's no-robot crowd (none where
    /// the episode scores no state).
    pub costs: Vec<(Measure, Vec<Option<f64>>)>,
}

/// Runs `config`'s robot (policy and visibility as set there) on the first `episodes`
/// validation seeds, with every reported measure (the paper's with `estimator`) and each seed's
/// baseline.
pub fn measure(
    config: &Config,
    models: &LearnedModels,
    estimator: Option<Arc<Estimator>>,
    episodes: usize,
    threads: usize,
) -> Result<Measured, ExperimentError> {
    let measures = if estimator.is_some() {
        Measures::default()
    } else {
        Measures::default().with(Measure::Paper, false)
    };
    let options = EvalOptions {
        config: config.clone(),
        episodes,
        seeds: SeedSpec::CrowdNavVal,
        threads,
        estimator,
        measures,
        models: models.clone(),
        baseline: true,
        model_files: Vec::new(),
        scene: None,
    };
    let output = run_eval(&options, &|| {})?;
    let dt = output.time_step;
    let baselines = output.baseline.as_deref().unwrap_or_default();
    let summaries: Vec<_> = output.episodes.iter().map(|e| &e.summary).collect();
    let costs = Measure::reported_all()
        .filter(|&m| measures.has(m))
        .map(|m| {
            let per_episode = output
                .episodes
                .iter()
                .zip(baselines)
                .map(|(e, b)| b.means_over(e, dt).of(m).zip(e.summary.mean_of(m)).map(|(b, e)| b - e))
                .collect();
            (m, per_episode)
        })
        .collect();
    Ok(Measured {
        visible: config.robot.visible,
        success: summaries.iter().map(|s| s.outcome == crate::metrics::Outcome::Success).collect(),
        time: summaries.iter().map(|s| s.time).collect(),
        discomfort: summaries.iter().map(|s| s.discomfort_rate).collect(),
        costs,
    })
}

/// A value's mean and its interval over `n` episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// `success_rate`, `nav_time`, `discomfort_rate`, or a measure's cost column
    /// (`reach_cost`, ...).
    pub value: String,
    pub mean: f64,
    pub low: f64,
    pub high: f64,
    pub n: usize,
}

impl Measured {
    /// Success (Wilson interval), navigation time over the successful episodes, discomfort and
    /// each measure's cost (normal intervals of the mean).
    pub fn intervals(&self) -> Vec<Interval> {
        let mut out = Vec::new();
        let n = self.success.len();
        let successes = self.success.iter().filter(|&&s| s).count();
        if let Some((low, high)) = wilson(successes, n, LEVEL) {
            let mean = successes as f64 / n as f64;
            out.push(Interval { value: "success_rate".into(), mean, low, high, n });
        }
        let times: Vec<f64> =
            self.time.iter().zip(&self.success).filter(|(_, s)| **s).map(|(t, _)| *t).collect();
        let mut push = |value: &str, x: &[f64]| {
            if let Some((mean, low, high)) = mean_interval(x, LEVEL) {
                out.push(Interval { value: value.into(), mean, low, high, n: x.len() });
            }
        };
        push("nav_time", &times);
        push("discomfort_rate", &self.discomfort);
        for (m, costs) in &self.costs {
            let x: Vec<f64> = costs.iter().flatten().copied().collect();
            push(m.cost_column(), &x);
        }
        out
    }
}

/// The paired test of two models' cost of `measure` on the same seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairedCost {
    pub measure: String,
    pub pairs: usize,
    /// Mean of a's cost minus b's (nats; negative: a takes fewer options).
    pub mean_difference: f64,
    pub wilcoxon_p: f64,
    /// Matched-pairs rank-biserial correlation of a - b (-1: a's cost below b's on every seed).
    pub rank_biserial: f64,
}

/// Wilcoxon's signed-rank test (scipy's defaults, zeros dropped) of a's against b's per-seed
/// cost of `measure`, over the seeds where both are scored.
pub fn paired_cost(a: &Measured, b: &Measured, measure: Measure) -> Result<PairedCost, ExperimentError> {
    let of = |m: &Measured| m.costs.iter().find(|(x, _)| *x == measure).map(|(_, c)| c.clone());
    let (Some(ca), Some(cb)) = (of(a), of(b)) else {
        return Err(ExperimentError::Input(format!("{} was not measured for both", measure.name())));
    };
    let (x, y): (Vec<f64>, Vec<f64>) = ca.iter().zip(&cb).filter_map(|(a, b)| a.zip(*b)).unzip();
    let w = wilcoxon(&x, &y, ZeroMethod::Wilcox, WilcoxonMethod::Auto)
        .map_err(|e| ExperimentError::Stage(format!("{}: {e}", measure.cost_column())))?;
    let mean_difference = x.iter().zip(&y).map(|(a, b)| a - b).sum::<f64>() / x.len().max(1) as f64;
    Ok(PairedCost {
        measure: measure.cost_column().into(),
        pairs: x.len(),
        mean_difference,
        wilcoxon_p: w.p,
        rank_biserial: w.rank_biserial,
    })
}

/// One point of the trade-off curve: a weight, a setting, and its intervals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub weight: f64,
    pub visible: bool,
    pub intervals: Vec<Interval>,
}

/// `sweep.csv`: a row per weight, setting and value.
pub fn sweep_csv(points: &[Point]) -> String {
    let mut csv = String::from("weight,visible,value,mean,ci_low,ci_high,n\n");
    for p in points {
        for i in &p.intervals {
            csv +=
                &format!("{},{},{},{},{},{},{}\n", p.weight, p.visible, i.value, i.mean, i.low, i.high, i.n);
        }
    }
    csv
}

/// Writes `sweep.csv` and the curve `figures/sweep.{png,svg}` (one panel per value, a line per
/// setting, the intervals as bars) under `out`; `weight` names the x axis (beta or lambda).
pub fn write_sweep(out: &Path, weight: &str, points: &[Point]) -> Result<(), ExperimentError> {
    crate::store::write_atomic(&out.join("sweep.csv"), sweep_csv(points).as_bytes())?;
    let mut values: Vec<String> = Vec::new();
    for i in points.iter().flat_map(|p| &p.intervals) {
        if !values.contains(&i.value) {
            values.push(i.value.clone());
        }
    }
    let panels = values
        .iter()
        .map(|value| super::study::figures::Panel {
            y_desc: value.clone(),
            series: [false, true]
                .into_iter()
                .map(|visible| {
                    let name = super::study::config::setting_name(visible).to_string();
                    let mut line: Vec<(f64, f64, f64, f64)> = points
                        .iter()
                        .filter(|p| p.visible == visible)
                        .flat_map(|p| {
                            p.intervals
                                .iter()
                                .filter(|i| &i.value == value)
                                .map(|i| (p.weight, i.mean, i.low, i.high))
                        })
                        .collect();
                    line.sort_by(|a, b| a.0.total_cmp(&b.0));
                    (name, line)
                })
                .filter(|(_, line)| !line.is_empty())
                .collect(),
        })
        .collect();
    let curves = super::study::figures::Curves {
        title: format!("SARL-E: the trade-off over {weight} ({:.0} % intervals)", LEVEL * 100.0),
        x_desc: weight.to_string(),
        panels,
    };
    super::study::figures::save_curves(out, "sweep", &curves)
}
