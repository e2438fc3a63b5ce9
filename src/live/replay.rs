//! Replays of evaluated episodes: an `eval` or `experiment` output folder read back (its config,
//! its model files' digests, its episode rows), and any row re-simulated from the config and seed.
//! A replay is refused unless it gives the row's outcome, time and Mean Empowerment exactly, so
//! what the visualiser shows is the episode the table describes.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use crate::config::{Config, RobotPolicyKind};
use crate::empowerment::Estimator;
use crate::policy::{LearnedModels, make_robot_policy};
use crate::scenario::generate;
use crate::sim::{Env, EpisodeResult};
use crate::store::ModelFile;

/// One episode row of a results folder.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    pub policy: RobotPolicyKind,
    pub visible: bool,
    pub case: usize,
    pub seed: u32,
    /// As written (text), so a replay can be checked exactly.
    pub outcome: String,
    pub time: String,
    pub mean_empowerment: String,
    pub discomfort_rate: f64,
    /// Where the folder has the no-robot baseline.
    pub empowerment_cost: Option<f64>,
}

impl ReplayRow {
    pub fn time_s(&self) -> f64 {
        self.time.parse().unwrap_or(f64::NAN)
    }
    pub fn mean_empowerment_value(&self) -> f64 {
        self.mean_empowerment.parse().unwrap_or(f64::NAN)
    }
}

/// A results folder read back.
#[derive(Clone, Debug)]
pub struct ResultsFolder {
    pub dir: PathBuf,
    /// The simulation config every episode ran under (policy and visibility per row).
    pub config: Config,
    /// The model files it was made with (empty for folders that do not list them).
    pub model_files: Vec<ModelFile>,
    pub rows: Vec<ReplayRow>,
    /// The hand-made scene every row ran (`eval --scene`), instead of its seed's.
    pub scene: Option<crate::scenario::Scene>,
}

/// Why a folder or a row cannot be replayed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReplayError {
    #[error("{dir}: {message}")]
    Folder { dir: String, message: String },
    #[error(
        "{dir} was made with {file} ({theirs}), but the models here have no file with that digest: open it with the models it was made with (--models DIR; an ONNX policy's file: --policy onnx:PATH)"
    )]
    Models { dir: String, file: String, theirs: String },
    #[error("no episode with policy {policy} and case {case} in {dir} (it has: {have})")]
    NoRow { dir: String, policy: String, case: usize, have: String },
    #[error(
        "re-simulating {policy} case {case} (seed {seed}) gives {ours}, the folder says {theirs}: its config or models are not these (or it was edited); it does not open"
    )]
    Differs { policy: String, case: usize, seed: u32, ours: String, theirs: String },
    #[error("{0}")]
    Unavailable(String),
}

/// `summary.json` of `eval` (the fields a replay needs).
#[derive(Deserialize)]
struct EvalSummary {
    policy: String,
    config: Config,
    #[serde(default)]
    models: Vec<ModelFile>,
    #[serde(default)]
    scene: Option<crate::scenario::Scene>,
}

/// `run.json` of `experiment`.
#[derive(Deserialize)]
struct RunFile {
    base: Config,
    model_files: Vec<ModelFile>,
}

impl ResultsFolder {
    /// An experiment's `run.json` and an episode table (its `episodes.csv` or
    /// `worst_episodes.csv`) given as text: the browser build's copy of the paper experiment's.
    pub fn from_texts(name: &str, run_json: &str, episodes_csv: &str) -> Result<Self, ReplayError> {
        let bad = |message: String| ReplayError::Folder { dir: name.to_string(), message };
        let r: RunFile = serde_json::from_str(run_json)
            .map_err(|e| bad(format!("run.json is not an experiment's run file: {e}")))?;
        let rows = parse_rows(episodes_csv, None).map_err(|e| bad(format!("episodes: {e}")))?;
        Ok(Self { dir: name.into(), config: r.base, model_files: r.model_files, rows, scene: None })
    }

