//! The command line: one file per command (its clap flags and its runner); here the command
//! list, the typed error and exit codes, and what several commands share (the simulation flags,
//! output checks, progress bars).

mod bench;
mod empowerment;
mod eval;
mod experiment;
mod export_onnx;
mod gui;
mod orca_replay;
mod render;
mod stats;
mod sweep;
mod train;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use empowernav::config::{Config, MAX_HUMANS, PolicySpec};
use empowernav::experiment::eval::MAX_THREADS;
use empowernav::policy::LearnedModels;
use empowernav::scenario::ScenarioKind;

pub use gui::default_job;

#[derive(Parser)]
#[command(name = "empowernav", version, about = "Human empowerment for socially conscious navigation")]
pub struct Cli {
    /// Without a command: the visualiser where there is a display, else the paper's experiment.
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
    /// The interactive visualiser (needs the `gui` feature and a display).
    Gui(gui::GuiArgs),
    /// Run seeded episodes of one robot policy and print CrowdNav's summary.
    Eval(eval::EvalArgs),
    /// Replay an RVO2 reference scene (orca_ref_v1) with our ORCA and write our trajectory.
    OrcaReplay(orca_replay::OrcaReplayArgs),
    /// Train a learned robot policy.
    #[command(subcommand)]
    Train(train::TrainCommand),
    /// Human empowerment: collect training data, train the estimator.
    #[command(subcommand)]
    Empowerment(empowerment::EmpowermentCommand),
    /// Shapiro-Wilk per group, Kruskal-Wallis and Dunn's test on a CSV column grouped by another;
    /// with --block, the paired tests (Friedman, Kendall's W, Nemenyi, Conover, Wilcoxon).
    Stats(stats::StatsArgs),
    /// The paper's experiment: every policy under each visibility setting on the same seeds, each
    /// seed's no-robot baseline, the crowd-size sweep, statistics, figures and report.md.
    Experiment(experiment::ExperimentArgs),
    /// One episode as an animated GIF, drawn as the visualiser draws it (one frame per step).
    Render(render::RenderArgs),
    /// Write the shipped SAC actor as an ONNX graph: the policy contract of "Evaluate your own
    /// policy" (input [batch, 5 + 7 m], output [batch, 2]), checked by running it before writing.
    ExportOnnx(export_onnx::ExportOnnxArgs),
    /// Measure speed: episodes/s and one ORCA step.
    Bench(bench::BenchArgs),
}

impl Command {
    pub fn run(&self) -> Result<(), CliError> {
        match self {
            Self::Gui(args) => args.run(),
            Self::Eval(args) => eval::eval(args),
            Self::OrcaReplay(args) => args.run(),
            Self::Empowerment(command) => command.run(),
            Self::Train(command) => command.run(),
            Self::Stats(args) => args.run(),
            Self::Experiment(args) => args.run(),
            Self::Render(args) => render::render(args),
            Self::ExportOnnx(args) => args.run(),
            Self::Bench(args) => args.run(),
        }
    }
}

/// Errors the user can fix (exit 2) or failures of a run (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Run(#[from] anyhow::Error),
}

fn input(e: impl std::fmt::Display) -> CliError {
    CliError::Input(e.to_string())
}

/// `--scenario NAME`: a short or full scenario name; an unknown one is refused with the list.
fn scenario_parser(name: &str) -> Result<ScenarioKind, String> {
    ScenarioKind::parse(name)
        .ok_or_else(|| format!("`{name}` is not a scenario: allowed {}", ScenarioKind::allowed()))
}

/// The simulation config a command runs under and the flags that override it (`eval`, `render`).
#[derive(clap::Args)]
struct SimArgs {
    /// TOML config (default: CrowdNav's, as in assets/configs/crowdnav.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Robot policy (overrides robot.policy): orca, linear, a learned one (sarl, sac, sarl-walls, sac-walls, sarl-e), or
    /// onnx:PATH (an ONNX graph, README "Evaluate your own policy").
    #[arg(long, value_parser = policy_parser)]
    policy: Option<PolicySpec>,
    /// Number of humans, 0..=50 (overrides scenario.humans).
    #[arg(long, allow_negative_numbers = true)]
    humans: Option<i64>,
    /// Scenario (overrides scenario.kind): circle, square, or one with walls (doorway, hallway,
    /// intersection, blind_corner, entering_room, ..., pillars; README "Scenarios").
    #[arg(long, value_parser = scenario_parser)]
    scenario: Option<ScenarioKind>,
    /// Whether humans see the robot (overrides robot.visible).
    #[arg(long, action = clap::ArgAction::Set)]
    visible: Option<bool>,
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
        config.scenario.kind = scenario;
    }
    if let Some(visible) = *visible {
        config.robot.visible = visible;
    }
    Ok(config)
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
    empowernav::empowerment::Measure::parse_reported(value)
}

/// `--policy`: a policy the registry knows (`empowernav::policy::registry`), or `onnx:PATH`.
fn policy_parser(value: &str) -> Result<PolicySpec, String> {
    let spec = PolicySpec::parse(value)?;
    empowernav::policy::registry::check(spec.kind)?;
    Ok(spec)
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

fn threads_of(threads: Option<usize>) -> Result<usize, CliError> {
    match threads {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => {
            Err(input(format!("--threads {n} is out of range: allowed 1..={MAX_THREADS}")))
        }
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)),
    }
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
