//! `empowernav eval`: seeded episodes of one robot policy, CrowdNav's summary, results files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;

use super::output::{num, opt};
use crate::config::Config;
use crate::empowerment::Estimator;
use crate::metrics::{EpisodeSummary, Summary};
use crate::policy::{LearnedModels, make_robot_policy};
use crate::scenario::{ScenarioError, SeedSpec, generate};
use crate::sim::{Env, EpisodeResult};
use crate::store::StoreError;

/// Everything `eval` needs, validated.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    pub config: Config,
    pub episodes: usize,
    pub seeds: SeedSpec,
    /// Worker threads (results do not depend on it).
    pub threads: usize,
    /// Scores every human each step when present.
    pub estimator: Option<Arc<Estimator>>,
    /// The learned policies' models.
    pub models: LearnedModels,
}

/// The episodes and their summary.
#[derive(Clone, Debug)]
pub struct EvalOutput {
    pub cases: Vec<(usize, u32)>,
    pub episodes: Vec<EpisodeResult>,
    pub summary: Summary,
}

/// Most worker threads a run may ask for.
pub const MAX_THREADS: usize = 1024;

/// Why a batch of episodes did not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("cannot start {threads} worker threads ({message}); ask for fewer")]
    Threads { threads: usize, message: String },
}

/// Runs the episodes in parallel; `progress` is called once per finished episode.
pub fn run_eval(options: &EvalOptions, progress: &(dyn Fn() + Sync)) -> Result<EvalOutput, EvalError> {
    let cases: Vec<(usize, u32)> = (0..options.episodes).map(|i| (i, options.seeds.seed(i))).collect();
    run_cases(&options.config, options.estimator.clone(), &options.models, cases, options.threads, progress)
}

/// Runs the given (case, seed) pairs, `threads` worlds in parallel; results come in case order
/// whatever the thread count.
pub fn run_cases(
    config: &Config,
    estimator: Option<Arc<Estimator>>,
    models: &LearnedModels,
    cases: Vec<(usize, u32)>,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<EvalOutput, EvalError> {
    let spec = config.scenario_spec();
    let threads = threads.clamp(1, MAX_THREADS);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EvalError::Threads { threads, message: e.to_string() })?;
    // Collect every result before looking for errors, so the error reported (the first case's)
    // does not depend on the thread count.
    let episodes: Vec<Result<EpisodeResult, ScenarioError>> = pool.install(|| {
        cases
            .par_iter()
            .map_init(
                || Env::with_estimator(config.clone(), estimator.clone()),
                |runner, &(case, seed)| {
                    let scene = generate(&spec, seed).map_err(|e| e.in_case(case))?;
                    let policy = make_robot_policy(config.robot.policy, config, models);
                    let result = runner.run(&scene, policy, config.robot.visible);
                    progress();
                    Ok(result)
                },
            )
            .collect()
    });
    let episodes = episodes.into_iter().collect::<Result<Vec<_>, _>>()?;
    let thresholds = crate::sim::SimConfig::new(config.clone()).thresholds;
    let summaries: Vec<EpisodeSummary> = episodes.iter().map(|e| e.summary.clone()).collect();
    let summary = Summary::from_episodes(&summaries, &thresholds);
    Ok(EvalOutput { cases, episodes, summary })
}

/// The columns of `episodes.csv`.
pub const EPISODE_COLUMNS: &str = "case,seed,outcome,time,steps,total_reward,danger_steps,danger_frequency,\
min_separation_in_danger,path_length,mean_jerk,min_gap,discomfort_rate,intimate_share,personal_share,\
mean_empowerment";

impl EvalOutput {
    /// `episodes.csv`: a row per episode.
    pub fn episodes_csv(&self) -> String {
        let mut csv = String::from(EPISODE_COLUMNS);
        csv.push('\n');
        for (&(case, seed), e) in self.cases.iter().zip(&self.episodes) {
            let s = &e.summary;
            writeln!(
                csv,
                "{case},{seed},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.outcome.name(),
                num(s.time),
                s.steps,
                num(s.total_reward),
                s.danger_steps,
                num(s.danger_frequency),
                opt(s.min_separation_in_danger),
                num(s.path_length),
                num(s.mean_jerk),
                num(s.min_gap),
                num(s.discomfort_rate),
                num(s.intimate_share),
                num(s.personal_share),
                opt(s.mean_empowerment)
            )
            .expect("writing to a String cannot fail");
        }
        csv
    }

    /// `steps.csv`: per episode, step and human (step k starts at time k * dt): the empowerment of
    /// the state at that time (empty when not scored), discomfort over the step (0/1: the gap
    /// below `discomfort_dist`) and the gap itself.
    pub fn steps_csv(&self, discomfort_dist: f64, time_step: f64) -> String {
        let mut csv = String::from("case,step,time,human,empowerment,discomfort,gap\n");
        for (&(case, _), e) in self.cases.iter().zip(&self.episodes) {
            let humans = e.metrics.humans;
            if humans == 0 {
                continue;
            }
            for (step, gaps) in e.metrics.gaps.chunks(humans).enumerate() {
                let time = step as f64 * time_step;
                for (human, gap) in gaps.iter().enumerate() {
                    let discomfort = u8::from(*gap < discomfort_dist);
                    let empowerment = e
                        .metrics
                        .empowerment
                        .get(step * humans + human)
                        .map(|v| v.to_string())
                        .unwrap_or_default();
                    writeln!(csv, "{case},{step},{time},{human},{empowerment},{discomfort},{gap}")
                        .expect("writing to a String cannot fail");
                }
            }
        }
        csv
    }

    /// `summary.json`: CrowdNav's numbers plus ours, with what produced them.
    pub fn summary_json(&self, options: &EvalOptions) -> String {
        #[derive(Serialize)]
        struct SummaryFile<'a> {
            policy: &'static str,
            seeds: String,
            #[serde(flatten)]
            summary: &'a Summary,
            crowdnav_lines: String,
            config: &'a Config,
        }
        let file = SummaryFile {
            policy: options.config.robot.policy.name(),
            seeds: options.seeds.label(),
            summary: &self.summary,
            crowdnav_lines: self.summary.crowdnav_lines(),
            config: &options.config,
        };
        serde_json::to_string_pretty(&file).expect("the summary should serialize") + "\n"
    }

    /// Writes `episodes.csv`, `steps.csv` and `summary.json` into `dir` as one set
    /// ([`crate::store::write_set`]: each atomically, then `SHA256SUMS` over the three).
    pub fn write(&self, dir: &Path, options: &EvalOptions) -> Result<Vec<PathBuf>, StoreError> {
        let env = &options.config.env;
        let (episodes, steps) = (self.episodes_csv(), self.steps_csv(env.discomfort_dist, env.time_step));
        let summary = self.summary_json(options);
        crate::store::write_set(
            dir,
            &[
                ("episodes.csv", episodes.as_bytes()),
                ("steps.csv", steps.as_bytes()),
                ("summary.json", summary.as_bytes()),
            ],
        )
    }
}
