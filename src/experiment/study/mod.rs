//! `empowernav experiment`: the paper's Sections V and VI in one run, as stages that talk through
//! files in the output folder (so `--resume` can skip finished ones and a stage can be rerun alone):
//!
//! 1. `episodes`: each seed's no-robot baseline, then every policy under every visibility setting
//!    on the same seeds, scored -> episodes.csv, success.csv, empowerment_time.csv,
//!    example_episode.csv
//! 2. `crowd_sizes`: the same at each crowd size -> crowd_sizes.csv
//! 3. `statistics`: per setting and value, the unpaired and paired tests -> statistics.json
//! 4. `figures`: figures/*.png and *.svg from those files
//! 5. `report`: report.md
//!
//! With `--shard I/N` only the I-th slice of the seeds runs, into a slice folder
//! ([`self::shards`]); `experiment merge` gathers the slices and runs stages 3-5, and its folder
//! equals a single run's byte for byte. Every file is written atomically; every number depends
//! only on the config and the models, so a rerun writes the same bytes.

pub mod config;
pub mod episodes;
pub mod figures;
pub mod paper;
pub mod plan;
pub mod report;
pub mod scenarios;
pub mod shards;
pub mod stage_files;
pub mod statistics;
pub mod tables;

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use self::config::ExperimentConfig;
use self::episodes::{Records, Work};
use self::plan::{SeedPlan, Shard};
use self::stage_files::write;
use super::error::{ExperimentError, io};
use super::progress::ExperimentProgress;
use crate::config::Config;
use crate::empowerment::Estimator;
use crate::policy::LearnedModels;
use crate::store::write_atomic;

/// The stages, in order.
pub const STAGES: [&str; 5] = ["episodes", "crowd_sizes", "statistics", "figures", "report"];

/// How long each stage took (or that it was skipped by `--resume`); written to `timings.json`
/// (not `stages.json`, which a merge writes byte for byte as one run does: times differ per machine).
#[derive(Clone, Debug, Serialize)]
pub struct StageTiming {
    pub name: &'static str,
    pub seconds: f64,
    pub skipped: bool,
    /// Its parts, where it has some (baselines, episodes).
    pub parts: Vec<self::episodes::PartTiming>,
}

/// What `stages.json` keeps: which stages are done for which inputs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct StagesFile {
    fingerprint: String,
    done: Vec<String>,
    /// The SHA-256 of every file of a done stage: `--resume` trusts a stage only while its files
    /// are these (an `eval` run into the folder, an edit, a damaged file: the stage reruns).
    #[serde(default)]
    sums: std::collections::BTreeMap<String, String>,
}

impl StagesFile {
    /// Records `stage` as done, with its files' sums as they are in `out` now.
    fn finish(&mut self, stage: &str, config: &ExperimentConfig, out: &Path) -> Result<(), ExperimentError> {
        for f in stage_files(stage, config) {
            let path = out.join(&f);
            let bytes = std::fs::read(&path).map_err(io(&path))?;
            self.sums.insert(f, crate::store::sha256_hex(&bytes));
        }
        self.done.retain(|d| d != stage);
        self.done.push(stage.to_string());
        Ok(())
    }

    /// Why `stage` cannot be trusted as done in `out` (none: it can).
    fn distrust(&self, stage: &str, config: &ExperimentConfig, out: &Path) -> Option<String> {
        if !self.done.iter().any(|d| d == stage) {
            return Some("not done".into());
        }
        for f in stage_files(stage, config) {
            let now = std::fs::read(out.join(&f)).ok().map(|b| crate::store::sha256_hex(&b));
            match (now, self.sums.get(&f)) {
                (None, _) => return Some(format!("{f} is missing")),
                (Some(now), Some(recorded)) if now == *recorded => {}
                _ => return Some(format!("{f} is not the file this stage wrote (its SHA-256 differs)")),
            }
        }
        None
    }
}

/// SHA-256 over everything the results depend on, each part followed by its length (so no two
/// splits of the same bytes agree).
struct Fingerprint(sha2::Sha256);

