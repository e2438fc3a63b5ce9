//! `empowernav experiment`: the paper's Sections V and VI in one run, as stages that talk through
//! files in the output folder (so `--resume` can skip finished ones and a stage can be rerun alone):
//!
//! 1. `episodes`: every policy on the same seeds, scored -> episodes.csv, success.csv,
//!    empowerment_time.csv, example_episode.csv
//! 2. `crowd_sizes`: every policy at each crowd size -> crowd_sizes.csv
//! 3. `statistics`: Shapiro-Wilk, Kruskal-Wallis, Dunn on episodes.csv -> statistics.json, dunn_*.csv
//! 4. `figures`: figures/*.png and *.svg from those files
//! 5. `report`: report.md
//!
//! Every file is written atomically; every number depends only on the config and the models, so
//! a rerun writes the same bytes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::eval::{EPISODE_COLUMNS, EvalOutput, run_cases};
use super::paper::paper_success;
use super::stage_files::{ExperimentError, ExperimentProgress, io, write};
use super::study_config::ExperimentConfig;
use crate::config::{Config, ConfigError, RobotPolicyKind};
use crate::empowerment::Estimator;
use crate::policy::LearnedModels;
use crate::scenario::SeedSpec;
use crate::scenario::generate;
use crate::stats::report::{GroupedData, StatsReport};
use crate::store::write_atomic;

/// The stages, in order.
pub const STAGES: [&str; 5] = ["episodes", "crowd_sizes", "statistics", "figures", "report"];

/// How long each stage took (or that it was skipped by `--resume`).
#[derive(Clone, Debug)]
pub struct StageTiming {
    pub name: &'static str,
    pub seconds: f64,
    pub skipped: bool,
}

/// What `stages.json` keeps: which stages are done for which inputs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct StagesFile {
    fingerprint: String,
    done: Vec<String>,
}

/// FNV-1a over everything the results depend on.
struct Fingerprint(u64);

