//! `empowernav eval`: seeded episodes of one robot policy, CrowdNav's summary, and the result
//! files (episodes.csv, steps.csv, summary.json).

use std::path::PathBuf;
use std::sync::Arc;

use empowernav::empowerment::{Estimator, Measures};
use empowernav::experiment::eval::EvalError;
use empowernav::experiment::{EvalOptions, run_eval};
use empowernav::policy::{LearnedModels, ModelDirs};
use empowernav::scenario::{SeedError, SeedSpec};

use super::{CliError, SimArgs, config_with, input, onnx_model_of, progress_bar, threads_of};

#[derive(clap::Args)]
pub struct EvalArgs {
    #[command(flatten)]
    sim: SimArgs,
    /// Number of episodes (default 500; a --scene is one episode).
    #[arg(long, allow_negative_numbers = true)]
    episodes: Option<i64>,
    /// Run this scene file (JSON, see the README) once instead of seeded scenes.
    #[arg(long, conflicts_with_all = ["humans", "scenario"])]
    scene: Option<PathBuf>,
    /// crowdnav-test (seed 1000 + i), crowdnav-val (i), train (2000 + i), or a base seed.
    #[arg(long, default_value = "crowdnav-test")]
    seeds: String,
    /// Output folder for episodes.csv, steps.csv, summary.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Empowerment model folder (default: assets/models/empowerment when it exists, or
    /// assets/models/empowerment-walls on a scene with walls).
    #[arg(long)]
    empowerment_model: Option<PathBuf>,
    /// Do not score empowerment (no measure at all).
    #[arg(long)]
    no_empowerment: bool,
    /// The measures written: paper (the learned estimator), reach and map_exact (exact references
    /// computed by the simulator), comma-separated.
    #[arg(long, default_value = "paper,reach,map_exact", value_parser = Measures::parse, conflicts_with = "no_empowerment")]
    measures: Measures,
    /// Also run each seed's crowd with no robot and write baseline_mean_empowerment and
    /// empowerment_cost (the baseline minus the episode's Mean Empowerment), and the same for each
    /// exact measure; doubles the work.
    #[arg(long)]
    baseline: bool,
    /// Folder of the learned policies' model folders (NAME/ under it: sarl/, sac/).
    #[arg(long, default_value = "assets/models")]
    models: PathBuf,
    /// One learned policy's model folder, as NAME=DIR (e.g. sarl=runs/sarl-2); repeatable.
    #[arg(long = "model", value_name = "NAME=DIR", value_parser = parse_model_dir)]
    model_dirs: Vec<(String, PathBuf)>,
}

/// `--model NAME=DIR`.
fn parse_model_dir(s: &str) -> Result<(String, PathBuf), String> {
    match s.split_once('=') {
        Some((name, dir)) if !name.trim().is_empty() && !dir.trim().is_empty() => {
            Ok((name.trim().to_string(), PathBuf::from(dir.trim())))
        }
        _ => Err(format!("{s}: expected NAME=DIR (e.g. sarl=assets/models/sarl)")),
    }
}

impl EvalArgs {
    /// Where each learned policy's model folder is.
    fn model_dirs(&self) -> Result<ModelDirs, CliError> {
        let mut dirs = ModelDirs::under(&self.models);
        for (name, dir) in &self.model_dirs {
            dirs.set(name, dir.clone())
                .map_err(|e| input(format!("--model {name}={}: {e}", dir.display())))?;
        }
        Ok(dirs)
    }
}

/// The estimator `eval` scores with and its folder: the named folder (which must load), or the
/// shipped one for the scene (`assets/models/empowerment`, or `empowerment-walls` on a scene with
/// walls where it is there) if present, or none.
fn estimator_of(args: &EvalArgs, walled: bool) -> Result<Option<(Arc<Estimator>, PathBuf)>, CliError> {
    if args.no_empowerment || !args.measures.has(empowernav::empowerment::Measure::Paper) {
        return Ok(None);
    }
    // As the visualiser: the walls model where it is there, else the open floor's (which then
    // says the scene is outside its domain).
    let shipped = [walled, false]
        .map(|w| PathBuf::from("assets/models").join(empowernav::empowerment::inference::paper_folder(w)))
        .into_iter()
        .find(|dir| dir.join("model.bpk").is_file())
        .unwrap_or_else(|| {
            PathBuf::from("assets/models").join(empowernav::empowerment::inference::PAPER_FOLDER)
        });
    let (dir, named) = match &args.empowerment_model {
        Some(dir) => (dir.clone(), true),
        None => (shipped, false),
    };
    if !named && !dir.join("model.bpk").is_file() {
        eprintln!("note: no empowerment model at {} (train one, see README); not scoring", dir.display());
        return Ok(None);
    }
    let estimator = Estimator::load(&dir).map_err(|e| input(format!("--empowerment-model: {e}")))?;
    Ok(Some((Arc::new(estimator), dir)))
}