impl Fingerprint {
    fn new() -> Self {
        use sha2::Digest;
        Self(sha2::Sha256::new())
    }
    fn add(&mut self, bytes: &[u8]) {
        use sha2::Digest;
        self.0.update(bytes);
        self.0.update((bytes.len() as u64).to_le_bytes());
    }
    fn hex(self) -> String {
        use sha2::Digest;
        self.0.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}

pub use crate::store::ModelFile;

/// A run's fingerprint: over the version, the configs and the bytes of the model files (read
/// again here, each checked against its recorded digest), so a merge re-derives it from a
/// slice's config and the files where it runs.
pub fn fingerprint_of(
    config: &ExperimentConfig,
    base: &Config,
    files: &[ModelFile],
) -> Result<String, ExperimentError> {
    let mut fp = Fingerprint::new();
    fp.add(env!("CARGO_PKG_VERSION").as_bytes());
    // Results do not depend on the worker threads, so neither does the fingerprint: slices run
    // with other `--threads` merge, and a resumed run may use another machine's cores.
    let config = ExperimentConfig { threads: 0, ..config.clone() };
    fp.add(toml::to_string(&config).expect("config serializes").as_bytes());
    fp.add(toml::to_string(base).expect("config serializes").as_bytes());
    for file in files {
        let (now, bytes) = ModelFile::read(&file.path)?;
        if now.digest != file.digest {
            return Err(ExperimentError::Input(format!(
                "{}: its bytes ({}) are not the run's ({}): use the model files the run used",
                file.path.display(),
                now.digest,
                file.digest
            )));
        }
        fp.add(&bytes);
    }
    Ok(fp.hex())
}

/// What the derived stages (tables, statistics, figures, report) need: the same whether one run
/// made the records or `experiment merge` gathered them, so both write the same bytes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunInfo {
    pub config: ExperimentConfig,
    /// The config file as the command named it (quoted in the report).
    pub config_path: Option<std::path::PathBuf>,
    /// The simulation config every episode ran under.
    pub base: Config,
    pub model_files: Vec<ModelFile>,
    /// Over the version, the configs and the model files' bytes.
    pub fingerprint: String,
    /// Whether the scenes lie where the estimator was trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator_domain: Option<crate::empowerment::domain::DomainReport>,
}

/// The loaded inputs of a run.
pub(super) struct Inputs {
    pub info: RunInfo,
    pub plan: SeedPlan,
    pub estimator: Arc<Estimator>,
    pub models: LearnedModels,
    pub threads: usize,
}

impl Inputs {
    pub fn work(&self) -> Work<'_> {
        Work {
            config: &self.info.config,
            base: &self.info.base,
            estimator: &self.estimator,
            exact: self.info.config.exact(),
            models: &self.models,
            threads: self.threads,
        }
    }
}

pub(super) fn load_inputs(
    config: &ExperimentConfig,
    config_path: Option<&Path>,
) -> Result<Inputs, ExperimentError> {
    let seeds = config.validate()?;
    let base = config.base_config()?;
    let m = &config.models;
    let estimator = Estimator::load(&m.empowerment).map_err(|e| {
        ExperimentError::Model(format!("models.empowerment = {}: {e}", m.empowerment.display()))
    })?;
    let kinds = config.policy_kinds();
    let dirs = m.policy_dirs()?;
    let mut models = LearnedModels::load_for(&kinds, &dirs).map_err(|e| {
        ExperimentError::Model(format!("{e} (set models.NAME = \"DIR\" in the experiment config)"))
    })?;
    for spec in &config.policies {
        models.load_onnx(spec).map_err(|e| ExperimentError::Model(format!("policies: {e}")))?;
        if let Some(why) = models.problem_with_walls(spec.kind).filter(|_| base.scenario.kind.has_walls()) {
            return Err(ExperimentError::Model(format!("policies: {why}")));
        }
    }
    use crate::store::CONFIG_FILE;
    let mut paths =
        vec![m.empowerment.join(crate::empowerment::training::WEIGHTS_FILE), m.empowerment.join(CONFIG_FILE)];
    paths.extend(config.policies.iter().filter_map(|p| p.onnx_file.clone()));
    paths.extend(dirs.files_of(&kinds));
    let model_files: Vec<ModelFile> =
        paths.iter().map(|p| ModelFile::read(p).map(|(f, _)| f)).collect::<Result<_, _>>()?;
    let fingerprint = fingerprint_of(config, &base, &model_files)?;
    let threads = match config.workers.unwrap_or(config.threads) {
        0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        n => n,
    };
    let plan = SeedPlan::new(config, seeds, &base)?;
    let domain = estimator.domain().leaves(&base, None);
    if let Some(why) = &domain {
        eprintln!("warning: outside the estimator's training domain ({why}): its E_hat extrapolates");
    }
    Ok(Inputs {
        info: RunInfo {
            config: config.clone(),
            config_path: config_path.map(Path::to_path_buf),
            base,
            model_files,
            fingerprint,
            estimator_domain: Some(crate::empowerment::domain::DomainReport::of(domain)),
        },
        plan,
        estimator: Arc::new(estimator),
        models,
        threads,
    })
}

