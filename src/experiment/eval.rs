//! `empowernav eval`: seeded episodes of one robot policy, CrowdNav's summary, results files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;

use super::cells::{num, opt};
use crate::config::{Config, RobotPolicyKind};
use crate::empowerment::{Estimator, Measure, Measures};
use crate::metrics::{EpisodeSummary, ExactValues, Summary, mean_over_scored};
use crate::policy::{LearnedModels, make_robot_policy};
use crate::scenario::{ScenarioError, SeedSpec, generate};
use crate::sim::{Env, EpisodeResult, Scorers};
use crate::store::StoreError;

/// Everything `eval` needs, validated.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    pub config: Config,
    pub episodes: usize,
    pub seeds: SeedSpec,
    /// Worker threads (results do not depend on it).
    pub threads: usize,
    /// Scores every human each step when present (and `measures.paper`).
    pub estimator: Option<Arc<Estimator>>,
    /// The measures reported (`--measures`); the exact ones need no estimator.
    pub measures: Measures,
    /// The learned policies' models.
    pub models: LearnedModels,
    /// Also score each seed's crowd with no robot (`eval --baseline`): the empowerment cost.
    pub baseline: bool,
    /// The model files the episodes depend on (listed in summary.json; a replay checks them).
    pub model_files: Vec<crate::store::ModelFile>,
    /// A hand-made scene (`eval --scene`) run once instead of the seeds' scenes.
    pub scene: Option<crate::scenario::Scene>,
}

impl EvalOptions {
    /// With an estimator scoring: why the scenes leave its training domain (`Some(None)`: they
    /// do not); `None` without one.
    pub fn domain_problem(&self) -> Option<Option<String>> {
        let estimator = self.estimator.as_ref().filter(|_| self.measures.has(Measure::Paper))?;
        Some(estimator.domain().leaves(&self.config, self.scene.as_ref()))
    }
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
    /// The measures the files report (the others' cells are empty).
    pub measures: Measures,
}

impl EvalOptions {
    /// What the worlds score: the estimator where the paper's measure is asked for, the exact
    /// references where one of them is.
    pub fn scorers(&self) -> Scorers {
        Scorers {
            estimator: self.estimator.clone().filter(|_| self.measures.has(Measure::Paper)),
            exact: self.measures.exact(),
        }
    }
}

/// The measures a set of scorers yields.
pub fn measures_of(scorers: &Scorers) -> Measures {
    use crate::empowerment::measures::Source;
    Measure::reported_all().fold(Measures::NONE, |set, m| {
        let on = match m.info().source {
            Source::PaperEstimator => scorers.estimator.is_some(),
            Source::StochasticEstimator => false,
            Source::Exact(_) => scorers.exact,
        };
        set.with(m, on)
    })
}

/// The no-robot crowd's episode means over a policy episode's window, per measure (none where not
/// computed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct BaselineMeans {
    pub empowerment: Option<f64>,
    #[serde(default)]
    pub reach: Option<f64>,
    #[serde(default)]
    pub map_exact: Option<f64>,
}

impl BaselineMeans {
    /// The baseline's mean of a reported measure.
    pub fn of(&self, m: Measure) -> Option<f64> {
        match m {
            Measure::Paper => self.empowerment,
            Measure::Reach => self.reach,
            Measure::MapExact => self.map_exact,
            Measure::Stochastic => None,
        }
    }

    /// The means of the measures in `m` alone.
    pub fn only(self, m: Measures) -> Self {
        Self {
            empowerment: self.empowerment.filter(|_| m.has(Measure::Paper)),
            reach: self.reach.filter(|_| m.has(Measure::Reach)),
            map_exact: self.map_exact.filter(|_| m.has(Measure::MapExact)),
        }
    }
}

