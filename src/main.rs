//! `empowernav`: the evaluation CLI (and, with the `gui` feature, the visualiser).
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (flags, config, scene files).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use std::sync::Arc;

use empowernav::config::{Config, MAX_HUMANS, PolicySpec, RobotPolicyKind};
use empowernav::empowerment::{Estimator, EstimatorConfig, Measures};
use empowernav::experiment::eval::{EvalError, MAX_THREADS};
use empowernav::experiment::{EvalOptions, run_eval};
use empowernav::policy::LearnedModels;
use empowernav::scenario::{ScenarioKind, SeedError, SeedSpec};

#[derive(Parser)]
#[command(name = "empowernav", version, about = "Human empowerment for socially conscious navigation")]
struct Cli {
    /// Without a command: the visualiser where there is a display, else the paper's experiment.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The interactive visualiser (needs the `gui` feature and a display).
    Gui {
        /// Folder with empowerment/, sarl/, sac/ (a missing one disables what needs it).
        #[arg(long, default_value = "assets/models")]
        models: PathBuf,
        /// Save a screenshot here after --frames frames, then exit.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Frames before the screenshot.
        #[arg(long, default_value_t = 120)]
        frames: u32,
        /// Open the teaching view on this human.
        #[arg(long)]
        select: Option<usize>,
        /// Resize the window to WIDTHxHEIGHT half-way to the screenshot (tests the layout).
        #[arg(long, value_parser = parse_size)]
        resize: Option<(u32, u32)>,
        /// Open compare mode: 2 to 4 panes of orca, linear, sarl, sac, none (no robot).
        #[arg(long, value_name = "PANES", value_parser = empowernav::live::compare::PaneRobot::parse_list)]
        compare: Option<std::vec::Vec<empowernav::live::compare::PaneRobot>>,
        /// The scene's seed (e.g. 1003: CrowdNav's test case 3).
        #[arg(long)]
        seed: Option<u32>,
        /// Open an `eval` or `experiment` output folder: its episodes listed, one re-simulated.
        #[arg(long, value_name = "RESULTS_DIR")]
        replay: Option<PathBuf>,
        /// The robot's policy at start: orca, linear, sarl, sac, or onnx:PATH (an ONNX file, checked
        /// before the window opens; README "Evaluate your own policy"). With --replay: the
        /// episode's policy (default: the folder's first).
        #[arg(long, value_parser = sim_policy_parser)]
        policy: Option<PolicySpec>,
        /// With --replay: the episode's case (default: the first of that policy).
        #[arg(long, requires = "replay")]
        case: Option<usize>,
        /// Be this human from the start (WASD / arrows / a held pointer drive it; Esc releases).
        #[arg(long, value_name = "HUMAN")]
        control: Option<usize>,
        /// Open a guided lesson (1-5).
        #[arg(long, value_parser = clap::value_parser!(u8).range(1..=5))]
        lesson: Option<u8>,
        /// Open a link's view, as the browser's address gives it: '?policy=sarl&case=3&step=20'
        /// (fields: README, "Links"). A value that is not allowed is refused before the window.
        #[arg(long, value_name = "QUERY")]
        link: Option<String>,
        /// Play this scene file (JSON, README "Scene files"), checked before the window opens.
        #[arg(long, value_name = "FILE")]
        scene: Option<PathBuf>,
    },
    /// Run seeded episodes of one robot policy and print CrowdNav's summary.
    Eval(EvalArgs),
    /// Replay an RVO2 reference scene (orca_ref_v1) with our ORCA and write our trajectory.
    OrcaReplay {
        /// The scene, in the schema of shared/reference/orca.
        scene: PathBuf,
        /// Where to write our trajectory (same schema).
        #[arg(long)]
        out: PathBuf,
    },
    /// Train a learned robot policy.
    #[command(subcommand)]
    Train(TrainCommand),
    /// Human empowerment: collect training data, train the estimator.
    #[command(subcommand)]
    Empowerment(EmpowermentCommand),
    /// Shapiro-Wilk per group, Kruskal-Wallis and Dunn's test on a CSV column grouped by another;
    /// with --block, the paired tests (Friedman, Kendall's W, Nemenyi, Conover, Wilcoxon).
    Stats {
        /// A CSV with a header line.
        file: PathBuf,
        /// The column naming each row's group.
        #[arg(long)]
        group: String,
        /// The numeric column to compare.
        #[arg(long)]
        value: String,
        /// Also write the results as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// The column naming each row's block (e.g. `case`: every policy ran the same seeds):
        /// runs the paired tests instead (Friedman, Nemenyi, Conover with 3 or more groups;
        /// Wilcoxon signed-rank for every pair, and with 2 groups the median paired difference with
        /// a bootstrap 95% interval of 1000 resamples).
        #[arg(long)]
        block: Option<String>,
        /// How the Wilcoxon test treats zero differences (with --block).
        #[arg(long, default_value = "wilcox", value_parser = clap::builder::PossibleValuesParser::new(empowernav::stats::ZeroMethod::NAMES))]
        zero_method: String,
        /// Only the rows whose COLUMN holds VALUE (e.g. `visible=false`); repeat to require several.
        #[arg(long = "where", value_name = "COLUMN=VALUE", value_parser = parse_where)]
        filter: Vec<(String, String)>,
    },
    /// The paper's experiment: every policy under each visibility setting on the same seeds, each
    /// seed's no-robot baseline, the crowd-size sweep, statistics, figures and report.md.
    #[command(subcommand_negates_reqs = true, args_conflicts_with_subcommands = true)]
    Experiment {
        /// Experiment config (TOML; assets/configs/paper.toml is the paper's).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output folder (with --shard: the slice folder).
        #[arg(long, required = true)]
        out: Option<PathBuf>,
        /// Skip the stages a previous run with the same config and models finished (not with
        /// --shard: a slice is written whole at its end).
        #[arg(long, conflicts_with = "shard")]
        resume: bool,
        /// Run only the I-th of N disjoint slices of the seeds (1-based) and write that slice;
        /// `experiment merge` makes the results from all N.
        #[arg(long, value_name = "I/N", value_parser = empowernav::experiment::Shard::parse)]
        shard: Option<empowernav::experiment::Shard>,
        /// The measures reported (overrides the config's `measures`): paper (always, the tables
        /// are built on it), reach, map_exact, comma-separated.
        #[arg(long, value_parser = Measures::parse)]
        measures: Option<Measures>,
        #[command(subcommand)]
        merge: Option<ExperimentCommand>,
    },
    /// One episode as an animated GIF, drawn as the visualiser draws it (one frame per step).
    Render(RenderArgs),
    /// Write the shipped SAC actor as an ONNX graph: the policy contract of "Evaluate your own
    /// policy" (input [batch, 5 + 7 m], output [batch, 2]), checked by running it before writing.
    ExportOnnx {
        /// The policy to export: sac (the shipped actor; only SAC among ours is one network from
        /// observation to action), or example (a tiny graph: always straight along +y).
        #[arg(long, value_parser = ["sac", "example"])]
        policy: String,
        /// The SAC model folder.
        #[arg(long, default_value = "assets/models/sac")]
        model: PathBuf,
        /// The ONNX file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Measure speed: episodes/s and one ORCA step.
    Bench {
        /// Seconds spent on each measurement, 0.01..=3600.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        seconds: f64,
        /// Only this group of lines.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(empowernav::bench::GROUPS))]
        only: Option<String>,
    },
}

#[derive(Subcommand)]
enum ExperimentCommand {
    /// Gathers the slices of `experiment --shard I/N` runs (all N, of one config) and writes the
    /// statistics, figures and report: the same files as one run, byte for byte.
    Merge {
        /// The slice folders.
        #[arg(required = true)]
        slices: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum TrainCommand {
    /// SARL: imitation learning from ORCA, then value-based reinforcement learning.
    Sarl {
        /// Training config (TOML; default: CrowdNav's settings).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Where the model goes (model.bpk, config.toml).
        #[arg(long)]
        out: PathBuf,
    },
    /// SAC: ORCA demonstrations, pre-training on them, then soft actor-critic.
    Sac {
        /// Training config (TOML; default: the paper's settings).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Where the model goes (actor.bpk, config.toml, record.json); a checkpoint there of the
        /// same config is resumed.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum EmpowermentCommand {
    /// The validity report: each learned estimator against the exact references (sanity scenes, a
    /// sample of test seeds, properties, Monte Carlo noise): report.md, validity.json, figures/.
    Validate {
        /// Report config (TOML; every field has a default: src/experiment/validity.rs).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run episodes with every robot policy on training seeds and store per-human triples.
    Collect {
        /// Estimator config (TOML; default: assets/configs/empowerment.toml's values).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Simulation config (default: CrowdNav's).
        #[arg(long)]
        env: Option<PathBuf>,
        /// Output folder: triples.bin and the configs used.
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Train the source, transition and planning networks on collected triples.
    Train {
        /// Estimator config (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// A folder made by `empowerment collect`.
        #[arg(long)]
        data: PathBuf,
        /// Where the model goes (model.bpk, config.toml, record.json); a checkpoint there of the
        /// same config is resumed.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ScenarioArg {
    Circle,
    Square,
}

/// The simulation config a command runs under and the flags that override it (`eval`, `render`).
#[derive(clap::Args)]
struct SimArgs {
    /// TOML config (default: CrowdNav's, as in assets/configs/crowdnav.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Robot policy (overrides robot.policy): orca, linear, sarl, sac, or onnx:PATH (an ONNX graph,
    /// README "Evaluate your own policy").
    #[arg(long, value_parser = sim_policy_parser)]
    policy: Option<PolicySpec>,
    /// Number of humans, 0..=50 (overrides scenario.humans).
    #[arg(long, allow_negative_numbers = true)]
    humans: Option<i64>,
    /// Scenario (overrides scenario.kind).
    #[arg(long, value_enum)]
    scenario: Option<ScenarioArg>,
    /// Whether humans see the robot (overrides robot.visible).
    #[arg(long, action = clap::ArgAction::Set)]
    visible: Option<bool>,
}

/// `empowernav render`'s flags.
#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    sim: SimArgs,
    /// CrowdNav's test case (seed 1000 + N).
    #[arg(long, default_value_t = 0)]
    case: usize,
    /// A scene file (JSON) instead of the case's scene.
    #[arg(long, conflicts_with_all = ["humans", "scenario", "case"])]
    scene: Option<PathBuf>,
    /// Frame width in pixels, 200..=800.
    #[arg(long, default_value_t = 600)]
    width: u32,
    /// The measure the humans are coloured by: paper, reach or map_exact.
    #[arg(long, default_value = "paper", value_parser = measure_parser)]
    measure: empowernav::empowerment::Measure,
    /// Folder with empowerment/, sarl/, sac/.
    #[arg(long, default_value = "assets/models")]
    models: PathBuf,
    /// The GIF to write.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
struct EvalArgs {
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
    /// Empowerment model folder (default: assets/models/empowerment when it exists).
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
    /// SARL model folder (default: assets/models/sarl), for --policy sarl.
    #[arg(long, default_value = "assets/models/sarl")]
    sarl_model: PathBuf,
    /// SAC model folder (default: assets/models/sac), for --policy sac.
    #[arg(long, default_value = "assets/models/sac")]
    sac_model: PathBuf,
}

/// Refuses an output folder that cannot be written, before any work (nothing is created).
fn check_out(flag: &str, dir: &Path) -> Result<(), CliError> {
    empowernav::store::check_writable_folder(dir).map_err(|e| input(format!("{flag}: {e}")))
}

/// The same for an output file: its folder must be writable and the path not a folder.
fn check_out_file(flag: &str, file: &Path) -> Result<(), CliError> {
    if file.is_dir() {
        return Err(input(format!("{flag} {}: is a folder; name a file", file.display())));
    }
    empowernav::store::check_target(file).map_err(|e| input(format!("{flag}: {e}")))?;
    let dir = file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    check_out(flag, dir)
}

/// `--measure`: one measure's name.
fn measure_parser(value: &str) -> Result<empowernav::empowerment::Measure, String> {
    empowernav::empowerment::Measure::parse(value).ok_or_else(|| {
        let names: Vec<&str> = empowernav::empowerment::Measure::ALL.iter().map(|m| m.name()).collect();
        format!("unknown measure {value:?}: allowed one of {}", names.join(", "))
    })
}

/// `--policy`: a built-in policy's name, or `onnx:PATH`.
fn sim_policy_parser(value: &str) -> Result<PolicySpec, String> {
    PolicySpec::parse(value)
}

/// Loads the ONNX graph `spec` names (checked against the contract) into `models`.
fn load_onnx_into(models: &mut LearnedModels, spec: &PolicySpec, flag: &str) -> Result<(), CliError> {
    models.load_onnx(spec).map_err(|e| input(format!("the ONNX policy ({flag}): {e}")))
}

/// The ONNX graph a config's robot runs (`--policy onnx:PATH` or `robot.onnx_model`).
fn onnx_model_of(config: &Config, models: &mut LearnedModels) -> Result<(), CliError> {
    let spec = PolicySpec {
        kind: config.robot.policy,
        onnx_file: config.robot.onnx_model.as_ref().map(PathBuf::from),
    };
    load_onnx_into(models, &spec, "--policy onnx:PATH or robot.onnx_model")
}

/// The shipped estimator's folder.
const DEFAULT_EMPOWERMENT_MODEL: &str = "assets/models/empowerment";

fn threads_of(threads: Option<usize>) -> Result<usize, CliError> {
    match threads {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => {
            Err(input(format!("--threads {n} is out of range: allowed 1..={MAX_THREADS}")))
        }
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)),
    }
}

/// The estimator `eval` scores with: the named folder (which must load), or the shipped one if
/// present, or none.
fn estimator_of(args: &EvalArgs) -> Result<Option<Arc<Estimator>>, CliError> {
    if args.no_empowerment || !args.measures.paper {
        return Ok(None);
    }
    let (dir, named) = match &args.empowerment_model {
        Some(dir) => (dir.clone(), true),
        None => (PathBuf::from(DEFAULT_EMPOWERMENT_MODEL), false),
    };
    if !named && !dir.join("model.bpk").is_file() {
        eprintln!("note: no empowerment model at {} (train one, see README); not scoring", dir.display());
        return Ok(None);
    }
    Estimator::load(&dir).map(|e| Some(Arc::new(e))).map_err(|e| input(format!("--empowerment-model: {e}")))
}

/// Errors the user can fix (exit 2) or failures of a run (exit 1).
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Run(#[from] anyhow::Error),
}

fn input(e: impl std::fmt::Display) -> CliError {
    CliError::Input(e.to_string())
}

/// The simulation config a command runs under: `--config` (or CrowdNav's) with the flags that
/// override it (`eval` and `render` share them).
fn config_with(args: &SimArgs) -> Result<Config, CliError> {
    let SimArgs { config: path, policy, humans, scenario, visible } = args;
    let mut config = match path {
        Some(path) => Config::load(path).map_err(input)?,
        None => Config::default(),
    };
    if let Some(spec) = policy {
        config.robot.policy = spec.kind;
        if let Some(file) = &spec.onnx_file {
            config.robot.onnx_model = Some(file.display().to_string());
        }
    }
    if let Some(humans) = *humans {
        if !(0..=MAX_HUMANS).contains(&humans) {
            return Err(input(format!("--humans {humans} is out of range: allowed 0..={MAX_HUMANS}")));
        }
        config.scenario.humans = humans;
    }
    if let Some(scenario) = *scenario {
        config.scenario.kind = match scenario {
            ScenarioArg::Circle => ScenarioKind::CircleCrossing,
            ScenarioArg::Square => ScenarioKind::SquareCrossing,
        };
    }
    if let Some(visible) = *visible {
        config.robot.visible = visible;
    }
    Ok(config)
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
    let estimator = estimator_of(args)?;
    let measures = if args.no_empowerment { Measures::NONE } else { args.measures };
    if args.baseline && estimator.is_none() && !measures.exact() {
        return Err(input(
            "--baseline compares empowerment with and without the robot: it needs a measure \
             (drop --no-empowerment, or give --measures / --empowerment-model)",
        ));
    }
    let mut models = LearnedModels::load_for(&[config.robot.policy], &args.sarl_model, &args.sac_model)
        .map_err(|e| {
            let flag =
                if config.robot.policy == RobotPolicyKind::Sarl { "--sarl-model" } else { "--sac-model" };
            input(format!("{flag}: {e}"))
        })?;
    onnx_model_of(&config, &mut models)?;
    // The model files the results depend on, listed in summary.json (a replay checks them).
    use empowernav::store::{CONFIG_FILE, ModelFile};
    let mut paths = Vec::new();
    if estimator.is_some() {
        let dir = args.empowerment_model.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_EMPOWERMENT_MODEL));
        paths.extend([dir.join(empowernav::empowerment::model::WEIGHTS_FILE), dir.join(CONFIG_FILE)]);
    }
    match config.robot.policy {
        RobotPolicyKind::Sarl => paths.extend([
            args.sarl_model.join(empowernav::policy::sarl::WEIGHTS_FILE),
            args.sarl_model.join(CONFIG_FILE),
        ]),
        RobotPolicyKind::Sac => paths.extend([
            args.sac_model.join(empowernav::policy::sac::WEIGHTS_FILE),
            args.sac_model.join(CONFIG_FILE),
        ]),
        RobotPolicyKind::Onnx(_) => paths.extend(config.robot.onnx_model.iter().map(PathBuf::from)),
        _ => {}
    }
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

fn eval(args: &EvalArgs) -> Result<(), CliError> {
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

fn orca_replay(scene: &Path, out: &Path) -> Result<(), CliError> {
    check_out_file("--out", out)?;
    let text = empowernav::config::read_file(scene, empowernav::input::MAX_SCENE_BYTES, "scene file")
        .map_err(input)?;
    let reference: empowernav::orca::replay::Scene = serde_json::from_str(&text)
        .map_err(|e| input(format!("scene {}: not an orca_ref_v1 scene: {e}", scene.display())))?;
    let steps = reference.replay().map_err(input)?;
    let ours = reference.with_steps(steps);
    let json = serde_json::to_string_pretty(&ours).expect("the scene should serialize");
    empowernav::store::write_atomic(out, json.as_bytes())
        .map_err(|e| anyhow::anyhow!("cannot write: {e}"))?;
    eprintln!("wrote {} ({} steps, {} agents)", out.display(), ours.num_steps, ours.num_agents);
    Ok(())
}

fn progress_bar(len: u64, template: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(template)
            .expect("the progress template should parse")
            .progress_chars("=> "),
    );
    bar
}

fn validate(config: Option<&Path>, out: &Path) -> Result<(), CliError> {
    use empowernav::experiment::validity::{ValidityConfig, report, run_validity};
    let config: ValidityConfig = match config {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => ValidityConfig::default(),
    };
    config.validate().map_err(input)?;
    check_out("--out", out)?;
    let validity = run_validity(&config, out).map_err(experiment_error)?;
    print!("{}", report(&validity));
    eprintln!("wrote {}/report.md, validity.json, figures/ in {:.1} s", out.display(), validity.seconds);
    Ok(())
}

fn empowerment(command: &EmpowermentCommand) -> Result<(), CliError> {
    let estimator_config = |path: &Option<PathBuf>| match path {
        Some(p) => EstimatorConfig::load(p).map_err(input),
        None => Ok(EstimatorConfig::default()),
    };
    match command {
        EmpowermentCommand::Validate { config, out } => validate(config.as_deref(), out),
        EmpowermentCommand::Collect { config, env, out, threads } => {
            let est = estimator_config(config)?;
            let env = match env {
                Some(p) => Config::load(p).map_err(input)?,
                None => Config::default(),
            };
            let threads = threads_of(*threads)?;
            check_out("--out", out)?;
            let plan = empowernav::learn::collect::collect_plan(&env, &est);
            let bar = progress_bar(
                plan.len() as u64,
                "collect [{bar:40}] {pos}/{len} episodes ({per_sec}, eta {eta})",
            );
            let start = std::time::Instant::now();
            let triples = empowernav::learn::collect::collect(&env, &est, threads, &|| bar.inc(1));
            bar.finish_and_clear();
            let write = |e: String| CliError::Run(anyhow::anyhow!(e));
            triples.save(&out.join("triples.bin")).map_err(|e| write(e.to_string()))?;
            for (name, text) in [
                ("estimator.toml", toml::to_string(&est).expect("config serializes")),
                ("env.toml", toml::to_string(&env).expect("config serializes")),
            ] {
                empowernav::store::write_text(&out.join(name), &text).map_err(|e| write(e.to_string()))?;
            }
            eprintln!(
                "{} episodes, {} triples in {:.1} s -> {}",
                plan.len(),
                triples.len(),
                start.elapsed().as_secs_f64(),
                out.join("triples.bin").display()
            );
            Ok(())
        }
        EmpowermentCommand::Train { config, data, out } => {
            let mut est = estimator_config(config)?;
            // The humans the triples hold, from the simulation config `collect` ran (its env.toml).
            let env = data.join("env.toml");
            if env.is_file() {
                let env = Config::load(&env).map_err(input)?;
                est.domain = Some(empowernav::empowerment::domain::TrainingDomain::of(&env));
            }
            let triples =
                empowernav::empowerment::data::Triples::load(&data.join("triples.bin")).map_err(input)?;
            if triples.is_empty() {
                return Err(input(format!(
                    "--data {}: triples.bin holds no triples; run `empowernav empowerment collect` first",
                    data.display()
                )));
            }
            if triples.z_dim != est.map.len() {
                return Err(input(format!(
                    "--data {}: maps of {} numbers, but the config's map has {}; collect with the same map",
                    data.display(),
                    triples.z_dim,
                    est.map.len()
                )));
            }
            check_out("--out", out)?;
            let bar = progress_bar(
                est.training.steps as u64,
                "train [{bar:30}] {pos}/{len} steps ({per_sec}, eta {eta}) {msg}",
            );
            // The running bound: an exponential average over about the last 100 steps.
            let mut running_bound: Option<f64> = None;
            let record = empowernav::empowerment::training::train(&est, &triples, out, &mut |step, l| {
                let bound = running_bound.map_or(l.bound, |b| 0.99 * b + 0.01 * l.bound);
                running_bound = Some(bound);
                bar.set_position(step as u64);
                bar.set_message(format!(
                    "L_source {:.3} L_transition {:.4} L_planning {:.3} running bound {bound:.3} nats",
                    l.source, l.transition, l.planning
                ));
            })
            .map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
            bar.finish_and_clear();
            let last = record.history.last().map(|h| h.1).unwrap_or_default();
            eprintln!(
                "trained {} steps on {} triples in {:.1} s{}: L_source {:.3} L_transition {:.4} L_planning {:.3} bound {:.3} nats -> {}",
                record.steps,
                record.triples,
                record.seconds,
                record.resumed_from.map(|s| format!(" (resumed at step {s})")).unwrap_or_default(),
                last.source,
                last.transition,
                last.planning,
                last.bound,
                out.display()
            );
            Ok(())
        }
    }
}

fn train(command: &TrainCommand) -> Result<(), CliError> {
    match command {
        TrainCommand::Sarl { config, out } => train_sarl(config.as_deref(), out),
        TrainCommand::Sac { config, out } => train_sac(config.as_deref(), out),
    }
}

fn train_sarl(config: Option<&Path>, out: &Path) -> Result<(), CliError> {
    use empowernav::config::sarl::SarlTrainingConfig;
    use empowernav::learn::sarl_training::{save_sarl, train_sarl};
    let config: SarlTrainingConfig = match config {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => SarlTrainingConfig::default(),
    };
    config.validate().map_err(input)?;
    check_out("--out", out)?;
    let bar = progress_bar(1, "{msg} [{bar:30}] {pos}/{len} ({per_sec}, eta {eta})");
    let start = std::time::Instant::now();
    let (model, record) = train_sarl(&config, &Config::default(), out, &mut |p| {
        bar.set_length(p.total as u64);
        bar.set_position(p.done as u64);
        let success = p.success_rate.map(|s| format!(" success {s:.2}")).unwrap_or_default();
        let validation = p.validation_success.map(|s| format!(" validation {s:.2}")).unwrap_or_default();
        bar.set_message(format!("{} loss {:.5}{success}{validation}", p.phase, p.loss));
    })
    .map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    bar.finish_and_clear();
    save_sarl(&model, &config, &record, out).map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    let resumed = record.resumed_from.map(|e| format!(" (resumed at episode {e})")).unwrap_or_default();
    eprintln!("trained SARL in {:.1} s{resumed} -> {}", start.elapsed().as_secs_f64(), out.display());
    Ok(())
}

fn train_sac(config: Option<&Path>, out: &Path) -> Result<(), CliError> {
    use empowernav::config::sac::SacTrainingConfig;
    use empowernav::learn::sac_training::{save_sac, train_sac};
    let config: SacTrainingConfig = match config {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => SacTrainingConfig::default(),
    };
    config.validate().map_err(input)?;
    check_out("--out", out)?;
    let bar = progress_bar(1, "{msg} [{bar:30}] {pos}/{len} ({per_sec}, eta {eta})");
    let (actor, record) = train_sac(&config, &Config::default(), out, &mut |p| {
        bar.set_length(p.total as u64);
        bar.set_position(p.done as u64);
        let success = p.success_rate.map(|s| format!(" success {s:.2}")).unwrap_or_default();
        let validation = p.validation_success.map(|s| format!(" validation {s:.2}")).unwrap_or_default();
        bar.set_message(format!(
            "{} critic {:.4} actor {:.4} alpha {:.4}{success}{validation}",
            p.phase, p.critic_loss, p.actor_loss, p.alpha
        ));
    })
    .map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    bar.finish_and_clear();
    save_sac(&actor, &config, &record, out).map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    let resumed = record.resumed_from.map(|e| format!(" (resumed at episode {e})")).unwrap_or_default();
    eprintln!("trained SAC in {:.1} s{resumed} -> {}", record.seconds, out.display());
    Ok(())
}

/// `--where COLUMN=VALUE`.
fn parse_where(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((c, v)) if !c.trim().is_empty() => Ok((c.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("{s}: expected COLUMN=VALUE (e.g. visible=false)")),
    }
}

fn stats(
    file: &Path,
    group: &str,
    value: &str,
    filter: &[(String, String)],
    json: Option<&Path>,
) -> Result<(), CliError> {
    if let Some(path) = json {
        check_out_file("--json", path)?;
    }
    use empowernav::stats::report::{GroupedData, StatsReport};
    let text = read_csv(file)?;
    let data = GroupedData::from_csv_where(&text, group, value, filter)
        .map_err(|e| input(format!("{}: {e}", file.display())))?;
    let report = StatsReport::compute(&data);
    print!("{}", report.table());
    write_json(json, &report)
}

/// A CSV to read (a regular file, at most 1 GiB).
fn read_csv(file: &Path) -> Result<String, CliError> {
    empowernav::input::read_input_text(file, empowernav::input::MAX_CSV_BYTES, "CSV file").map_err(input)
}

/// Writes a report as JSON (atomically) when `--json` named a file.
fn write_json(json: Option<&Path>, report: &impl serde::Serialize) -> Result<(), CliError> {
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(report).expect("the report serializes") + "\n";
        empowernav::store::write_atomic(path, text.as_bytes())
            .map_err(|e| anyhow::anyhow!("cannot write: {e}"))?;
    }
    Ok(())
}

fn paired_stats(
    file: &Path,
    group: &str,
    value: &str,
    block: &str,
    zero_method: empowernav::stats::ZeroMethod,
    filter: &[(String, String)],
    json: Option<&Path>,
) -> Result<(), CliError> {
    if let Some(path) = json {
        check_out_file("--json", path)?;
    }
    use empowernav::stats::report::{BlockedData, PairedReport};
    let text = read_csv(file)?;
    let data = BlockedData::from_csv_where(&text, group, value, block, filter)
        .map_err(|e| input(format!("{}: {e}", file.display())))?;
    let report = PairedReport::compute(&data, zero_method);
    // Two groups (a policy against a baseline, seed by seed): the median paired difference with
    // its bootstrap interval too (1000 resamples: 10^6 rows in seconds, `bench --only stats`).
    // With more groups the intervals are the experiment's: every pair's resamples take minutes.
    if data.groups.len() != 2 {
        print!("{}", report.table());
        return write_json(json, &report);
    }
    let (resamples, seed, level) = (1000, 7, 0.95);
    let differences = empowernav::stats::report::PairedDifferences::compute(&data, resamples, seed, level);
    print!("{}{}", report.table(), differences.table());
    #[derive(serde::Serialize)]
    struct Paired<'a> {
        #[serde(flatten)]
        report: &'a PairedReport,
        paired_differences: &'a empowernav::stats::report::PairedDifferences,
        bootstrap: serde_json::Value,
    }
    let bootstrap = serde_json::json!({"resamples": resamples, "seed": seed, "level": level});
    write_json(json, &Paired { report: &report, paired_differences: &differences, bootstrap })
}

/// One progress bar per stage.
struct StageBars(std::sync::Mutex<Option<indicatif::ProgressBar>>);

impl empowernav::experiment::ExperimentProgress for StageBars {
    fn stage(&self, name: &str, total: u64) {
        let mut current = self.0.lock().expect("the bar is not poisoned");
        if let Some(bar) = current.take() {
            bar.finish();
        }
        let bar = progress_bar(total, "{msg:12} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})");
        bar.set_message(name.to_string());
        *current = Some(bar);
    }

