//! `empowernav eval`: seeded episodes of one robot policy, CrowdNav's summary, results files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;

use super::output::{num, opt};
use crate::config::{Config, RobotPolicyKind};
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
    /// Also score each seed's crowd with no robot (`eval --baseline`): the empowerment cost.
    pub baseline: bool,
    /// The model files the episodes depend on (listed in summary.json; a replay checks them).
    pub model_files: Vec<crate::store::ModelFile>,
    /// A hand-made scene (`eval --scene`) run once instead of the seeds' scenes.
    pub scene: Option<crate::scenario::Scene>,
}

/// Where the episodes' scenes come from.
#[derive(Clone, Copy)]
pub enum Scenes<'a> {
    /// Drawn from each case's seed, as CrowdNav does.
    Seeds,
    /// One given scene for every case.
    Fixed(&'a crate::scenario::Scene),
}

impl Scenes<'_> {
    fn scene(
        &self,
        spec: &crate::scenario::ScenarioSpec,
        case: usize,
        seed: u32,
    ) -> Result<crate::scenario::Scene, ScenarioError> {
        match self {
            Self::Seeds => generate(spec, seed).map_err(|e| e.in_case(case)),
            Self::Fixed(scene) => Ok((*scene).clone()),
        }
    }
}

/// The episodes and their summary.
#[derive(Clone, Debug)]
pub struct EvalOutput {
    pub cases: Vec<(usize, u32)>,
    pub episodes: Vec<EpisodeResult>,
    pub summary: Summary,
    /// Whether the robot was visible to the humans.
    pub visible: bool,
    /// The step length the episodes ran with (s).
    pub time_step: f64,
    /// Per case, when asked for: the same crowd with no robot.
    pub baseline: Option<Vec<Baseline>>,
}

/// One seed's crowd in the no-robot world ([`Env::without_robot`]): E_hat of every human at every
/// step to the time limit, `[steps, humans]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Baseline {
    pub empowerment: Vec<f32>,
    pub humans: usize,
}

impl Baseline {
    /// Mean Empowerment of this crowd over exactly the (human, step) pairs that `policy`'s
    /// episode scores (the paper's rule, the policy episode's window).
    pub fn mean_over(&self, policy: &EpisodeResult, time_step: f64) -> Option<f64> {
        let humans = policy.metrics.humans;
        if humans != self.humans || humans == 0 {
            return None;
        }
        let steps = (policy.metrics.empowerment.len() / humans).min(self.empowerment.len() / humans);
        crate::metrics::mean_empowerment(
            &self.empowerment[..steps * humans],
            humans,
            &policy.human_times,
            time_step,
        )
    }

    /// E_hat of `human` at `step` in the no-robot world.
    pub fn at(&self, step: usize, human: usize) -> Option<f32> {
        self.empowerment.get(step * self.humans + human).copied()
    }
}

