//! `empowernav experiment` (and `experiment merge`): the paper's experiment, whole or as one of
//! N slices, with a progress bar per stage.

use std::path::{Path, PathBuf};

use empowernav::empowerment::Measures;

use super::{CliError, check_out, input, progress_bar};

/// `empowernav experiment`'s flags.
#[derive(clap::Args)]
#[command(subcommand_negates_reqs = true, args_conflicts_with_subcommands = true)]
pub struct ExperimentArgs {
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
    /// Worker threads, 1..=1024 (overrides the config's `threads`; default: SLURM_CPUS_PER_TASK
    /// where Slurm sets it, else the config's, whose 0 means every core). Results do not depend
    /// on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    threads: Option<u64>,
    #[command(subcommand)]
    merge: Option<ExperimentCommand>,
}

impl ExperimentArgs {
    pub fn run(&self) -> Result<(), CliError> {
        match &self.merge {
            Some(ExperimentCommand::Merge { slices, out }) => merge(slices, out),
            None => {
                let out = self.out.as_deref().ok_or_else(|| input("--out is required"))?;
                let threads = match self.threads {
                    Some(n) => Some(n as usize),
                    None => slurm_cpus()?,
                };
                experiment(self.config.as_deref(), out, self.resume, self.shard, self.measures, threads)
            }
        }
    }
}

/// The cores Slurm gave the task (`--cpus-per-task`), where it runs under Slurm; a value that is
/// not a count in 1..=1024 is refused, naming the variable.
fn slurm_cpus() -> Result<Option<usize>, CliError> {
    let Ok(value) = std::env::var("SLURM_CPUS_PER_TASK") else { return Ok(None) };
    match value.trim().parse::<usize>() {
        Ok(n) if (1..=1024).contains(&n) => Ok(Some(n)),
        _ => Err(input(format!(
            "SLURM_CPUS_PER_TASK={value:?} is not a core count: allowed 1..=1024 (or give --threads)"
        ))),
    }
}

#[derive(clap::Subcommand)]
pub enum ExperimentCommand {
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

pub fn experiment(
    config_path: Option<&Path>,
    out: &Path,
    resume: bool,
    shard: Option<empowernav::experiment::Shard>,
    measures: Option<Measures>,
    threads: Option<usize>,
) -> Result<(), CliError> {
    use empowernav::experiment::{ExperimentConfig, run_experiment};
    let mut config: ExperimentConfig = match config_path {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => ExperimentConfig::default(),
    };
    if let Some(m) = measures {
        config.measures = m.list();
    }
    config.workers = threads;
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
pub fn experiment_error(e: empowernav::experiment::ExperimentError) -> CliError {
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
