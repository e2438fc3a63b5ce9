//! `empowernav train sarl|sac`: the learned robot policies, trained by the project's own loops.

use std::path::{Path, PathBuf};

use empowernav::config::Config;

use super::{CliError, check_out, input, progress_bar};

#[derive(clap::Subcommand)]
pub enum TrainCommand {
    /// SARL: imitation learning from ORCA, then value-based reinforcement learning.
    Sarl {
        /// Training config (TOML; default: CrowdNav's settings).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Where the model goes (model.bpk, config.toml).
        #[arg(long)]
        out: PathBuf,
    },
    /// SARL-E: SARL trained with the humans' empowerment (the config's `[empowerment]`: SCR's
    /// value target or a reward term); `--sweep` trains the config's `[sweep]` weights at their
    /// reduced budget and measures each on validation seeds (the trade-off curve).
    #[command(name = "sarl-e")]
    SarlE {
        /// Training config (TOML with an `[empowerment]` table; assets/configs/sarl-e.toml).
        #[arg(long)]
        config: PathBuf,
        /// Where the model goes (with --sweep: the sweep's folder).
        #[arg(long)]
        out: PathBuf,
        /// Train and measure the config's `[sweep]` points instead of one model.
        #[arg(long)]
        sweep: bool,
        /// With --sweep: only the I-th of N disjoint slices of the points (1-based); `train
        /// sarl-e-merge` gathers them.
        #[arg(long, value_name = "I/N", requires = "sweep", value_parser = empowernav::experiment::Shard::parse)]
        shard: Option<empowernav::experiment::Shard>,
    },
    /// The trade-off curve from every point of a sharded `train sarl-e --sweep` (each point
    /// checked to be this config's).
    #[command(name = "sarl-e-merge")]
    SarlEMerge {
        /// The sweep's config (the one each slice ran).
        #[arg(long)]
        config: PathBuf,
        /// The sweep's folder (the slices' shared --out).
        #[arg(long)]
        out: PathBuf,
    },
    /// Two SARL-E models on the same validation seeds (never the test seeds), both settings, and
    /// the paired test of each measure's cost: which to ship.
    #[command(name = "sarl-e-pick")]
    SarlEPick {
        /// The first model folder.
        a: PathBuf,
        /// The second model folder.
        b: PathBuf,
        /// Validation seeds, 1..=10000.
        #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        episodes: u64,
        /// The JSON report.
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

impl TrainCommand {
    pub fn run(&self) -> Result<(), CliError> {
        match self {
            Self::Sarl { config, out } => train_sarl(config.as_deref(), out),
            Self::SarlE { config, out, sweep: false, .. } => {
                let parsed = read_sarl_config(Some(config))?;
                if parsed.empowerment.is_none() {
                    return Err(input(format!(
                        "{}: [empowerment] is missing: allowed a table with form (target or reward), measure \
                         and weight (SARL-E trains with the humans' empowerment)",
                        config.display()
                    )));
                }
                train_sarl(Some(config), out)
            }
            Self::SarlE { config, out, sweep: true, shard } => super::sweep::run(config, out, *shard),
            Self::SarlEMerge { config, out } => super::sweep::merge(config, out),
            Self::SarlEPick { a, b, episodes, out } => super::sweep::pick(a, b, *episodes as usize, out),
            Self::Sac { config, out } => train_sac(config.as_deref(), out),
        }
    }
}

/// A SARL training config (default: CrowdNav's), every field checked.
pub fn read_sarl_config(
    config: Option<&Path>,
) -> Result<empowernav::config::sarl::SarlTrainingConfig, CliError> {
    use empowernav::config::sarl::SarlTrainingConfig;
    let config: SarlTrainingConfig = match config {
        Some(p) => empowernav::config::load_toml(p, empowernav::config::parse_toml).map_err(input)?,
        None => SarlTrainingConfig::default(),
    };
    config.validate().map_err(input)?;
    Ok(config)
}

fn train_sarl(config: Option<&Path>, out: &Path) -> Result<(), CliError> {
    use empowernav::learn::sarl_training::{save_sarl, train_sarl};
    let config = read_sarl_config(config)?;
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