impl Fingerprint {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn add(&mut self, bytes: &[u8]) {
        for &b in bytes.iter().chain(&(bytes.len() as u64).to_le_bytes()) {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// The loaded inputs of a run.
struct Inputs {
    config: ExperimentConfig,
    seeds: SeedSpec,
    base: Config,
    estimator: Arc<Estimator>,
    models: LearnedModels,
    threads: usize,
    /// The model files, for the report.
    model_files: Vec<PathBuf>,
    fingerprint: String,
}

fn load_inputs(config: &ExperimentConfig) -> Result<Inputs, ExperimentError> {
    let seeds = config.validate()?;
    let base = config.base_config()?;
    let m = &config.models;
    let estimator = Estimator::load(&m.empowerment).map_err(|e| {
        ExperimentError::Model(format!("models.empowerment = {}: {e}", m.empowerment.display()))
    })?;
    let models = LearnedModels::load_for(&config.policies, &m.sarl, &m.sac).map_err(|e| {
        ExperimentError::Model(format!("{e} (set models.sarl / models.sac in the experiment config)"))
    })?;
    use crate::store::CONFIG_FILE;
    let mut model_files =
        vec![m.empowerment.join(crate::empowerment::training::WEIGHTS_FILE), m.empowerment.join(CONFIG_FILE)];
    if config.policies.contains(&RobotPolicyKind::Sarl) {
        model_files.extend([m.sarl.join(crate::policy::sarl::WEIGHTS_FILE), m.sarl.join(CONFIG_FILE)]);
    }
    if config.policies.contains(&RobotPolicyKind::Sac) {
        model_files.extend([m.sac.join(crate::policy::sac::WEIGHTS_FILE), m.sac.join(CONFIG_FILE)]);
    }
    let mut fp = Fingerprint::new();
    fp.add(env!("CARGO_PKG_VERSION").as_bytes());
    fp.add(toml::to_string(config).expect("config serializes").as_bytes());
    fp.add(toml::to_string(&base).expect("config serializes").as_bytes());
    for f in &model_files {
        fp.add(&std::fs::read(f).map_err(io(f))?);
    }
    let threads = match config.threads {
        0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        n => n,
    };
    Ok(Inputs {
        config: config.clone(),
        seeds,
        base,
        estimator: Arc::new(estimator),
        models,
        threads,
        model_files,
        fingerprint: format!("{:016x}", fp.0),
    })
}

/// Runs the experiment into `out`. With `resume`, stages recorded as done for the same inputs
/// (and whose files are there) are skipped. `command` is quoted in the report.
pub fn run_experiment(
    config: &ExperimentConfig,
    config_path: Option<&Path>,
    out: &Path,
    resume: bool,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    let inputs = load_inputs(config)?;
    std::fs::create_dir_all(out.join("figures")).map_err(io(out))?;
    let stages_path = out.join("stages.json");
    let mut stages = StagesFile { fingerprint: inputs.fingerprint.clone(), done: Vec::new() };
    if resume
        && let Some(previous) = std::fs::read_to_string(&stages_path)
            .ok()
            .and_then(|s| serde_json::from_str::<StagesFile>(&s).ok())
            .filter(|s| s.fingerprint == inputs.fingerprint)
    {
        stages.done = previous.done;
    }
    let mut timings = Vec::new();
    for name in STAGES {
        let files = stage_files(name, &inputs.config);
        if stages.done.iter().any(|d| d == name) && files.iter().all(|f| out.join(f).is_file()) {
            timings.push(StageTiming { name, seconds: 0.0, skipped: true });
            continue;
        }
        stages.done.retain(|d| d != name);
        let start = Instant::now();
        match name {
            "episodes" => episodes_stage(&inputs, out, progress)?,
            "crowd_sizes" => crowd_sizes_stage(&inputs, out, progress)?,
            "statistics" => statistics_stage(out, progress)?,
            "figures" => super::figures::draw_all(&inputs.config, out, progress)?,
            "report" => {
                progress.stage("report", 1);
                let text =
                    super::study_report::report(&inputs.config, config_path, &inputs.model_files, out)?;
                let path = out.join("report.md");
                write_atomic(&path, text.as_bytes())?;
                progress.tick();
            }
            _ => unreachable!("STAGES lists the stages"),
        }
        timings.push(StageTiming { name, seconds: start.elapsed().as_secs_f64(), skipped: false });
        stages.done.push(name.to_string());
        let text = serde_json::to_string_pretty(&stages).expect("stages serialize") + "\n";
        write_atomic(&stages_path, text.as_bytes())?;
    }
    Ok(timings)
}

/// The files a stage writes (relative to the output folder).
pub fn stage_files(stage: &str, config: &ExperimentConfig) -> Vec<String> {
    let list: &[&str] = match stage {
        "episodes" => &["episodes.csv", "success.csv", "empowerment_time.csv", "example_episode.csv"],
        "crowd_sizes" => &["crowd_sizes.csv"],
        "statistics" => &["statistics.json", "dunn_bonferroni.csv", "dunn_holm.csv", "dunn_none.csv"],
        "figures" => {
            return super::figures::FIGURES
                .iter()
                .flat_map(|f| [format!("figures/{f}.png"), format!("figures/{f}.svg")])
                .collect();
        }
        "report" => &["report.md"],
        _ => &[],
    };
    let _ = config;
    list.iter().map(|s| s.to_string()).collect()
}

/// Per time step, the empowerment of every human still on its way, over all episodes.
fn time_series(output: &EvalOutput, time_step: f64) -> Vec<Vec<f64>> {
    let mut per_step: Vec<Vec<f64>> = Vec::new();
    for e in &output.episodes {
        let humans = e.metrics.humans;
        if humans == 0 {
            continue;
        }
        let steps = e.metrics.empowerment.len() / humans;
        for i in 0..humans {
            // The same rule as Mean Empowerment: scored until the human reaches its goal.
            let until = crate::metrics::scored_steps(e.human_times[i], time_step, steps);
            for k in 0..until {
                if per_step.len() <= k {
                    per_step.resize(k + 1, Vec::new());
                }
                per_step[k].push(f64::from(e.metrics.empowerment[k * humans + i]));
            }
        }
    }
    per_step
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 { x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

fn episodes_stage(
    inputs: &Inputs,
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<(), ExperimentError> {
    let c = &inputs.config;
    progress.stage("episodes", (c.policies.len() * c.episodes) as u64);
    let dt = inputs.base.env.time_step;
    let mut episodes = format!("policy,{EPISODE_COLUMNS}\n");
    let mut success = String::from(
        "policy,episodes,success_rate,collision_rate,timeout_rate,nav_time,total_reward,danger_frequency,\
         discomfort_rate,mean_empowerment,paper_success_rate\n",
    );
    let mut time = String::from("policy,step,time,n,mean,sd,ci95_low,ci95_high\n");
    let mut example = String::new();
    for &policy in &c.policies {
        let mut config = inputs.base.clone();
        config.robot.policy = policy;
        let cases: Vec<(usize, u32)> = (0..c.episodes).map(|i| (i, inputs.seeds.seed(i))).collect();
        let output = run_cases(
            &config,
            Some(inputs.estimator.clone()),
            &inputs.models,
            cases,
            inputs.threads,
            &|| progress.tick(),
        )?;
        for line in output.episodes_csv().lines().skip(1) {
            writeln!(episodes, "{},{line}", policy.name()).expect("String");
        }
        let s = &output.summary;
        writeln!(
            success,
            "{},{},{},{},{},{},{},{},{},{},{}",
            policy.name(),
            s.episodes,
            s.success_rate,
            s.collision_rate,
            s.timeout_rate,
            s.nav_time,
            s.total_reward,
            s.danger_frequency,
            s.discomfort_rate,
            super::output::opt(s.mean_empowerment),
            paper_success(policy)
        )
        .expect("String");
        for (k, values) in time_series(&output, dt).iter().enumerate() {
            let (mean, sd) = mean_sd(values);
            let half = 1.96 * sd / (values.len() as f64).sqrt();
            writeln!(
                time,
                "{},{k},{},{},{mean},{sd},{},{}",
                policy.name(),
                k as f64 * dt,
                values.len(),
                mean - half,
                mean + half
            )
            .expect("String");
        }
        if policy == c.example_policy {
            let one = EvalOutput {
                cases: vec![output.cases[c.example_case]],
                episodes: vec![output.episodes[c.example_case].clone()],
                summary: output.summary.clone(),
                visible: output.visible,
                time_step: output.time_step,
                baseline: None,
            };
            example = one.steps_csv(inputs.base.env.discomfort_dist, dt);
        }
    }
    write(out, "episodes.csv", &episodes)?;
    write(out, "success.csv", &success)?;
    write(out, "empowerment_time.csv", &time)?;
    write(out, "example_episode.csv", &example)
}

fn crowd_sizes_stage(
    inputs: &Inputs,
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<(), ExperimentError> {
    let c = &inputs.config;
    let mut csv = String::from("policy,humans,episodes,skipped_seeds,mean_empowerment,sd,success_rate\n");
    // The seeds per size: the first placeable ones (a crowded circle sometimes cannot be placed).
    let mut seeds_by_size = Vec::new();
    progress.stage("placing", c.crowd_sizes.len() as u64);
    for &humans in &c.crowd_sizes {
        let mut config = inputs.base.clone();
        config.scenario.humans = humans;
        let spec = config.scenario_spec();
        let mut cases = Vec::new();
        let mut skipped = 0;
        let mut i = 0usize;
        while cases.len() < c.crowd_size_episodes {
            // The circle's capacity was checked up front; a crowd that still jams this often is refused
            // rather than searched for minutes.
            if (i as u64) >= u64::from(u32::MAX) - u64::from(inputs.seeds.seed(0))
                || skipped > 100 + 10 * c.crowd_size_episodes
            {
                return Err(ConfigError::out_of_range(
                    "crowd_sizes",
                    humans,
                    "a crowd size whose scenes can be placed (too few placeable seeds)",
                )
                .into());
            }
            let seed = inputs.seeds.seed(0).wrapping_add(i as u32);
            if generate(&spec, seed).is_ok() {
                cases.push((cases.len(), seed));
            } else {
                skipped += 1;
            }
            i += 1;
        }
        seeds_by_size.push((humans, config, cases, skipped));
        progress.tick();
    }
    progress.stage("crowd_sizes", (c.policies.len() * c.crowd_sizes.len() * c.crowd_size_episodes) as u64);
    for &policy in &c.policies {
        for (humans, config, cases, skipped) in &seeds_by_size {
            let mut config = config.clone();
            config.robot.policy = policy;
            let output = run_cases(
                &config,
                Some(inputs.estimator.clone()),
                &inputs.models,
                cases.clone(),
                inputs.threads,
                &|| progress.tick(),
            )?;
            let values: Vec<f64> =
                output.episodes.iter().filter_map(|e| e.summary.mean_empowerment).collect();
            let (mean, sd) = mean_sd(&values);
            writeln!(
                csv,
                "{},{humans},{},{skipped},{mean},{sd},{}",
                policy.name(),
                cases.len(),
                output.summary.success_rate
            )
            .expect("String");
        }
    }
    write(out, "crowd_sizes.csv", &csv)
}

fn statistics_stage(out: &Path, progress: &dyn ExperimentProgress) -> Result<(), ExperimentError> {
    progress.stage("statistics", 1);
    let path = out.join("episodes.csv");
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let data = GroupedData::from_csv(&text, "policy", "mean_empowerment")
        .map_err(|e| ExperimentError::Io(format!("{}: {e}", path.display())))?;
    let report = StatsReport::compute(&data);
    write(out, "statistics.json", &(serde_json::to_string_pretty(&report).expect("serializes") + "\n"))?;
    for (name, matrix) in
        [("bonferroni", &report.dunn.bonferroni), ("holm", &report.dunn.holm), ("none", &report.dunn.none)]
    {
        let mut csv = format!("policy,{}\n", matrix.groups.join(","));
        for (g, row) in matrix.groups.iter().zip(&matrix.p) {
            let cells: Vec<String> = row.iter().map(|p| p.to_string()).collect();
            writeln!(csv, "{g},{}", cells.join(",")).expect("String");
        }
        write(out, &format!("dunn_{name}.csv"), &csv)?;
    }
    progress.tick();
    Ok(())
}