/// One seed's crowd in the no-robot world ([`Env::without_robot`]): E_hat of every human at every
/// step to the time limit, `[steps, humans]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Baseline {
    pub empowerment: Vec<f32>,
    /// The exact references per step and human, when computed.
    pub exact: Vec<ExactValues>,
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

    /// Every measure's baseline mean over `policy`'s window (the same rule as [`Self::mean_over`]).
    pub fn means_over(&self, policy: &EpisodeResult, time_step: f64) -> BaselineMeans {
        let humans = policy.metrics.humans;
        let exact = |value: fn(&ExactValues) -> f64| {
            if humans != self.humans || humans == 0 {
                return None;
            }
            let steps = (policy.metrics.exact.len() / humans).min(self.exact.len() / humans);
            mean_over_scored(&self.exact[..steps * humans], humans, &policy.human_times, time_step, value)
        };
        BaselineMeans {
            empowerment: self.mean_over(policy, time_step),
            reach: exact(|v| v.reach),
            map_exact: exact(|v| v.map_exact),
        }
    }

    /// The exact references of `human` at `step` in the no-robot world.
    pub fn exact_at(&self, step: usize, human: usize) -> Option<ExactValues> {
        self.exact.get(step * self.humans + human).copied()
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
    scorers: impl Into<Scorers>,
    cases: &[(usize, u32, usize)],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Baseline>, EvalError> {
    run_baselines_of(config, Scenes::Seeds, scorers.into(), cases, threads, progress)
}

/// [`run_baselines`] with the scenes from `scenes`.
pub fn run_baselines_of(
    config: &Config,
    scenes: Scenes,
    scorers: Scorers,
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
                || Env::without_robot(config.clone(), scorers.clone()),
                |runner, &(case, seed, steps)| {
                    let scene = scenes.scene(&spec, case, seed)?;
                    let result = runner.run_without_robot(&scene, steps);
                    progress();
                    let m = result.metrics;
                    Ok(Baseline { empowerment: m.empowerment, exact: m.exact, humans: m.humans })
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
    /// The robot's policy could not act (an ONNX graph's NaN action): a failure of the run.
    #[error("policy {policy}, case {case} (seed {seed}), step {step}: {why}")]
    Policy { policy: String, case: usize, seed: u32, step: usize, why: String },
    /// The policy's model is not loaded (callers load it first; this names the slip).
    #[error("policy {policy} is unavailable: {why}")]
    Unavailable { policy: String, why: String },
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
    let scorers = options.scorers();
    let episodes =
        run_jobs_of(c, scenes, scorers.clone(), &options.models, &jobs, options.threads, progress)?;
    let summaries: Vec<EpisodeSummary> = episodes.iter().map(|e| e.summary.clone()).collect();
    let summary = summarize(c, &summaries);
    let measures = options.measures.and(measures_of(&scorers));
    let mut output = EvalOutput {
        cases,
        episodes,
        summary,
        visible,
        time_step: c.env.time_step,
        baseline: None,
        measures,
    };
    if options.baseline && (scorers.estimator.is_some() || scorers.exact) {
        let cases: Vec<(usize, u32, usize)> =
            output.cases.iter().zip(&output.episodes).map(|(&(c, s), e)| (c, s, e.summary.steps)).collect();
        output.baseline = Some(run_baselines_of(c, scenes, scorers, &cases, options.threads, progress)?);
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
    scorers: impl Into<Scorers>,
    models: &LearnedModels,
    jobs: &[Job],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeResult>, EvalError> {
    run_jobs_of(config, Scenes::Seeds, scorers.into(), models, jobs, threads, progress)
}

/// [`run_jobs`] with the scenes from `scenes`.
pub fn run_jobs_of(
    config: &Config,
    scenes: Scenes,
    scorers: Scorers,
    models: &LearnedModels,
    jobs: &[Job],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeResult>, EvalError> {
    let spec = config.scenario_spec();
    let pool = worker_pool(threads)?;
    // Collect every result before looking for errors, so the error reported (the first job's)
    // does not depend on the thread count.
    let episodes: Vec<Result<EpisodeResult, EvalError>> = pool.install(|| {
        jobs.par_iter()
            .map_init(
                || Env::with_estimator(config.clone(), scorers.clone()),
                |runner, job| {
                    let scene = scenes.scene(&spec, job.case, job.seed)?;
                    let policy = make_robot_policy(job.policy, config, models)
                        .map_err(|why| EvalError::Unavailable { policy: job.policy.name().into(), why })?;
                    let result = runner.run(&scene, policy, job.visible);
                    if let Some(f) = runner.policy_failure() {
                        return Err(EvalError::Policy {
                            policy: job.policy.name().into(),
                            case: job.case,
                            seed: job.seed,
                            step: f.step,
                            why: f.why.clone(),
                        });
                    }
                    progress();
                    Ok(result)
                },
            )
            .collect()
    });
    episodes.into_iter().collect::<Result<Vec<_>, _>>()
}

/// Runs the given (case, seed) pairs with `config`'s policy and visibility.
pub fn run_cases(
    config: &Config,
    scorers: impl Into<Scorers>,
    models: &LearnedModels,
    cases: Vec<(usize, u32)>,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<EvalOutput, EvalError> {
    let (policy, visible) = (config.robot.policy, config.robot.visible);
    let jobs: Vec<Job> = cases.iter().map(|&(case, seed)| Job { policy, visible, case, seed }).collect();
    let scorers = scorers.into();
    let measures = measures_of(&scorers);
    let episodes = run_jobs(config, scorers, models, &jobs, threads, progress)?;
    let summaries: Vec<EpisodeSummary> = episodes.iter().map(|e| e.summary.clone()).collect();
    let summary = summarize(config, &summaries);
    let time_step = config.env.time_step;
    Ok(EvalOutput { cases, episodes, summary, visible, time_step, baseline: None, measures })
}

/// CrowdNav's summary of some episodes run under `config`.
pub fn summarize(config: &Config, episodes: &[EpisodeSummary]) -> Summary {
    let thresholds = crate::sim::SimConfig::new(config.clone()).thresholds;
    Summary::from_episodes(episodes, &thresholds)
}

/// The columns of `episodes.csv`.
pub const EPISODE_COLUMNS: &str = "case,seed,outcome,time,steps,total_reward,danger_steps,danger_frequency,\
min_separation_in_danger,path_length,mean_jerk,min_gap,discomfort_rate,intimate_share,personal_share,\
mean_empowerment,visible,baseline_mean_empowerment,empowerment_cost,mean_reach,mean_map_exact,\
baseline_mean_reach,reach_cost,baseline_mean_map_exact,map_exact_cost";

/// One line of `episodes.csv` (see [`EPISODE_COLUMNS`]), newline included; `baseline` holds the
/// no-robot crowd's means over the same window, where run.
pub fn episode_row(
    case: usize,
    seed: u32,
    s: &EpisodeSummary,
    visible: bool,
    baseline: &BaselineMeans,
) -> String {
    // Positive: the robot took options away from the humans.
    let cost = |b: Option<f64>, m: Option<f64>| b.zip(m).map(|(b, m)| b - m);
    format!(
        "{case},{seed},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{visible},{},{},{},{},{},{},{},{}\n",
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
        opt(baseline.empowerment),
        opt(cost(baseline.empowerment, s.mean_empowerment)),
        opt(s.mean_reach),
        opt(s.mean_map_exact),
        opt(baseline.reach),
        opt(cost(baseline.reach, s.mean_reach)),
        opt(baseline.map_exact),
        opt(cost(baseline.map_exact, s.mean_map_exact)),
    )
}

impl EvalOutput {
    /// `episodes.csv`: a row per episode.
    pub fn episodes_csv(&self) -> String {
        let mut csv = String::from(EPISODE_COLUMNS);
        csv.push('\n');
        let dt = self.time_step;
        for (i, (&(case, seed), e)) in self.cases.iter().zip(&self.episodes).enumerate() {
            let baseline = self.baseline.as_ref().map(|b| b[i].means_over(e, dt)).unwrap_or_default();
            csv += &episode_row(
                case,
                seed,
                &self.only_measured(&e.summary),
                self.visible,
                &baseline.only(self.measures),
            );
        }
        csv
    }

    /// `steps.csv`: per episode, step and human (step k starts at time k * dt): the empowerment of
    /// the state at that time (empty when not scored), discomfort over the step (0/1: the gap
    /// below `discomfort_dist`), the gap itself, the same human's empowerment at the same step in
    /// the no-robot world (empty without `--baseline`), then the exact references (reach,
    /// options_free, map_exact) and their no-robot values, each empty where not computed.
    pub fn steps_csv(&self, discomfort_dist: f64, time_step: f64) -> String {
        let mut csv = String::from(
            "case,step,time,human,empowerment,discomfort,gap,baseline_empowerment,reach,options_free,map_exact,\
             baseline_reach,baseline_options_free,baseline_map_exact\n",
        );
        let m = self.measures;
        let exact = |v: Option<ExactValues>| match v {
            Some(v) => format!(
                "{},{},{}",
                if m.has(Measure::Reach) { v.reach.to_string() } else { String::new() },
                if m.exact() { v.options_free.to_string() } else { String::new() },
                if m.has(Measure::MapExact) { v.map_exact.to_string() } else { String::new() },
            ),
            None => ",,".into(),
        };
        for (i, (&(case, _), e)) in self.cases.iter().zip(&self.episodes).enumerate() {
            let baseline = self.baseline.as_ref().map(|b| &b[i]);
            let humans = e.metrics.humans;
            if humans == 0 {
                continue;
            }
            for (step, gaps) in e.metrics.gaps.chunks(humans).enumerate() {
                let time = step as f64 * time_step;
                for (human, gap) in gaps.iter().enumerate() {
                    let at = step * humans + human;
                    let discomfort = u8::from(*gap < discomfort_dist);
                    let empowerment =
                        e.metrics.empowerment.get(at).map(|v| v.to_string()).unwrap_or_default();
                    let base =
                        baseline.and_then(|b| b.at(step, human)).map(|v| v.to_string()).unwrap_or_default();
                    let ours = exact(e.metrics.exact.get(at).copied());
                    let theirs = exact(baseline.and_then(|b| b.exact_at(step, human)));
                    writeln!(
                        csv,
                        "{case},{step},{time},{human},{empowerment},{discomfort},{gap},{base},{ours},{theirs}"
                    )
                    .expect("writing to a String cannot fail");
                }
            }
        }
        csv
    }

    /// The summary with the means of measures not asked for left out.
    fn only_measured(&self, s: &EpisodeSummary) -> EpisodeSummary {
        let mut s = s.clone();
        s.mean_reach = s.mean_reach.filter(|_| self.measures.has(Measure::Reach));
        s.mean_map_exact = s.mean_map_exact.filter(|_| self.measures.has(Measure::MapExact));
        s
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
            /// Whether the scenes lie where the estimator was trained (with an estimator).
            #[serde(skip_serializing_if = "Option::is_none")]
            estimator_domain: Option<crate::empowerment::domain::DomainReport>,
        }
        let file = SummaryFile {
            policy: options.config.robot.policy.name(),
            seeds: options.seeds.label(),
            summary: &self.summary,
            crowdnav_lines: self.summary.crowdnav_lines(),
            config: &options.config,
            models: &options.model_files,
            scene: options.scene.as_ref(),
            estimator_domain: options.domain_problem().map(crate::empowerment::domain::DomainReport::of),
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