    fn tick(&self) {
        if let Some(bar) = self.0.lock().expect("the bar is not poisoned").as_ref() {
            bar.inc(1);
        }
    }
}

fn experiment(
    config_path: Option<&Path>,
    out: &Path,
    resume: bool,
    shard: Option<empowernav::experiment::Shard>,
    measures: Option<Measures>,
) -> Result<(), CliError> {
    use empowernav::experiment::{ExperimentConfig, run_experiment};
    let mut config: ExperimentConfig = match config_path {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => ExperimentConfig::default(),
    };
    if let Some(m) = measures {
        config.measures = m.list();
    }
    check_out("--out", out)?;
    let start = std::time::Instant::now();
    let bars = StageBars(std::sync::Mutex::new(None));
    let timings =
        run_experiment(&config, config_path, out, resume, shard, &bars).map_err(experiment_error)?;
    finish_stages(&bars, &timings);
    match shard {
        Some(shard) => println!(
            "shard {shard} done in {:.1} s -> {} (gather all with `empowernav experiment merge`)",
            start.elapsed().as_secs_f64(),
            out.display()
        ),
        None => {
            println!(
                "experiment done in {:.1} s -> {}/report.md",
                start.elapsed().as_secs_f64(),
                out.display()
            )
        }
    }
    Ok(())
}

fn merge(slices: &[PathBuf], out: &Path) -> Result<(), CliError> {
    check_out("--out", out)?;
    let start = std::time::Instant::now();
    let bars = StageBars(std::sync::Mutex::new(None));
    let timings = empowernav::experiment::merge_slices(slices, out, &bars).map_err(experiment_error)?;
    finish_stages(&bars, &timings);
    println!(
        "merged {} slices in {:.1} s -> {}/report.md",
        slices.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// Bad configs, models, slices and stage files are the user's to fix (exit 2); the rest failed.
fn experiment_error(e: empowernav::experiment::ExperimentError) -> CliError {
    use empowernav::experiment::ExperimentError as E;
    match e {
        E::Config(_) | E::Model(_) | E::Stage(_) | E::Input(_) => input(e),
        // A folder holding other results, or an output path that is no regular file: the user's.
        E::Store(
            empowernav::store::StoreError::ForeignFolder { .. }
            | empowernav::store::StoreError::NotARegularFile(_),
        ) => input(e),
        other => CliError::Run(other.into()),
    }
}

/// Clears the bars and prints each stage's time (and its parts').
fn finish_stages(bars: &StageBars, timings: &[empowernav::experiment::StageTiming]) {
    if let Some(bar) = bars.0.lock().expect("the bar is not poisoned").take() {
        bar.finish_and_clear();
    }
    for t in timings {
        if t.skipped {
            println!("stage {:<12} skipped (done, --resume)", t.name);
        } else {
            println!("stage {:<12} {:>8.1} s", t.name, t.seconds);
            for (part, seconds) in &t.parts {
                println!("  {part:<16} {seconds:>8.1} s");
            }
        }
    }
}

/// `empowernav export-onnx --policy sac --out sac.onnx`.
fn export_onnx(policy: &str, model: &Path, out: &Path) -> Result<(), CliError> {
    check_out_file("--out", out)?;
    let (m, bytes) = if policy == "example" {
        let m = empowernav::config::sac::SacNetworkConfig::default().humans_observed;
        (m, empowernav::policy::onnx_policy::straight_example(m).encode())
    } else {
        let (actor, config) =
            empowernav::policy::sac::load_sac(model).map_err(|e| input(format!("--model: {e}")))?;
        let m = config.network.humans_observed;
        (m, empowernav::policy::sac::actor_onnx(&actor, m).encode())
    };
    // The file is run once before it is written: what is written is a graph that runs.
    let run =
        empowernav::onnx::Runnable::from_bytes(&bytes).map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    // A write that fails (a full disk) is a failure of the machine: exit 1, as everywhere.
    empowernav::store::write_atomic(out, &bytes)
        .map_err(|e| CliError::Run(anyhow::anyhow!("cannot write: {e}")))?;
    eprintln!(
        "{policy} ({m} humans observed) -> {}: {} bytes, input observation [batch, {}], output action [batch, {}]",
        out.display(),
        bytes.len(),
        run.input_width,
        run.output_width
    );
    Ok(())
}

fn render(args: &RenderArgs) -> Result<(), CliError> {
    use empowernav::experiment::render::{WIDTH_RANGE, render_episode, write_gif};
    // Every input is checked before the episode runs.
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&args.width) {
        return Err(input(format!(
            "--width {} is out of range: allowed {}..={} pixels",
            args.width, WIDTH_RANGE.0, WIDTH_RANGE.1
        )));
    }
    check_out_file("--out", &args.out)?;
    let mut config = config_with(&args.sim)?;
    let scene = match &args.scene {
        Some(path) => {
            empowernav::config::scene::load_scene(path).map_err(|e| input(format!("--scene: {e}")))?
        }
        None => {
            let cases = SeedSpec::CrowdNavTest;
            // checked: --case 18446744073709551615 + 1 would wrap to 0 and pass.
            if args.case.checked_add(1).is_none_or(|n| cases.check(n).is_err()) {
                return Err(input(format!(
                    "--case {} is out of range: allowed 0..={}",
                    args.case,
                    cases.capacity() - 1
                )));
            }
            config.validate().map_err(input)?;
            empowernav::scenario::generate(&config.scenario_spec(), cases.seed(args.case))
                .map_err(|e| input(format!("--case {}: {e}", args.case)))?
        }
    };
    config.scenario.humans = scene.humans.len() as i64;
    config.validate().map_err(input)?;
    let mut live = empowernav::live::LiveModels::load(&args.models);
    onnx_model_of(&config, &mut live.models)?;
    if let Some(problem) = live.problem(config.robot.policy) {
        return Err(input(format!("--models {}: {problem}", args.models.display())));
    }
    let start = std::time::Instant::now();
    let rendered =
        render_episode(&config, &scene, &live.models, live.estimator.clone(), args.width, args.measure)
            .map_err(|e| match e {
                // The case the user named (render_episode sees a scene).
                empowernav::experiment::ExperimentError::Eval(EvalError::Policy {
                    policy,
                    seed,
                    step,
                    why,
                    ..
                }) if args.scene.is_none() => {
                    CliError::Run(EvalError::Policy { policy, case: args.case, seed, step, why }.into())
                }
                e => CliError::Run(e.into()),
            })?;
    write_gif(&args.out, &rendered).map_err(|e| CliError::Run(e.into()))?;
    eprintln!(
        "{} ({} steps, {}): {} frames, {} bytes in {:.1} s -> {}",
        config.robot.policy.name(),
        rendered.steps,
        rendered.outcome,
        rendered.frames,
        rendered.gif.len(),
        start.elapsed().as_secs_f64(),
        args.out.display()
    );
    if let Some(p) = &live.empowerment_problem {
        eprintln!("note: {p} (humans drawn grey)");
    }
    Ok(())
}

/// What the visualiser opens on.
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
struct GuiStart {
    select: Option<usize>,
    compare: Option<Vec<empowernav::live::compare::PaneRobot>>,
    seed: Option<u32>,
    /// A results folder and the index of the row to open.
    replay: Option<(PathBuf, usize)>,
    control: Option<usize>,
    lesson: Option<usize>,
    link: Option<empowernav::live::link::Link>,
    scene: Option<empowernav::scenario::Scene>,
    policy: Option<RobotPolicyKind>,
    onnx: Vec<(empowernav::config::OnnxName, empowernav::policy::onnx_policy::OnnxModel)>,
}

/// `gui --replay DIR [--policy P] [--case N]`: the folder read, its models checked against
/// `--models`, the row found and re-simulated to the same outcome, time and Mean Empowerment.
/// An `eval --policy onnx:PATH` folder's graph is read from the path its config names, unless
/// `--policy onnx:PATH` names it here (it is loaded into `onnx`, for the window too).
fn replay_row(
    dir: &Path,
    models_dir: &Path,
    policy: Option<&PolicySpec>,
    case: Option<usize>,
    onnx: &mut LearnedModels,
) -> Result<usize, CliError> {
    use empowernav::live::replay::ResultsFolder;
    let folder = ResultsFolder::load(dir).map_err(|e| input(format!("--replay: {e}")))?;
    let onnx_file: Vec<&Path> = policy.and_then(|p| p.onnx_file.as_deref()).into_iter().collect();
    folder.check_models(models_dir, &onnx_file).map_err(|e| input(format!("--replay: {e}")))?;
    let row = folder.find(policy.map(|p| p.kind), case, None).map_err(|e| input(format!("--replay: {e}")))?;
    if onnx.onnx_model_of_kind(row.policy).is_none() {
        onnx_model_of(&folder.config, onnx).map_err(|e| input(format!("--replay: {e}")))?;
    }
    let mut live = empowernav::live::LiveModels::load(models_dir);
    live.models.onnx = onnx.onnx.clone();
    folder.replay(row, &live.models, live.estimator.clone()).map_err(|e| input(format!("--replay: {e}")))?;
    Ok(folder.rows.iter().position(|r| r == row).expect("the row is the folder's"))
}

/// `WIDTHxHEIGHT` in 200..=8000 pixels each.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s}: expected WIDTHxHEIGHT, each in 200..=8000 (e.g. 900x600)");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(200..=8000).contains(&w) || !(200..=8000).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Whether a window can open here.
fn has_display() -> bool {
    cfg!(not(target_os = "linux"))
        || std::env::var_os("DISPLAY").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
}

/// `empowernav` alone: the visualiser, or the paper's experiment where no window can open.
fn default_job() -> Result<(), CliError> {
    if cfg!(feature = "gui") && has_display() {
        let start = GuiStart {
            select: None,
            compare: None,
            seed: None,
            replay: None,
            control: None,
            lesson: None,
            link: None,
            scene: None,
            policy: None,
            onnx: Vec::new(),
        };
        return gui(Path::new("assets/models"), None, 0, start, None);
    }
    let config = Path::new("assets/configs/paper.toml");
    if !config.is_file() {
        let here = std::env::current_dir().map(|d| d.display().to_string()).unwrap_or_else(|_| "here".into());
        return Err(input(format!(
            "no {} under {here}: run `empowernav` from the EmpowerNav repository's folder (it reads \
             assets/configs and assets/models), or name them: `empowernav experiment --config FILE --out DIR`",
            config.display()
        )));
    }
    eprintln!("no display (or built without `gui`): running the paper's experiment instead");
    experiment(Some(config), Path::new("results/paper"), true, None, None)?;
    eprintln!(
        "the report: results/paper/report.md; the visualiser: `cargo run --release` where a display is \
         (or `web/setup.sh && web/serve.sh` for the browser version)"
    );
    Ok(())
}

#[cfg(feature = "gui")]
fn gui(
    models: &Path,
    screenshot: Option<&Path>,
    frames: u32,
    start: GuiStart,
    resize_to: Option<(u32, u32)>,
) -> Result<(), CliError> {
    let capture = screenshot.map(|path| empowernav::gui::CaptureRequest {
        path: path.to_path_buf(),
        frames: frames.max(1),
        resize_to,
    });
    // Without a display bevy's window loop panics ("Failed to build event loop"): say what is
    // missing instead.
    if !has_display() {
        return Err(input(
            "gui needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set. Run it in a desktop session \
             (with a Vulkan, Metal or DX12 driver; on Linux e.g. mesa-vulkan-drivers), or headless under \
             `xvfb-run empowernav gui ...`; `empowernav` alone runs the experiment where there is no display",
        ));
    }
    let GuiStart { select, compare, seed, replay, control, lesson, link, scene, policy, onnx } = start;
    empowernav::gui::run(empowernav::gui::GuiOptions {
        models_dir: models.to_path_buf(),
        capture,
        select,
        compare,
        seed,
        replay,
        control,
        lesson,
        link,
        link_notices: Vec::new(),
        scene,
        policy,
        onnx,
    });
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn gui(
    _models: &Path,
    _screenshot: Option<&Path>,
    _frames: u32,
    _start: GuiStart,
    _resize: Option<(u32, u32)>,
) -> Result<(), CliError> {
    Err(input("this build has no visualiser: build with the `gui` feature (the default)"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => default_job(),
        Some(command) => run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            match e {
                CliError::Input(_) => ExitCode::from(2),
                CliError::Run(_) => ExitCode::from(1),
            }
        }
    }
}

fn run(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Gui {
            models,
            screenshot,
            frames,
            select,
            resize,
            compare,
            seed,
            replay,
            policy,
            case,
            control,
            lesson,
            link,
            scene,
        } => {
            // A link or scene file that is not allowed is refused before any window opens.
            let link = match link {
                Some(query) => {
                    let (link, notices) = empowernav::live::link::parse_query(query);
                    if !notices.is_empty() {
                        return Err(input(format!("--link: {}", notices.join("; "))));
                    }
                    Some(link)
                }
                None => None,
            };
            let scene = match scene {
                Some(path) => Some(
                    empowernav::config::scene::load_scene(path)
                        .map_err(|e| input(format!("--scene: {e}")))?,
                ),
                None => None,
            };
            // An ONNX file that does not load, or a folder that cannot be replayed, is refused
            // before any window opens.
            let mut onnx = LearnedModels::default();
            if let Some(spec) = policy {
                load_onnx_into(&mut onnx, spec, "--policy onnx:PATH")?;
            }
            // A link may name only the ONNX policies loaded (the one of --policy onnx:PATH).
            if let Some(link) = &link {
                let panes = link.compare.iter().flatten().filter_map(|p| match p {
                    empowernav::live::compare::PaneRobot::Policy(k) => Some(*k),
                    _ => None,
                });
                for kind in link.policy.into_iter().chain(panes) {
                    if let RobotPolicyKind::Onnx(name) = kind
                        && onnx.onnx_model(name).is_none()
                    {
                        return Err(input(format!(
                            "--link: {} is not loaded; add --policy onnx:PATH for its file",
                            name.as_str()
                        )));
                    }
                }
            }
            let replay = match replay {
                Some(dir) => Some((dir.clone(), replay_row(dir, models, policy.as_ref(), *case, &mut onnx)?)),
                None => None,
            };
            let start = GuiStart {
                select: select.or(*control),
                compare: compare.clone(),
                seed: *seed,
                replay,
                control: *control,
                lesson: lesson.map(usize::from),
                link,
                scene,
                policy: policy.as_ref().map(|p| p.kind),
                onnx: onnx.onnx,
            };
            gui(models, screenshot.as_deref(), *frames, start, *resize)
        }
        Command::Eval(args) => eval(args),
        Command::OrcaReplay { scene, out } => orca_replay(scene, out),
        Command::Empowerment(command) => empowerment(command),
        Command::Train(command) => train(command),
        Command::Stats { file, group, value, json, block, zero_method, filter } => {
            let zero_method = empowernav::stats::ZeroMethod::parse(zero_method).expect("clap checked it");
            match block {
                Some(block) => paired_stats(file, group, value, block, zero_method, filter, json.as_deref()),
                None => stats(file, group, value, filter, json.as_deref()),
            }
        }
        Command::Experiment { merge: Some(ExperimentCommand::Merge { slices, out }), .. } => {
            merge(slices, out)
        }
        Command::Experiment { config, out, resume, shard, measures, merge: None } => {
            let out = out.as_deref().expect("clap requires --out");
            experiment(config.as_deref(), out, *resume, *shard, *measures)
        }
        Command::Render(args) => render(args),
        Command::ExportOnnx { policy, model, out } => export_onnx(policy, model, out),
        Command::Bench { seconds, only } => {
            if !(seconds.is_finite() && (0.01..=3600.0).contains(seconds)) {
                return Err(input(format!("--seconds {seconds} is out of range: allowed 0.01..=3600")));
            }
            empowernav::bench::run(*seconds, only.as_deref());
            Ok(())
        }
    }
}