/// Runs the experiment into `out`; with `shard`, only that slice of the seeds, into a slice
/// folder for `experiment merge`. With `resume`, stages recorded as done for the same inputs
/// (and whose files are there) are skipped.
pub fn run_experiment(
    config: &ExperimentConfig,
    config_path: Option<&Path>,
    out: &Path,
    resume: bool,
    shard: Option<Shard>,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    if !config.scenarios.is_empty() {
        return self::scenarios::run_scenarios(config, config_path, out, resume, shard, progress);
    }
    let inputs = load_inputs(config, config_path)?;
    if let Some(shard) = shard {
        return self::shards::run_slice(&inputs, shard, out, progress);
    }
    let _lock = open_output(out)?;
    let stages_path = out.join("stages.json");
    let mut stages = StagesFile { fingerprint: inputs.info.fingerprint.clone(), ..Default::default() };
    if resume
        && let Some(previous) = std::fs::read_to_string(&stages_path)
            .ok()
            .and_then(|s| serde_json::from_str::<StagesFile>(&s).ok())
            .filter(|s| s.fingerprint == inputs.info.fingerprint)
    {
        stages.done = previous.done;
        stages.sums = previous.sums;
    }
    let info = &inputs.info;
    let mut timings = Vec::new();
    // A stage that runs makes every later one run: they read its files.
    let mut rerun = false;
    for name in STAGES {
        let why = stages.distrust(name, &info.config, out);
        if !rerun && why.is_none() {
            timings.push(StageTiming { name, seconds: 0.0, skipped: true, parts: Vec::new() });
            continue;
        }
        if resume && !rerun && stages.done.iter().any(|d| d == name) {
            eprintln!("--resume: stage {name} runs again: {}", why.unwrap_or_default());
        }
        stages.done.retain(|d| d != name);
        rerun = true;
        let start = Instant::now();
        let mut parts = Vec::new();
        let work = inputs.work();
        match name {
            "episodes" => {
                let (main, examples) = work.run_main(&inputs.plan.main, progress, &mut parts)?;
                write_main_tables(info, Records { main, crowd: Vec::new(), examples }, out)?;
            }
            "crowd_sizes" => {
                let crowd = work.run_crowd(&inputs.plan.crowd, progress, &mut parts)?;
                write_crowd_table(info, &inputs.plan, Records { crowd, ..Default::default() }, out)?;
            }
            derived => derived_stage(derived, info, out, progress)?,
        }
        timings.push(StageTiming { name, seconds: start.elapsed().as_secs_f64(), skipped: false, parts });
        stages.finish(name, &info.config, out)?;
        write_stages(&stages_path, &mut stages)?;
    }
    let text = serde_json::to_string_pretty(&timings).expect("timings serialize") + "\n";
    write_atomic(&out.join("timings.json"), text.as_bytes())?;
    Ok(timings)
}