fn eval_options(args: &EvalArgs) -> Result<EvalOptions, CliError> {
    let mut config = config_with(&args.sim)?;
    let scene = match &args.scene {
        Some(path) => {
            let scene =
                empowernav::config::scene::load_scene(path).map_err(|e| input(format!("--scene: {e}")))?;
            config.scenario.humans = scene.humans.len() as i64;
            Some(scene)
        }
        None => None,
    };
    config.validate().map_err(input)?;
    let episodes = match (args.episodes, &scene) {
        (Some(n), Some(_)) if n != 1 => {
            return Err(input(format!(
                "--episodes {n}: a --scene is one episode (its every run is the same); drop --episodes"
            )));
        }
        (Some(n), _) if n < 1 => {
            return Err(input(format!("--episodes {n} is out of range: allowed 1 or more")));
        }
        (Some(n), _) => n,
        (None, Some(_)) => 1,
        (None, None) => 500,
    };
    let episodes = episodes as usize;
    let seeds = SeedSpec::parse(&args.seeds).map_err(|e| input(format!("--{e}")))?;
    seeds.check(episodes).map_err(|e| match e {
        SeedError::TooMany { capacity, base, .. } => input(format!(
            "--episodes {episodes} does not fit --seeds {}: allowed 1..={capacity} (seeds {base}.. must stay below 2^32)",
            seeds.label()
        )),
        other => input(other),
    })?;
    let threads = threads_of(args.threads)?;
    let walled = scene.as_ref().map_or(config.scenario.kind.has_walls(), |s| !s.obstacles.is_empty());
    let (estimator, estimator_dir) = estimator_of(args, walled)?.unzip();
    let measures = if args.no_empowerment { Measures::NONE } else { args.measures };
    if args.baseline && estimator.is_none() && !measures.exact() {
        return Err(input(
            "--baseline compares empowerment with and without the robot: it needs a measure \
             (drop --no-empowerment, or give --measures / --empowerment-model)",
        ));
    }
    let dirs = args.model_dirs()?;
    let mut models = LearnedModels::load_for(&[config.robot.policy], &dirs).map_err(|e| {
        input(format!("{e} (--models DIR holds each learned policy's folder; --model NAME=DIR names one)"))
    })?;
    onnx_model_of(&config, &mut models)?;
    if let Some(why) = models.problem_with_walls(config.robot.policy).filter(|_| walled) {
        return Err(input(why));
    }
    // The model files the results depend on, listed in summary.json (a replay checks them).
    use empowernav::store::ModelFile;
    let mut paths: Vec<PathBuf> = estimator_dir.iter().flat_map(|dir| Estimator::files(dir)).collect();
    paths.extend(dirs.files_of(&[config.robot.policy]));
    paths.extend(config.robot.onnx_model.iter().map(PathBuf::from));
    let model_files = paths
        .iter()
        .map(|p| ModelFile::read(p).map(|(f, _)| f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(input)?;
    // The output folder last (it is created here), and before any episode runs.
    if let Some(out) = &args.out {
        empowernav::store::check_writable_folder(out).map_err(|e| input(format!("--out: {e}")))?;
        empowernav::store::check_folder_kind(out, "eval").map_err(|e| input(format!("--out: {e}")))?;
    }
    Ok(EvalOptions {
        config,
        episodes,
        seeds,
        threads,
        estimator,
        measures,
        models,
        baseline: args.baseline,
        model_files,
        scene,
    })
}

pub fn eval(args: &EvalArgs) -> Result<(), CliError> {
    let options = eval_options(args)?;
    if let Some(Some(why)) = options.domain_problem() {
        eprintln!("warning: outside the estimator's training domain ({why}): its E_hat extrapolates");
    }
    let runs = options.episodes * if options.baseline { 2 } else { 1 };
    let bar = progress_bar(runs as u64, "{msg} [{bar:40}] {pos}/{len} episodes ({per_sec}, eta {eta})");
    bar.set_message(options.config.robot.policy.name());
    let start = std::time::Instant::now();
    let output = run_eval(&options, &|| bar.inc(1)).map_err(|e| match e {
        EvalError::Scenario(e) => input(e),
        other => CliError::Run(other.into()),
    })?;
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    println!("{}", output.summary.crowdnav_lines());
    eprintln!(
        "{} episodes in {elapsed:.2} s ({:.0} episodes/s, {} threads)",
        options.episodes,
        options.episodes as f64 / elapsed,
        options.threads
    );
    if let Some(dir) = &args.out {
        let files = output
            .write(dir, &options)
            .map_err(|e| anyhow::anyhow!("cannot write results to {}: {e}", dir.display()))?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
