//! The experiment's simulation work: each seed's no-robot baseline (once), then every policy
//! under every visibility setting on it, kept as records that the tables are derived from (and
//! that a shard writes for `experiment merge`).

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::super::error::ExperimentError;
use super::super::eval::{
    Baseline, BaselineMeans, EvalOutput, Job, measures_of, run_baselines, run_jobs, summarize,
};
use super::super::progress::ExperimentProgress;
use super::config::ExperimentConfig;
use super::plan::{CrowdSeeds, SeedPlan};
use crate::config::{Config, RobotPolicyKind};
use crate::empowerment::Estimator;
use crate::metrics::EpisodeSummary;
use crate::policy::LearnedModels;
use crate::sim::{EpisodeResult, Scorers};

/// One episode of the policy comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MainRecord {
    pub policy: RobotPolicyKind,
    pub visible: bool,
    pub case: usize,
    pub seed: u32,
    pub summary: EpisodeSummary,
    /// The no-robot crowd's means over this episode's window, per measure.
    pub baseline: BaselineMeans,
    pub humans: usize,
    /// E_hat per step and human, `[steps, humans]` (for the time series).
    #[serde(with = "f32_bits")]
    pub empowerment: Vec<f32>,
    /// When each human first reached its goal (ends its scored window).
    pub human_times: Vec<Option<f64>>,
}

/// One episode of the crowd-size sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrowdRecord {
    pub policy: RobotPolicyKind,
    pub visible: bool,
    pub humans: i64,
    pub case: usize,
    pub seed: u32,
    pub summary: EpisodeSummary,
    pub baseline: BaselineMeans,
}

/// The example episode (the paper's Fig. 6) of one setting: its `steps.csv` rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExampleRecord {
    pub visible: bool,
    pub steps_csv: String,
}

/// Every record of a run (or of one shard's slice of it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Records {
    pub main: Vec<MainRecord>,
    pub crowd: Vec<CrowdRecord>,
    pub examples: Vec<ExampleRecord>,
}

impl Records {
    /// Puts the records in the one order the tables use, whichever shards they came from:
    /// setting, then policy (config order), then crowd size, then case.
    pub fn sort(&mut self, config: &ExperimentConfig) {
        let setting = |v: bool| config.visible.iter().position(|&s| s == v).unwrap_or(usize::MAX);
        let policy =
            |p: RobotPolicyKind| config.policies.iter().position(|q| q.kind == p).unwrap_or(usize::MAX);
        let size = |h: i64| config.crowd_sizes.iter().position(|&n| n == h).unwrap_or(usize::MAX);
        self.main.sort_by_key(|r| (setting(r.visible), policy(r.policy), r.case));
        self.crowd.sort_by_key(|r| (setting(r.visible), policy(r.policy), size(r.humans), r.case));
        self.examples.sort_by_key(|r| setting(r.visible));
    }
}

/// What the episodes run with.
pub struct Work<'a> {
    pub config: &'a ExperimentConfig,
    pub base: &'a Config,
    pub estimator: &'a Arc<Estimator>,
    /// Whether the exact references (reach, map_exact) are computed beside the paper's estimator.
    pub exact: bool,
    pub models: &'a LearnedModels,
    pub threads: usize,
}