/// The no-robot baseline of each (case, seed, steps): the policy does not matter, so one run per
/// seed, as long as the longest episode it is compared with (`steps`).
pub fn run_baselines(
    config: &Config,
    estimator: Arc<Estimator>,
    cases: &[(usize, u32, usize)],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Baseline>, EvalError> {
    run_baselines_of(config, Scenes::Seeds, estimator, cases, threads, progress)
}

/// [`run_baselines`] with the scenes from `scenes`.
pub fn run_baselines_of(
    config: &Config,
    scenes: Scenes,
    estimator: Arc<Estimator>,
    cases: &[(usize, u32, usize)],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Baseline>, EvalError> {
    let spec = config.scenario_spec();
    let pool = worker_pool(threads)?;
    let baselines: Vec<Result<Baseline, ScenarioError>> = pool.install(|| {
        cases
            .par_iter()
            .map_init(
                || Env::without_robot(config.clone(), Some(estimator.clone())),
                |runner, &(case, seed, steps)| {
                    let scene = scenes.scene(&spec, case, seed)?;
                    let result = runner.run_without_robot(&scene, steps);
                    progress();
                    Ok(Baseline { empowerment: result.metrics.empowerment, humans: result.metrics.humans })
                },
            )
            .collect()
    });
    baselines.into_iter().collect::<Result<Vec<_>, _>>().map_err(EvalError::from)
}

/// A pool of `threads` workers (clamped to 1..=MAX_THREADS); failing to start them is an error.
fn worker_pool(threads: usize) -> Result<rayon::ThreadPool, EvalError> {
    let threads = threads.clamp(1, MAX_THREADS);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EvalError::Threads { threads, message: e.to_string() })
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
    let (scenes, cases): (Scenes, Vec<(usize, u32)>) = match &options.scene {
        Some(scene) => (Scenes::Fixed(scene), vec![(0, scene.seed)]),
        None => (Scenes::Seeds, (0..options.episodes).map(|i| (i, options.seeds.seed(i))).collect()),
    };
    let c = &options.config;
    let (policy, visible) = (c.robot.policy, c.robot.visible);
    let jobs: Vec<Job> = cases.iter().map(|&(case, seed)| Job { policy, visible, case, seed }).collect();
    let episodes =
        run_jobs_of(c, scenes, options.estimator.clone(), &options.models, &jobs, options.threads, progress)?;
    let summaries: Vec<EpisodeSummary> = episodes.iter().map(|e| e.summary.clone()).collect();
    let summary = summarize(c, &summaries);
    let mut output =
        EvalOutput { cases, episodes, summary, visible, time_step: c.env.time_step, baseline: None };
    if let (true, Some(estimator)) = (options.baseline, options.estimator.clone()) {
        let cases: Vec<(usize, u32, usize)> =
            output.cases.iter().zip(&output.episodes).map(|(&(c, s), e)| (c, s, e.summary.steps)).collect();
        output.baseline = Some(run_baselines_of(c, scenes, estimator, &cases, options.threads, progress)?);
    }
    Ok(output)
}

/// One episode to run: a policy, whether humans see the robot, and the (case, seed) of its scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Job {
    pub policy: RobotPolicyKind,
    pub visible: bool,
    pub case: usize,
    pub seed: u32,
}

