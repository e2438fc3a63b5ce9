//! `empowernav empowerment validate|collect|train`: the estimator's data, its training, and the
//! validity report against the exact references.

use std::path::{Path, PathBuf};

use empowernav::config::Config;
use empowernav::empowerment::EstimatorConfig;

use super::{CliError, check_out, experiment::experiment_error, input, progress_bar, threads_of};

#[derive(clap::Subcommand)]
pub enum EmpowermentCommand {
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

impl EmpowermentCommand {
    pub fn run(&self) -> Result<(), CliError> {
        empowerment(self)
    }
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
