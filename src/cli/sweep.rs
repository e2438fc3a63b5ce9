//! `train sarl-e --sweep`, `train sarl-e-merge` and `train sarl-e-pick`: the trade-off curve of
//! the empowerment-aware SARL (issue 27) and the paired choice between two trained models.
//!
//! A sweep trains the config's `[sweep]` weights at the reduced budget, each into
//! `OUT/points/weight-W/` (a model folder, resumed as training resumes, and `point.json`: the
//! point's config and its intervals on validation seeds, both settings), then writes
//! `OUT/sweep.csv` and `OUT/figures/sweep.{png,svg}`. With `--shard I/N` a run does every N-th
//! point only and writes no curve; `train sarl-e-merge` draws it once every point is there, and
//! refuses a point that another config made or that is missing, naming it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use empowernav::config::sarl::SarlTrainingConfig;
use empowernav::config::{Config, LearnedName, RobotPolicyKind};
use empowernav::empowerment::Estimator;
use empowernav::experiment::Shard;
use empowernav::experiment::tradeoff::{self, Measured, Point};
use empowernav::policy::LearnedModels;
use empowernav::policy::registry::ModelDirs;
use serde::{Deserialize, Serialize};

use super::train::read_sarl_config;
use super::{CliError, check_out, input};

/// What a point's folder holds beside its model: the config it was trained with and measured.
#[derive(Serialize, Deserialize)]
struct PointFile {
    config: SarlTrainingConfig,
    points: Vec<Point>,
}

const POINT_FILE: &str = "point.json";

fn run_error(e: impl std::fmt::Display) -> CliError {
    CliError::Run(anyhow::anyhow!("{e}"))
}

/// The config and weights of a sweep config (its `[empowerment]` and `[sweep]` tables).
fn sweep_of(path: &Path) -> Result<(SarlTrainingConfig, Vec<f64>), CliError> {
    let config = read_sarl_config(Some(path))?;
    let weights = match (&config.empowerment, &config.sweep) {
        (Some(_), Some(sweep)) => sweep.weights.clone(),
        _ => {
            return Err(input(format!(
                "{}: a sweep needs [empowerment] and [sweep] tables (weights, imitation_episodes, \
                 episodes, validation_episodes)",
                path.display()
            )));
        }
    };
    Ok((config, weights))
}

/// The config a point trains with: the weight, the sweep's budget, no periodic validation.
fn point_config(config: &SarlTrainingConfig, weight: f64) -> SarlTrainingConfig {
    let sweep = config.sweep.as_ref().expect("checked by sweep_of");
    let mut c = config.clone();
    c.sweep = None;
    if let Some(term) = &mut c.empowerment {
        term.weight = weight;
    }
    c.imitation.episodes = sweep.imitation_episodes;
    c.reinforcement.episodes = sweep.episodes;
    c.reinforcement.epsilon_decay = c.reinforcement.epsilon_decay.min(sweep.episodes.max(1));
    c.reinforcement.validate_every = 0;
    c
}

fn point_dir(out: &Path, weight: f64) -> PathBuf {
    out.join("points").join(format!("weight-{weight}"))
}

/// The paper estimator the costs are measured with, where it is shipped (else the exact
/// measures alone).
fn paper_estimator() -> Result<Option<Arc<Estimator>>, CliError> {
    let dir = Path::new("assets/models").join(empowernav::empowerment::inference::PAPER_FOLDER);
    if !dir.join("model.bpk").is_file() {
        return Ok(None);
    }
    Estimator::load(&dir).map(|e| Some(Arc::new(e))).map_err(|e| input(format!("{}: {e}", dir.display())))
}

/// A SARL-E model folder measured on `episodes` validation seeds in `visible`'s setting.
fn measure_model(
    dir: &Path,
    visible: bool,
    episodes: usize,
    estimator: Option<Arc<Estimator>>,
) -> Result<Measured, CliError> {
    let kind = RobotPolicyKind::Learned(LearnedName::new("sarl-e").map_err(run_error)?);
    let mut dirs = ModelDirs::default();
    dirs.set("sarl-e", dir.to_path_buf()).map_err(run_error)?;
    let models = LearnedModels::load_for(&[kind], &dirs).map_err(input)?;
    let mut config = Config::default();
    config.robot.policy = kind;
    config.robot.visible = visible;
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    tradeoff::measure(&config, &models, estimator, episodes, threads).map_err(run_error)
}