    /// Reads an `eval --out` or `experiment --out` folder.
    pub fn load(dir: &Path) -> Result<Self, ReplayError> {
        let bad = |message: String| ReplayError::Folder { dir: dir.display().to_string(), message };
        if !dir.is_dir() {
            return Err(bad("no such folder (name an `eval --out` or `experiment --out` folder)".into()));
        }
        let read =
            |name: &str| std::fs::read_to_string(dir.join(name)).map_err(|e| bad(format!("{name}: {e}")));
        let (config, model_files, policy, scene) = if dir.join("summary.json").is_file() {
            let s: EvalSummary = serde_json::from_str(&read("summary.json")?)
                .map_err(|e| bad(format!("summary.json is not an eval summary: {e}")))?;
            let policy = crate::policy::registry::parse(&s.policy)
                .ok_or_else(|| bad(format!("summary.json names policy {:?}", s.policy)))?;
            if let Some(scene) = &s.scene {
                crate::config::scene::check_scene(scene)
                    .map_err(|e| bad(format!("summary.json's scene: {e}")))?;
            }
            (s.config, s.models, Some(policy), s.scene)
        } else if dir.join("run.json").is_file() {
            let r: RunFile = serde_json::from_str(&read("run.json")?)
                .map_err(|e| bad(format!("run.json is not an experiment's run file: {e}")))?;
            (r.base, r.model_files, None, None)
        } else {
            return Err(bad("not a results folder: no summary.json (eval) or run.json (experiment)".into()));
        };
        config.validate().map_err(|e| bad(format!("its config: {e}")))?;
        let text = read("episodes.csv")?;
        let rows = parse_rows(&text, policy).map_err(|e| bad(format!("episodes.csv: {e}")))?;
        if rows.is_empty() {
            return Err(bad("episodes.csv has no episodes".into()));
        }
        Ok(Self { dir: dir.to_path_buf(), config, model_files, rows, scene })
    }

    /// Refuses models whose files are not those the folder lists (by digest).
    /// An ONNX policy's file counts where it is `onnx_files` or the file the folder's config names.
    pub fn check_models(&self, models_dir: &Path, onnx_files: &[&Path]) -> Result<(), ReplayError> {
        use crate::empowerment::inference::{PAPER_FOLDER, WALLS_FOLDER};
        let dirs = crate::policy::ModelDirs::under(models_dir);
        let estimators =
            [PAPER_FOLDER, WALLS_FOLDER].into_iter().flat_map(|d| Estimator::files(&models_dir.join(d)));
        let shipped: Vec<_> =
            dirs.files_of(&crate::policy::registry::kinds()).into_iter().chain(estimators).collect();
        let named = self.config.robot.onnx_model.iter().map(std::path::PathBuf::from);
        let onnx = onnx_files.iter().map(|f| f.to_path_buf());
        let ours: Vec<String> = shipped
            .into_iter()
            .chain(named)
            .chain(onnx)
            .filter_map(|f| ModelFile::read(&f).ok().map(|(m, _)| m.digest))
            .collect();
        for f in &self.model_files {
            if !ours.contains(&f.digest) {
                return Err(ReplayError::Models {
                    dir: self.dir.display().to_string(),
                    file: f.path.display().to_string(),
                    theirs: f.digest.clone(),
                });
            }
        }
        Ok(())
    }

    /// The row of `policy` (if named; else the first policy's) and `case` (if named; else the first).
    pub fn find(
        &self,
        policy: Option<RobotPolicyKind>,
        case: Option<usize>,
        visible: Option<bool>,
    ) -> Result<&ReplayRow, ReplayError> {
        self.rows
            .iter()
            .find(|r| {
                policy.is_none_or(|p| r.policy == p)
                    && case.is_none_or(|c| r.case == c)
                    && visible.is_none_or(|v| r.visible == v)
            })
            .ok_or_else(|| {
                let mut have: Vec<String> = self.rows.iter().map(|r| r.policy.name().to_string()).collect();
                have.dedup();
                let cases = self.rows.iter().map(|r| r.case).max().unwrap_or(0);
                ReplayError::NoRow {
                    dir: self.dir.display().to_string(),
                    policy: policy.map_or("any".into(), |p| p.name().into()),
                    case: case.unwrap_or(0),
                    have: format!("policies {}, cases 0..={cases}", have.join(", ")),
                }
            })
    }

    /// The scene of `row`'s episode: the folder's hand-made one, or its seed's.
    pub fn scene_of(&self, row: &ReplayRow) -> Result<crate::scenario::Scene, ReplayError> {
        match &self.scene {
            Some(scene) => Ok(scene.clone()),
            None => generate(&self.config_of(row).scenario_spec(), row.seed)
                .map_err(|e| ReplayError::Unavailable(format!("case {}: {e}", row.case))),
        }
    }

    /// Whether `row`'s scene has walls (it is then scored by the walls estimator).
    pub fn has_walls(&self, row: &ReplayRow) -> bool {
        self.scene_of(row).is_ok_and(|s| !s.obstacles.is_empty())
    }