/// The run's inputs as a finished run (or merge) wrote them (`run.json`).
pub(super) fn read_info(out: &Path) -> Result<RunInfo, ExperimentError> {
    let path = out.join("run.json");
    let text = crate::input::read_input_text(&path, crate::input::MAX_CSV_BYTES, "run record")
        .map_err(|e| ExperimentError::Io(e.to_string()))?;
    serde_json::from_str(&text).map_err(|e| {
        ExperimentError::Stage(format!("{}: {e} (damaged, or from another version)", path.display()))
    })
}

/// Opens an experiment's (or a merge's) output folder: refused where it holds another kind of
/// results, locked while this run writes, `figures/` made, a killed run's temporaries cleared.
pub(super) fn open_output(out: &Path) -> Result<crate::store::FolderLock, ExperimentError> {
    crate::store::check_folder_kind(out, "experiment")?;
    let lock = crate::store::lock_folder(out)?;
    std::fs::create_dir_all(out.join("figures")).map_err(io(out))?;
    crate::store::clear_stale_temporaries(out);
    crate::store::clear_stale_temporaries(&out.join("figures"));
    Ok(lock)
}

/// `stages.json`, its stages in [`STAGES`] order (so a resumed run writes what a fresh one does).
fn write_stages(path: &Path, stages: &mut StagesFile) -> Result<(), ExperimentError> {
    stages.done.sort_by_key(|d| STAGES.iter().position(|s| s == d));
    let text = serde_json::to_string_pretty(&stages).expect("stages serialize") + "\n";
    Ok(write_atomic(path, text.as_bytes())?)
}

/// Records every stage of `info` as done, with its files' sums (a merged folder is whole).
pub(super) fn write_all_done(out: &Path, info: &RunInfo) -> Result<(), ExperimentError> {
    let mut stages = StagesFile { fingerprint: info.fingerprint.clone(), ..Default::default() };
    for name in STAGES {
        stages.finish(name, &info.config, out)?;
    }
    write_stages(&out.join("stages.json"), &mut stages)
}

/// The `episodes` stage's files from its records.
pub(super) fn write_main_tables(
    info: &RunInfo,
    mut records: Records,
    out: &Path,
) -> Result<(), ExperimentError> {
    records.sort(&info.config);
    for (name, text) in self::tables::main_tables(&info.config, &info.base, &records) {
        write(out, name, &text)?;
    }
    // What made the episodes (configs, model digests): `gui --replay` re-simulates from it.
    write(out, "run.json", &(serde_json::to_string_pretty(info).expect("serializes") + "\n"))
}

/// The `crowd_sizes` stage's file from its records.
pub(super) fn write_crowd_table(
    info: &RunInfo,
    plan: &SeedPlan,
    mut records: Records,
    out: &Path,
) -> Result<(), ExperimentError> {
    records.sort(&info.config);
    write(out, "crowd_sizes.csv", &self::tables::crowd_table(&info.config, &info.base, plan, &records.crowd))
}

/// A stage computed from the files of the stages before it.
pub(super) fn derived_stage(
    name: &str,
    info: &RunInfo,
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<(), ExperimentError> {
    match name {
        "statistics" => self::statistics::statistics_stage(&info.config, out, progress),
        "figures" => self::figures::draw_all(&info.config, out, progress),
        "report" => {
            progress.stage("report", 1);
            let text = self::report::report(info, out)?;
            write(out, "report.md", &text)?;
            progress.tick();
            Ok(())
        }
        other => unreachable!("{other} is not a derived stage"),
    }
}

/// The files a stage writes (relative to the output folder).
pub fn stage_files(stage: &str, config: &ExperimentConfig) -> Vec<String> {
    let list: &[&str] = match stage {
        "episodes" => &[
            "episodes.csv",
            "worst_episodes.csv",
            "success.csv",
            "empowerment_time.csv",
            "example_episode.csv",
            "run.json",
        ],
        "crowd_sizes" => &["crowd_sizes.csv"],
        "statistics" => &["statistics.json"],
        "figures" => return self::figures::figure_files(config),
        "report" => &["report.md"],
        _ => &[],
    };
    list.iter().map(|s| s.to_string()).collect()
}