/// Trains (or resumes) and measures one point, unless its folder already holds it.
fn run_point(config: &SarlTrainingConfig, weight: f64, out: &Path) -> Result<(), CliError> {
    use empowernav::learn::sarl_training::{save_sarl, train_sarl};
    let point = point_config(config, weight);
    let dir = point_dir(out, weight);
    if read_point(&dir, &point).is_ok() {
        eprintln!("weight {weight}: done before ({})", dir.display());
        return Ok(());
    }
    let trained = empowernav::policy::sarl::load_sarl(&dir).ok().filter(|(_, c)| *c == point);
    if trained.is_none() {
        let start = std::time::Instant::now();
        let (model, record) = train_sarl(&point, &Config::default(), &dir, &mut |_| {}).map_err(run_error)?;
        save_sarl(&model, &point, &record, &dir).map_err(run_error)?;
        eprintln!("weight {weight}: trained in {:.1} s", start.elapsed().as_secs_f64());
    }
    let episodes = config.sweep.as_ref().map_or(200, |s| s.validation_episodes);
    let estimator = paper_estimator()?;
    let mut points = Vec::new();
    for visible in [false, true] {
        let measured = measure_model(&dir, visible, episodes, estimator.clone())?;
        points.push(Point { weight, visible, intervals: measured.intervals() });
    }
    let file = PointFile { config: point, points };
    let json = serde_json::to_vec_pretty(&file).map_err(run_error)?;
    empowernav::store::write_atomic(&dir.join(POINT_FILE), &json).map_err(run_error)?;
    eprintln!("weight {weight}: measured on {episodes} validation seeds -> {}", dir.display());
    Ok(())
}

/// A point's measured intervals, if its folder holds the point of this config.
fn read_point(dir: &Path, point: &SarlTrainingConfig) -> Result<Vec<Point>, String> {
    let path = dir.join(POINT_FILE);
    let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file: PointFile =
        serde_json::from_slice(&bytes).map_err(|e| format!("{}: not a sweep point ({e})", path.display()))?;
    if file.config != *point {
        return Err(format!(
            "{}: made by another config (not this sweep's point); remove it",
            path.display()
        ));
    }
    Ok(file.points)
}

/// `train sarl-e --sweep`.
pub fn run(config_path: &Path, out: &Path, shard: Option<Shard>) -> Result<(), CliError> {
    let (config, weights) = sweep_of(config_path)?;
    check_out("--out", out)?;
    for (k, &weight) in weights.iter().enumerate() {
        if shard.is_none_or(|s| s.owns(k)) {
            run_point(&config, weight, out)?;
        }
    }
    match shard {
        Some(s) => {
            eprintln!(
                "slice {s} done; `train sarl-e-merge --config {} --out {}` draws the curve",
                config_path.display(),
                out.display()
            );
            Ok(())
        }
        None => merge(config_path, out),
    }
}

/// `train sarl-e-merge`: the curve from every point of the config.
pub fn merge(config_path: &Path, out: &Path) -> Result<(), CliError> {
    let (config, weights) = sweep_of(config_path)?;
    let mut points = Vec::new();
    for &weight in &weights {
        let dir = point_dir(out, weight);
        points.extend(
            read_point(&dir, &point_config(&config, weight))
                .map_err(|e| input(format!("weight {weight}: {e}")))?,
        );
    }
    let name = match config.empowerment.as_ref().map(|t| t.form) {
        Some(empowernav::config::sarl::TermForm::Reward) => "lambda",
        _ => "beta",
    };
    tradeoff::write_sweep(out, name, &points).map_err(run_error)?;
    eprintln!("wrote {} and {}", out.join("sweep.csv").display(), out.join("figures/sweep.png").display());
    Ok(())
}

/// `train sarl-e-pick A B`: the two models on the same validation seeds, both settings, and the
/// paired test of their reach cost (and every other measured cost); written to `out` as JSON.
pub fn pick(a: &Path, b: &Path, episodes: usize, out: &Path) -> Result<(), CliError> {
    super::check_out_file("--out", out)?;
    let estimator = paper_estimator()?;
    let mut report = Vec::new();
    for visible in [false, true] {
        let ma = measure_model(a, visible, episodes, estimator.clone())?;
        let mb = measure_model(b, visible, episodes, estimator.clone())?;
        let tests: Vec<_> = ma
            .costs
            .iter()
            .map(|(m, _)| tradeoff::paired_cost(&ma, &mb, *m))
            .collect::<Result<_, _>>()
            .map_err(run_error)?;
        let setting = empowernav::experiment::study::config::setting_name(visible);
        for t in &tests {
            println!(
                "{setting}: {} a - b mean {:+.4} nats over {} seeds, Wilcoxon p = {:.4}, rank-biserial r = {:+.3}",
                t.measure, t.mean_difference, t.pairs, t.wilcoxon_p, t.rank_biserial
            );
        }
        let success =
            |m: &Measured| m.success.iter().filter(|&&s| s).count() as f64 / m.success.len().max(1) as f64;
        println!("{setting}: success a {:.3}, b {:.3}", success(&ma), success(&mb));
        report.push(serde_json::json!({
            "visible": visible,
            "a": ma.intervals(),
            "b": mb.intervals(),
            "paired": tests,
        }));
    }
    let json = serde_json::json!({ "a": a, "b": b, "validation_episodes": episodes, "settings": report });
    let bytes = serde_json::to_vec_pretty(&json).map_err(run_error)?;
    empowernav::store::write_atomic(out, &bytes).map_err(run_error)?;
    Ok(())
}