    /// The simulation config of `row`'s episode.
    pub fn config_of(&self, row: &ReplayRow) -> Config {
        let mut config = self.config.clone();
        config.robot.policy = row.policy;
        config.robot.visible = row.visible;
        config
    }

    /// Re-simulates `row` and checks it gives the row's outcome, time and Mean Empowerment.
    pub fn replay(
        &self,
        row: &ReplayRow,
        models: &LearnedModels,
        estimator: Option<Arc<Estimator>>,
    ) -> Result<EpisodeResult, ReplayError> {
        let config = self.config_of(row);
        let policy = make_robot_policy(row.policy, &config, models).map_err(|problem| {
            ReplayError::Unavailable(format!("{} is unavailable: {problem}", row.policy.name()))
        })?;
        if estimator.is_none() && !row.mean_empowerment.is_empty() {
            return Err(ReplayError::Unavailable(
                "the empowerment model did not load; the rows were scored".into(),
            ));
        }
        // Rows written without scoring are replayed without it (the same episode either way).
        let estimator = estimator.filter(|_| !row.mean_empowerment.is_empty());
        let scene = self.scene_of(row)?;
        let mut env = Env::with_estimator(config.clone(), estimator);
        let result = env.run(&scene, policy, row.visible);
        let s = &result.summary;
        let ours =
            (s.outcome.name().to_string(), text(s.time), s.mean_empowerment.map(text).unwrap_or_default());
        let theirs = (row.outcome.clone(), row.time.clone(), row.mean_empowerment.clone());
        if ours != theirs {
            return Err(ReplayError::Differs {
                policy: row.policy.name().into(),
                case: row.case,
                seed: row.seed,
                ours: format!("{} at {} s, Mean Empowerment {}", ours.0, ours.1, ours.2),
                theirs: format!("{} at {} s, Mean Empowerment {}", theirs.0, theirs.1, theirs.2),
            });
        }
        Ok(result)
    }
}

/// A number as results files write it.
fn text(x: f64) -> String {
    if x.is_finite() { x.to_string() } else { String::new() }
}

/// The rows of an `episodes.csv` (an experiment's has a `policy` column; an eval's takes `policy`),
/// by the one CSV reader (`input::csv`).
fn parse_rows(text: &str, policy: Option<RobotPolicyKind>) -> Result<Vec<ReplayRow>, String> {
    let mut csv = crate::input::csv::Csv::new(text).map_err(|e| e.to_string())?;
    let col = |name: &str| csv.column(name).map_err(|_| format!("no column {name}"));
    let (case, seed, outcome, time, mean, discomfort) = (
        col("case")?,
        col("seed")?,
        col("outcome")?,
        col("time")?,
        col("mean_empowerment")?,
        col("discomfort_rate")?,
    );
    let (visible, cost, policy_col) = (col("visible").ok(), col("empowerment_cost").ok(), col("policy").ok());
    if policy.is_none() && policy_col.is_none() {
        return Err("no column policy".into());
    }
    let mut rows = Vec::new();
    csv.rows::<String>(|line_no, cells| {
        let cell = |j: usize| cells.get(j).ok_or(format!("line {line_no}: too few cells"));
        let number = |j: usize, name: &str| -> Result<f64, String> {
            let c = cell(j)?;
            c.parse().map_err(|_| format!("line {line_no}: {name} {c:?} is not a number"))
        };
        let policy = match (policy, policy_col) {
            (_, Some(j)) => crate::policy::registry::parse(cell(j)?)
                .ok_or(format!("line {line_no}: unknown policy {:?}", cell(j)))?,
            (Some(p), None) => p,
            (None, None) => unreachable!("checked above"),
        };
        rows.push(ReplayRow {
            policy,
            visible: match visible {
                Some(j) => {
                    cell(j)?.parse().map_err(|_| format!("line {line_no}: visible is not true or false"))?
                }
                None => false,
            },
            case: number(case, "case")? as usize,
            seed: cell(seed)?.parse().map_err(|_| format!("line {line_no}: seed is not a 32-bit integer"))?,
            outcome: cell(outcome)?.to_string(),
            time: cell(time)?.to_string(),
            mean_empowerment: cell(mean)?.to_string(),
            discomfort_rate: number(discomfort, "discomfort_rate")?,
            empowerment_cost: cost.and_then(|j| cells.get(j)).and_then(|c| c.parse().ok()),
        });
        Ok(())
    })?;
    Ok(rows)
}