/// Runs `jobs`, `threads` worlds in parallel (each `config` but for the job's policy and
/// visibility); results come in job order whatever the thread count.
pub fn run_jobs(
    config: &Config,
    estimator: Option<Arc<Estimator>>,
    models: &LearnedModels,
    jobs: &[Job],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeResult>, EvalError> {
    run_jobs_of(config, Scenes::Seeds, estimator, models, jobs, threads, progress)
}

/// [`run_jobs`] with the scenes from `scenes`.
pub fn run_jobs_of(
    config: &Config,
    scenes: Scenes,
    estimator: Option<Arc<Estimator>>,
    models: &LearnedModels,
    jobs: &[Job],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeResult>, EvalError> {
    let spec = config.scenario_spec();
    let pool = worker_pool(threads)?;
    // Collect every result before looking for errors, so the error reported (the first job's)
    // does not depend on the thread count.
    let episodes: Vec<Result<EpisodeResult, ScenarioError>> = pool.install(|| {
        jobs.par_iter()
            .map_init(
                || Env::with_estimator(config.clone(), estimator.clone()),
                |runner, job| {
                    let scene = scenes.scene(&spec, job.case, job.seed)?;
                    let policy = make_robot_policy(job.policy, config, models);
                    let result = runner.run(&scene, policy, job.visible);
                    progress();
                    Ok(result)
                },
            )
            .collect()
    });
    Ok(episodes.into_iter().collect::<Result<Vec<_>, _>>()?)
}

/// Runs the given (case, seed) pairs with `config`'s policy and visibility.
pub fn run_cases(
    config: &Config,
    estimator: Option<Arc<Estimator>>,
    models: &LearnedModels,
    cases: Vec<(usize, u32)>,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<EvalOutput, EvalError> {
    let (policy, visible) = (config.robot.policy, config.robot.visible);
    let jobs: Vec<Job> = cases.iter().map(|&(case, seed)| Job { policy, visible, case, seed }).collect();
    let episodes = run_jobs(config, estimator, models, &jobs, threads, progress)?;
    let summaries: Vec<EpisodeSummary> = episodes.iter().map(|e| e.summary.clone()).collect();
    let summary = summarize(config, &summaries);
    Ok(EvalOutput { cases, episodes, summary, visible, time_step: config.env.time_step, baseline: None })
}

/// CrowdNav's summary of some episodes run under `config`.
pub fn summarize(config: &Config, episodes: &[EpisodeSummary]) -> Summary {
    let thresholds = crate::sim::SimConfig::new(config.clone()).thresholds;
    Summary::from_episodes(episodes, &thresholds)
}

/// The columns of `episodes.csv`.
pub const EPISODE_COLUMNS: &str = "case,seed,outcome,time,steps,total_reward,danger_steps,danger_frequency,\
min_separation_in_danger,path_length,mean_jerk,min_gap,discomfort_rate,intimate_share,personal_share,\
mean_empowerment,visible,baseline_mean_empowerment,empowerment_cost";

/// One line of `episodes.csv` (see [`EPISODE_COLUMNS`]), newline included; `baseline` is the
/// no-robot crowd's Mean Empowerment over the same window, when run.
pub fn episode_row(
    case: usize,
    seed: u32,
    s: &EpisodeSummary,
    visible: bool,
    baseline: Option<f64>,
) -> String {
    // Positive: the robot took options away from the humans.
    let cost = baseline.zip(s.mean_empowerment).map(|(b, m)| b - m);
    format!(
        "{case},{seed},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{visible},{},{}\n",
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
        opt(s.mean_empowerment),
        opt(baseline),
        opt(cost)
    )
}

impl EvalOutput {
    /// `episodes.csv`: a row per episode.
    pub fn episodes_csv(&self) -> String {
        let mut csv = String::from(EPISODE_COLUMNS);
        csv.push('\n');
        let dt = self.time_step;
        for (i, (&(case, seed), e)) in self.cases.iter().zip(&self.episodes).enumerate() {
            let baseline = self.baseline.as_ref().and_then(|b| b[i].mean_over(e, dt));
            csv += &episode_row(case, seed, &e.summary, self.visible, baseline);
        }
        csv
    }

    /// `steps.csv`: per episode, step and human (step k starts at time k * dt): the empowerment of
    /// the state at that time (empty when not scored), discomfort over the step (0/1: the gap
    /// below `discomfort_dist`), the gap itself, and the same human's empowerment at the same step
    /// in the no-robot world (empty without `--baseline`).
    pub fn steps_csv(&self, discomfort_dist: f64, time_step: f64) -> String {
        let mut csv = String::from("case,step,time,human,empowerment,discomfort,gap,baseline_empowerment\n");
        for (i, (&(case, _), e)) in self.cases.iter().zip(&self.episodes).enumerate() {
            let baseline = self.baseline.as_ref().map(|b| &b[i]);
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
                    let base =
                        baseline.and_then(|b| b.at(step, human)).map(|v| v.to_string()).unwrap_or_default();
                    writeln!(csv, "{case},{step},{time},{human},{empowerment},{discomfort},{gap},{base}")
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
            models: &'a [crate::store::ModelFile],
            /// The hand-made scene the episode ran (`eval --scene`), for a replay.
            #[serde(skip_serializing_if = "Option::is_none")]
            scene: Option<&'a crate::scenario::Scene>,
        }
        let file = SummaryFile {
            policy: options.config.robot.policy.name(),
            seeds: options.seeds.label(),
            summary: &self.summary,
            crowdnav_lines: self.summary.crowdnav_lines(),
            config: &options.config,
            models: &options.model_files,
            scene: options.scene.as_ref(),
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