/// How long a part of the work took (s).
pub type PartTiming = (&'static str, f64);

impl Work<'_> {
    fn scorers(&self) -> Scorers {
        Scorers { estimator: Some(self.estimator.clone()), exact: self.exact }
    }

    /// Every (setting, policy, case) of `cases`, in the tables' order.
    fn jobs(&self, cases: &[(usize, u32)]) -> Vec<Job> {
        let mut jobs = Vec::new();
        for &visible in &self.config.visible {
            for policy in self.config.policy_kinds() {
                jobs.extend(cases.iter().map(|&(case, seed)| Job { policy, visible, case, seed }));
            }
        }
        jobs
    }

    /// Every job on `cases` under `config`, then their baselines; each result with its case's
    /// baseline.
    fn run(
        &self,
        config: &Config,
        cases: &[(usize, u32)],
        names: (&'static str, &'static str),
        progress: &dyn ExperimentProgress,
        timings: &mut Vec<PartTiming>,
    ) -> Result<Vec<(Job, EpisodeResult, Baseline)>, ExperimentError> {
        let start = Instant::now();
        let jobs = self.jobs(cases);
        progress.stage(names.1, jobs.len() as u64);
        let results =
            run_jobs(config, self.scorers(), self.models, &jobs, self.threads, &|| progress.tick())?;
        let episodes_s = start.elapsed().as_secs_f64();
        // Each seed's baseline runs as long as its longest episode (jobs cycle through the cases).
        let start = Instant::now();
        let mut longest: Vec<(usize, u32, usize)> = cases.iter().map(|&(c, s)| (c, s, 0)).collect();
        for (i, r) in results.iter().enumerate() {
            let l = &mut longest[i % cases.len()].2;
            *l = (*l).max(r.summary.steps);
        }
        progress.stage(names.0, cases.len() as u64);
        let baselines = run_baselines(config, self.scorers(), &longest, self.threads, &|| progress.tick())?;
        timings.push((names.0, start.elapsed().as_secs_f64()));
        timings.push((names.1, episodes_s));
        Ok(jobs
            .into_iter()
            .zip(results)
            .enumerate()
            .map(|(i, (job, result))| (job, result, baselines[i % cases.len()].clone()))
            .collect())
    }

    /// The policy comparison on `cases`: records, and the example episode where `cases` holds it.
    pub fn run_main(
        &self,
        cases: &[(usize, u32)],
        progress: &dyn ExperimentProgress,
        timings: &mut Vec<PartTiming>,
    ) -> Result<(Vec<MainRecord>, Vec<ExampleRecord>), ExperimentError> {
        if cases.is_empty() {
            return Ok(Default::default());
        }
        let dt = self.base.env.time_step;
        let mut main = Vec::new();
        let mut examples = Vec::new();
        for (job, result, baseline) in
            self.run(self.base, cases, ("baselines", "episodes"), progress, timings)?
        {
            if job.policy == self.config.example_policy && job.case == self.config.example_case {
                let one = EvalOutput {
                    cases: vec![(job.case, job.seed)],
                    summary: summarize(self.base, std::slice::from_ref(&result.summary)),
                    episodes: vec![result.clone()],
                    visible: job.visible,
                    time_step: dt,
                    baseline: Some(vec![baseline.clone()]),
                    measures: measures_of(&self.scorers()),
                };
                let steps_csv = one.steps_csv(self.base.env.discomfort_dist, dt);
                examples.push(ExampleRecord { visible: job.visible, steps_csv });
            }
            main.push(MainRecord {
                policy: job.policy,
                visible: job.visible,
                case: job.case,
                seed: job.seed,
                baseline: baseline.means_over(&result, dt),
                humans: result.metrics.humans,
                summary: result.summary,
                empowerment: result.metrics.empowerment,
                human_times: result.human_times,
            });
        }
        Ok((main, examples))
    }

    /// The crowd-size sweep on `sizes`' seeds.
    pub fn run_crowd(
        &self,
        sizes: &[CrowdSeeds],
        progress: &dyn ExperimentProgress,
        timings: &mut Vec<PartTiming>,
    ) -> Result<Vec<CrowdRecord>, ExperimentError> {
        let dt = self.base.env.time_step;
        let mut records = Vec::new();
        let (mut parts, mut baselines_s, mut episodes_s) = (Vec::new(), 0.0, 0.0);
        for size in sizes.iter().filter(|s| !s.cases.is_empty()) {
            let mut config = self.base.clone();
            config.scenario.humans = size.humans;
            parts.clear();
            let names = ("crowd baselines", "crowd sizes");
            for (job, result, baseline) in self.run(&config, &size.cases, names, progress, &mut parts)? {
                records.push(CrowdRecord {
                    policy: job.policy,
                    visible: job.visible,
                    humans: size.humans,
                    case: job.case,
                    seed: job.seed,
                    baseline: baseline.means_over(&result, dt),
                    summary: result.summary,
                });
            }
            baselines_s += parts[0].1;
            episodes_s += parts[1].1;
        }
        timings.extend([("crowd baselines", baselines_s), ("crowd sizes", episodes_s)]);
        Ok(records)
    }

    /// Everything `plan` holds.
    pub fn run_all(
        &self,
        plan: &SeedPlan,
        progress: &dyn ExperimentProgress,
        timings: &mut Vec<PartTiming>,
    ) -> Result<Records, ExperimentError> {
        let (main, examples) = self.run_main(&plan.main, progress, timings)?;
        let crowd = self.run_crowd(&plan.crowd, progress, timings)?;
        let mut records = Records { main, crowd, examples };
        records.sort(self.config);
        Ok(records)
    }
}

/// f32 values as their bit patterns in hex: exact through a text file (a decimal float read back
/// through f64 can round differently), and the merged tables equal a single run's bit for bit.
mod f32_bits {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(values: &[f32], s: S) -> Result<S::Ok, S::Error> {
        let mut hex = String::with_capacity(values.len() * 8);
        for v in values {
            hex += &format!("{:08x}", v.to_bits());
        }
        s.serialize_str(&hex)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        let hex = String::deserialize(d)?;
        if hex.len() % 8 != 0 || !hex.is_ascii() {
            return Err(serde::de::Error::custom("an f32 array's hex is not a whole number of values"));
        }
        (0..hex.len() / 8)
            .map(|i| {
                u32::from_str_radix(&hex[8 * i..8 * i + 8], 16)
                    .map(f32::from_bits)
                    .map_err(|_| serde::de::Error::custom("an f32 array holds a character that is not hex"))
            })
            .collect()
    }
}
