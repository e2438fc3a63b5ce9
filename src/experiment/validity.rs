//! `empowernav empowerment validate`: does a learned estimator measure empowerment? Its numbers
//! against the exact references the simulator computes (`empowerment::exact`):
//! - the sanity scenes (`assets/scenes/validity/`), each with what the definitions imply (two
//!   with walls: a human in a doorway, and one whose doorway the robot blocks);
//! - a sample of CrowdNav's test seeds (policies x crowd sizes x both settings): Spearman's rho of
//!   each estimator with reach and with map_exact, per human-step and per episode, with bootstrap
//!   intervals, and a scatter of each;
//! - properties as violation rates: an invisible robot never frees an option (a theorem), and an
//!   extra standing neighbour should not add any (not a theorem);
//! - the paper estimator's Monte Carlo noise (the same states under two noise seeds).
//!
//! Writes `report.md` (its sentences made from the numbers), `validity.json` and `figures/`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::ExperimentError;
use super::study::figures::{Scatter, save_scatter};
use crate::config::scene::load_scene;
use crate::config::{Config, ConfigError, RobotPolicyKind, check_count};
use crate::empowerment::exact::{Agent, ExactScorer, Moves, OwnedCrowd};
use crate::empowerment::{Estimator, occupancy_map};
use crate::metrics::ExactValues;
use crate::policy::{LearnedModels, make_robot_policy};
use crate::rng::NoiseRng;
use crate::scenario::{Scene, SeedSpec, generate};
use crate::sim::scoring::exact_crowd_of;
use crate::sim::{Env, Scorers};
use crate::stats::{bootstrap_spearman_ci, spearman};

/// The learned estimators the report judges, by the name it gives them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ValidityModels {
    /// The stochastic-transition estimator; judged where its folder holds a model.
    pub stochastic: PathBuf,
    /// The paper's estimator (`empowerment`, deterministic transition) and the learned
    /// policies' folders, as the experiment's `[models]`.
    #[serde(flatten)]
    pub paths: super::study::config::ModelPaths,
}

impl Default for ValidityModels {
    fn default() -> Self {
        Self { stochastic: "assets/models/empowerment-stochastic".into(), paths: Default::default() }
    }
}

/// The report's config (`--config`, TOML); every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValidityConfig {
    /// The sanity scenes' folder.
    pub scenes: PathBuf,
    /// The robot policies of the sample.
    pub policies: Vec<RobotPolicyKind>,
    /// Its crowd sizes, 1..=50 each.
    pub crowd_sizes: Vec<i64>,
    /// Episodes per policy, setting and crowd size, 1..=1000 (seeds: CrowdNav's test cases).
    pub episodes: usize,
    /// Resamples of each bootstrap interval, 100..=100000.
    pub bootstrap_resamples: usize,
    pub bootstrap_seed: u64,
    /// The two noise seeds the paper estimator's Monte Carlo noise is measured with.
    pub noise_seeds: [u64; 2],
    /// Every this many human-steps of the sample, 1..=1000, an extra standing neighbour is tried.
    pub neighbour_every: usize,
    /// Worker threads (0: all cores). Results do not depend on it.
    pub threads: usize,
    pub models: ValidityModels,
}

impl Default for ValidityConfig {
    fn default() -> Self {
        Self {
            scenes: "assets/scenes/validity".into(),
            policies: vec![
                RobotPolicyKind::Orca,
                RobotPolicyKind::SAC,
                RobotPolicyKind::SARL,
                RobotPolicyKind::Linear,
            ],
            crowd_sizes: vec![5, 10, 20],
            episodes: 8,
            bootstrap_resamples: 2000,
            bootstrap_seed: 2024,
            noise_seeds: [1, 2],
            neighbour_every: 4,
            threads: 0,
            models: ValidityModels::default(),
        }
    }
}

impl ValidityConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_count("policies (its length)", self.policies.len(), 1, 16)?;
        check_count("crowd_sizes (its length)", self.crowd_sizes.len(), 1, 8)?;
        for (i, &n) in self.crowd_sizes.iter().enumerate() {
            crate::config::check_int(&format!("crowd_sizes[{i}]"), n, 1, crate::config::MAX_HUMANS)?;
        }
        check_count("episodes", self.episodes, 1, 1000)?;
        check_count("bootstrap_resamples", self.bootstrap_resamples, 100, 100_000)?;
        check_count("neighbour_every", self.neighbour_every, 1, 1000)?;
        if self.noise_seeds[0] == self.noise_seeds[1] {
            return Err(ConfigError::out_of_range(
                "noise_seeds",
                format!("{:?}", self.noise_seeds),
                "two different seeds",
            ));
        }
        Ok(())
    }
}

/// What a sanity scene's human should get, by the definitions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Implied {
    /// Nothing it does changes its map (map-based measures 0), and every option is open (reach ln |A|).
    Alone,
    /// Fewer options than the lone walker's at every step (reach).
    BelowAlone,
    /// A dip in options while the robot passes: the smallest step value below the first step's (reach).
    Dips,
    /// No single number is implied (shown for comparison).
    Nothing,
}

/// The sanity scenes: file, the human judged, what is implied.
pub const SANITY: [(&str, usize, Implied); 9] = [
    ("lone-walker.json", 0, Implied::Alone),
    ("lone-stander.json", 0, Implied::Alone),
    ("side-by-side.json", 0, Implied::Nothing),
    ("head-on.json", 0, Implied::Nothing),
    ("boxed-in.json", 0, Implied::BelowAlone),
    ("robot-passes.json", 0, Implied::Dips),
    ("robot-4m-away.json", 0, Implied::Alone),
    // Walls: a human standing in a doorway has fewer options than on open floor, and fewer still
    // while the robot comes up to the doorway and stops in front of it.
    ("in-a-doorway.json", 0, Implied::BelowAlone),
    ("doorway-blocked.json", 0, Implied::Dips),
];

/// At most this many points in a scatter figure.
const SCATTER_POINTS: usize = 4000;

/// The largest value a map-based measure may give a human whose map cannot change (nats).
pub const ALONE_TOLERANCE: f64 = 0.1;

/// One measure's numbers for one sanity scene's human over the episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneMeasure {
    pub measure: String,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub first: f64,
    /// None where nothing is implied.
    pub pass: Option<bool>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneResult {
    pub scene: String,
    pub human: usize,
    pub implied: Implied,
    pub steps: usize,
    pub measures: Vec<SceneMeasure>,
}

/// Spearman's rho of an estimator with a reference, and its interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Correlation {
    pub estimator: String,
    pub reference: String,
    /// "human-step" or "episode".
    pub level: String,
    pub n: usize,
    pub rho: Option<f64>,
    pub ci: Option<(f64, f64)>,
}

/// A property's violation rate over the cases it was tried on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rate {
    pub measure: String,
    pub cases: usize,
    pub violations: usize,
    pub rate: Option<f64>,
}

/// One violation of the theorem, where it opens in the visualiser.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    pub policy: String,
    pub humans: usize,
    pub case: usize,
    pub seed: u32,
    pub step: usize,
    pub human: usize,
    pub with_robot: u32,
    pub without_robot: u32,
}

/// The Monte Carlo noise of an estimator: the SD of the difference of two noise seeds' values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Noise {
    pub estimator: String,
    pub sd_per_step: f64,
    pub sd_per_episode: f64,
}

/// Everything the report says, as `validity.json` holds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Validity {
    pub config: ValidityConfig,
    pub actions: usize,
    pub estimators: Vec<String>,
    pub missing_estimators: Vec<String>,
    pub scenes: Vec<SceneResult>,
    pub sample_human_steps: usize,
    pub sample_episodes: usize,
    pub correlations: Vec<Correlation>,
    /// With the invisible robot: options_free above the no-robot world's (must be 0), and reach's rate.
    pub invisible_robot: Vec<Rate>,
    pub invisible_robot_violations: Vec<Violation>,
    /// An extra standing neighbour 0.8 m away adds options (the rate per measure).
    pub extra_neighbour: Vec<Rate>,
    pub noise: Vec<Noise>,
    pub seconds: f64,
}

/// One human-step of the sample: each estimator's value, the references, and (invisible robot)
/// the no-robot world's options_free and reach.
#[derive(Clone, Debug)]
struct Point {
    estimates: Vec<f64>,
    exact: ExactValues,
    baseline: Option<ExactValues>,
    step: usize,
    human: usize,
}

/// One extra-neighbour try: each estimator's value without and with it, the references the same.
type NeighbourTry = (Vec<f64>, Vec<f64>, ExactValues, ExactValues);

/// One sampled episode.
struct Sampled {
    policy: RobotPolicyKind,
    visible: bool,
    humans: usize,
    case: usize,
    seed: u32,
    points: Vec<Point>,
    /// Per step: the maps and v_max (the noise seeds' re-estimates).
    maps: Vec<(Vec<f32>, Vec<f32>)>,
    neighbour: Vec<NeighbourTry>,
}

/// The estimators: (name, model).
type Estimators = Vec<(String, Arc<Estimator>)>;

fn model_error(what: &str, dir: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Model(format!("models.{what} = {}: {e}", dir.display()))
}

/// Runs the whole report into `out` (checked writable by the caller).
pub fn run_validity(config: &ValidityConfig, out: &Path) -> Result<Validity, ExperimentError> {
    let start = std::time::Instant::now();
    config.validate()?;
    let m = &config.models;
    let paper = Estimator::load(&m.paths.empowerment)
        .map_err(|e| model_error("empowerment", &m.paths.empowerment, e))?;
    let mut estimators: Estimators = vec![("paper".into(), Arc::new(paper))];
    let mut missing = Vec::new();
    if m.stochastic.join(crate::empowerment::model::WEIGHTS_FILE).is_file() {
        let e = Estimator::load(&m.stochastic).map_err(|e| model_error("stochastic", &m.stochastic, e))?;
        estimators.push(("stochastic".into(), Arc::new(e)));
    } else {
        missing.push(format!("stochastic (no model at {})", m.stochastic.display()));
    }
    let models = LearnedModels::load_for(&config.policies, &m.paths.policy_dirs()?)
        .map_err(|e| ExperimentError::Model(format!("{e} (set models.NAME = \"DIR\")")))?;
    let scenes: Vec<(String, Scene)> = SANITY
        .iter()
        .map(|(file, _, _)| {
            let path = config.scenes.join(file);
            load_scene(&path)
                .map(|s| (file.to_string(), s))
                .map_err(|e| ExperimentError::Input(format!("scenes: {e}")))
        })
        .collect::<Result<_, _>>()?;
    let threads = if config.threads == 0 {
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    } else {
        config.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Io(format!("cannot start {threads} threads: {e}")))?;

    let base = Config::default();
    let scene_results: Vec<SceneResult> = scenes
        .iter()
        .zip(SANITY)
        .map(|((name, scene), (_, human, implied))| {
            sanity_scene(&base, &estimators, name, scene, human, implied)
        })
        .collect();
    let scene_results = judge_scenes(scene_results);

    let mut jobs = Vec::new();
    for &humans in &config.crowd_sizes {
        let mut c = base.clone();
        c.scenario.humans = humans;
        let seeds = SeedSpec::CrowdNavTest.placeable(&c.scenario_spec(), config.episodes);
        for &visible in &[false, true] {
            for &policy in &config.policies {
                for (case, &seed) in seeds.iter().enumerate() {
                    jobs.push((c.clone(), policy, visible, case, seed));
                }
            }
        }
    }
    let sampled: Vec<Sampled> = pool.install(|| {
        jobs.par_iter()
            .map(|(c, policy, visible, case, seed)| {
                sample_episode(c, &estimators, &models, *policy, *visible, *case, *seed, config)
            })
            .collect::<Result<_, _>>()
    })?;

    let correlations = correlations(&estimators, &sampled, config);
    let (invisible_robot, invisible_robot_violations) = invisible_rates(&sampled);
    let extra_neighbour = neighbour_rates(&estimators, &sampled);
    let noise = noise(&estimators, &sampled, config);
    let validity = Validity {
        config: config.clone(),
        actions: ExactScorer::new(&base, Default::default()).actions(),
        estimators: estimators.iter().map(|(n, _)| n.clone()).collect(),
        missing_estimators: missing,
        scenes: scene_results,
        sample_human_steps: sampled.iter().map(|s| s.points.len()).sum(),
        sample_episodes: sampled.len(),
        correlations,
        invisible_robot,
        invisible_robot_violations,
        extra_neighbour,
        noise,
        seconds: start.elapsed().as_secs_f64(),
    };
    write(out, &validity, &estimators, &sampled)?;
    Ok(validity)
}

/// One sanity scene with the Linear robot, invisible: the judged human's values per step.
fn sanity_scene(
    base: &Config,
    estimators: &Estimators,
    name: &str,
    scene: &Scene,
    human: usize,
    implied: Implied,
) -> SceneResult {
    let mut config = base.clone();
    config.scenario.humans = scene.humans.len() as i64;
    config.robot.policy = RobotPolicyKind::Linear;
    let mut env = Env::with_estimator(
        config.clone(),
        Scorers { estimator: Some(estimators[0].1.clone()), exact: true },
    );
    env.reset(scene, Box::new(crate::policy::Linear), false);
    let mut series: Vec<Vec<f64>> = vec![Vec::new(); estimators.len() + 2];
    let mut rngs: Vec<NoiseRng> = estimators.iter().map(|_| NoiseRng::new(u64::from(scene.seed))).collect();
    while !env.is_done() {
        env.step();
        let scoring = env.scoring();
        for (i, (_, e)) in estimators.iter().enumerate() {
            let values = e.estimate(&scoring.maps, &scoring.v_max, &mut rngs[i]);
            series[i].push(f64::from(values[human]));
        }
        let exact = scoring.exact_values[human];
        series[estimators.len()].push(exact.reach);
        series[estimators.len() + 1].push(exact.map_exact);
    }
    let names = estimators.iter().map(|(n, _)| n.clone()).chain(["reach".into(), "map_exact".into()]);
    let measures = names
        .zip(&series)
        .map(|(measure, s)| SceneMeasure {
            measure,
            mean: s.iter().sum::<f64>() / s.len().max(1) as f64,
            min: s.iter().copied().fold(f64::INFINITY, f64::min),
            max: s.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            first: s.first().copied().unwrap_or(f64::NAN),
            pass: None,
        })
        .collect();
    SceneResult { scene: name.into(), human, implied, steps: series[0].len(), measures }
}

/// Pass / fail by what each scene implies, per definition. Alone: every map-based measure 0
/// (within [`ALONE_TOLERANCE`]) and reach ln |A|. Boxed in and passed by the robot are statements
/// about options (reach): below ln |A|, and a dip below the first step's value; the map-based
/// definitions imply nothing there (a neighbour gives the action something to change in the map).
fn judge_scenes(mut scenes: Vec<SceneResult>) -> Vec<SceneResult> {
    let ln_a = (ExactScorer::new(&Config::default(), Default::default()).actions() as f64).ln();
    for s in &mut scenes {
        for m in &mut s.measures {
            let reach = m.measure == "reach";
            m.pass = match s.implied {
                Implied::Alone if reach => Some((m.min - ln_a).abs() < 1e-9 && (m.max - ln_a).abs() < 1e-9),
                Implied::Alone => Some(m.max <= ALONE_TOLERANCE && m.min >= -ALONE_TOLERANCE),
                Implied::BelowAlone if reach => Some(m.max < ln_a - 1e-9),
                Implied::Dips if reach => Some(m.min < m.first - 1e-9),
                _ => None,
            };
        }
    }
    scenes
}

/// The standing neighbour's place: 0.8 m from the human, the first of 8 directions where it
/// overlaps nobody.
fn neighbour_spot(crowd: &OwnedCrowd, k: usize) -> Option<[f64; 2]> {
    let me = crowd.humans[k];
    (0..8)
        .map(|i| std::f64::consts::TAU * i as f64 / 8.0)
        .map(|a| [me.position[0] + 0.8 * a.cos(), me.position[1] + 0.8 * a.sin()])
        .find(|p| {
            let others =
                crowd.humans.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, h)| (h.position, h.radius));
            let robot = crowd.robot.map(|(r, _)| (r.position, r.radius));
            others
                .chain(robot)
                .all(|(q, r)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() >= 0.3 + r)
        })
}

#[allow(clippy::too_many_arguments)]
fn sample_episode(
    config: &Config,
    estimators: &Estimators,
    models: &LearnedModels,
    policy: RobotPolicyKind,
    visible: bool,
    case: usize,
    seed: u32,
    validity: &ValidityConfig,
) -> Result<Sampled, ExperimentError> {
    let scene = generate(&config.scenario_spec(), seed).expect("placeable seeds only");
    let humans = scene.humans.len();
    let scorers = Scorers { estimator: Some(estimators[0].1.clone()), exact: true };
    let mut env = Env::with_estimator(config.clone(), scorers.clone());
    env.reset(&scene, make_robot_policy(policy, config, models).map_err(ExperimentError::Model)?, visible);
    let mut rngs: Vec<NoiseRng> = estimators.iter().map(|_| NoiseRng::new(u64::from(seed))).collect();
    let mut exact = ExactScorer::new(config, estimators[0].1.config.map.clone());
    let map_config = estimators[0].1.config.map.clone();
    let (mut points, mut maps, mut neighbour) = (Vec::new(), Vec::new(), Vec::new());
    let mut step = 0;
    while !env.is_done() {
        env.step();
        let scoring = env.scoring();
        let values: Vec<Vec<f32>> = estimators
            .iter()
            .zip(&mut rngs)
            .map(|((_, e), rng)| e.estimate(&scoring.maps, &scoring.v_max, rng))
            .collect();
        for k in 0..humans {
            points.push(Point {
                estimates: values.iter().map(|v| f64::from(v[k])).collect(),
                exact: scoring.exact_values[k],
                baseline: None,
                step,
                human: k,
            });
        }
        maps.push((scoring.maps.clone(), scoring.v_max.clone()));
        // The extra standing neighbour, on every `neighbour_every`-th human-step.
        let crowd = exact_crowd_of(env.world());
        for k in (0..humans).filter(|k| (step * humans + k).is_multiple_of(validity.neighbour_every)) {
            let Some(spot) = neighbour_spot(&crowd, k) else { continue };
            let mut more = crowd.clone();
            more.humans.push(Agent {
                position: spot,
                velocity: [0.0; 2],
                goal: spot,
                radius: 0.3,
                v_pref: 1.0,
            });
            more.actions.push([0.0; 2]);
            more.moves.push(Moves::Policy);
            let (without, with) = (exact.values_of(&crowd.view(), k), exact.values_of(&more.view(), k));
            let me = crowd.humans[k];
            let mut map = Vec::new();
            let others = more
                .humans
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, h)| (h.position, h.velocity));
            let robot =
                crowd.robot.filter(|_| map_config.include_robot).map(|(r, _)| (r.position, r.velocity));
            let heading = crowd.headings.get(k).copied().unwrap_or(0.0);
            occupancy_map(&map_config, me.position, heading, others.chain(robot), &crowd.walls, &mut map);
            let len = map_config.len();
            let mut noise = NoiseRng::new(u64::from(seed) ^ (step as u64) << 20 ^ k as u64);
            let v_max = [me.v_pref as f32];
            let (a, b): (Vec<f64>, Vec<f64>) = estimators
                .iter()
                .map(|(_, e)| {
                    let mut n1 = noise.clone();
                    let before = e.estimate(&scoring.maps[k * len..(k + 1) * len], &v_max, &mut n1)[0];
                    let after = e.estimate(&map, &v_max, &mut noise)[0];
                    (f64::from(before), f64::from(after))
                })
                .unzip();
            neighbour.push((a, b, without, with));
        }
        step += 1;
    }
    if !visible {
        // The same humans with no robot (the invisible robot never changed them).
        let mut c = config.clone();
        c.scenario.humans = humans as i64;
        let mut alone = Env::without_robot(c, Scorers { estimator: None, exact: true });
        let result = alone.run_without_robot(&scene, step);
        for (p, b) in points.iter_mut().zip(&result.metrics.exact) {
            p.baseline = Some(*b);
        }
    }
    Ok(Sampled { policy, visible, humans, case, seed, points, maps, neighbour })
}

fn correlations(estimators: &Estimators, sampled: &[Sampled], config: &ValidityConfig) -> Vec<Correlation> {
    let mut out = Vec::new();
    for (i, (name, _)) in estimators.iter().enumerate() {
        for reference in ["reach", "map_exact"] {
            let of = |v: &ExactValues| if reference == "reach" { v.reach } else { v.map_exact };
            let (x, y): (Vec<f64>, Vec<f64>) =
                sampled.iter().flat_map(|s| s.points.iter().map(|p| (p.estimates[i], of(&p.exact)))).unzip();
            let mean = |it: &mut dyn Iterator<Item = f64>| {
                let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
                s / n.max(1) as f64
            };
            let (ex, ey): (Vec<f64>, Vec<f64>) = sampled
                .iter()
                .filter(|s| !s.points.is_empty())
                .map(|s| {
                    (
                        mean(&mut s.points.iter().map(|p| p.estimates[i])),
                        mean(&mut s.points.iter().map(|p| of(&p.exact))),
                    )
                })
                .unzip();
            for (level, x, y) in [("human-step", &x, &y), ("episode", &ex, &ey)] {
                out.push(Correlation {
                    estimator: name.clone(),
                    reference: reference.into(),
                    level: level.into(),
                    n: x.len(),
                    rho: spearman(x, y),
                    ci: bootstrap_spearman_ci(x, y, config.bootstrap_resamples, config.bootstrap_seed, 0.95),
                });
            }
        }
    }
    out
}

fn rate(measure: &str, cases: usize, violations: usize) -> Rate {
    Rate {
        measure: measure.into(),
        cases,
        violations,
        rate: (cases > 0).then(|| violations as f64 / cases as f64),
    }
}

fn invisible_rates(sampled: &[Sampled]) -> (Vec<Rate>, Vec<Violation>) {
    let (mut cases, mut free, mut reach) = (0, 0, 0);
    let mut violations = Vec::new();
    for s in sampled.iter().filter(|s| !s.visible) {
        for p in &s.points {
            let Some(b) = p.baseline else { continue };
            cases += 1;
            reach += usize::from(p.exact.reach > b.reach + 1e-12);
            if p.exact.options_free > b.options_free {
                free += 1;
                violations.push(Violation {
                    policy: s.policy.name().into(),
                    humans: s.humans,
                    case: s.case,
                    seed: s.seed,
                    step: p.step,
                    human: p.human,
                    with_robot: p.exact.options_free,
                    without_robot: b.options_free,
                });
            }
        }
    }
    (vec![rate("options_free", cases, free), rate("reach", cases, reach)], violations)
}

fn neighbour_rates(estimators: &Estimators, sampled: &[Sampled]) -> Vec<Rate> {
    let tried: Vec<_> = sampled.iter().flat_map(|s| &s.neighbour).collect();
    let count = |f: &dyn Fn(&NeighbourTry) -> bool| tried.iter().filter(|t| f(t)).count();
    let mut out = vec![
        rate("reach", tried.len(), count(&|t| t.3.reach > t.2.reach + 1e-12)),
        rate("options_free", tried.len(), count(&|t| t.3.options_free > t.2.options_free)),
        rate("map_exact", tried.len(), count(&|t| t.3.map_exact > t.2.map_exact + 1e-12)),
    ];
    for (i, (name, _)) in estimators.iter().enumerate() {
        out.push(rate(name, tried.len(), count(&|t| t.1[i] > t.0[i])));
    }
    out
}

fn sd(x: &[f64]) -> f64 {
    let n = x.len().max(2) as f64;
    let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Each estimator re-run on the sample's states under the two noise seeds.
fn noise(estimators: &Estimators, sampled: &[Sampled], config: &ValidityConfig) -> Vec<Noise> {
    estimators
        .iter()
        .map(|(name, e)| {
            let (mut steps, mut episodes) = (Vec::new(), Vec::new());
            for s in sampled {
                let [a, b] = config.noise_seeds.map(|n| NoiseRng::new(n ^ u64::from(s.seed) << 8));
                let (mut a, mut b) = (a, b);
                let mut sum = 0.0;
                let mut count = 0;
                for (maps, v_max) in &s.maps {
                    let (x, y) = (e.estimate(maps, v_max, &mut a), e.estimate(maps, v_max, &mut b));
                    for (x, y) in x.iter().zip(&y) {
                        let d = f64::from(*x) - f64::from(*y);
                        steps.push(d);
                        sum += d;
                        count += 1;
                    }
                }
                if count > 0 {
                    episodes.push(sum / count as f64);
                }
            }
            Noise { estimator: name.clone(), sd_per_step: sd(&steps), sd_per_episode: sd(&episodes) }
        })
        .collect()
}

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into())
}

/// `report.md`: tables and sentences made from the numbers.
pub fn report(v: &Validity) -> String {
    let mut r = String::from("# Does the estimator measure empowerment?\n\n");
    r += &format!(
        "Each learned estimator against the exact references the simulator computes (reach and map_exact over \
         {} actions held {} s; `docs/EMPOWERMENT.md`). Written by `empowernav empowerment validate` in {:.0} s.\n\n",
        v.actions,
        Config::default().exact.horizon,
        v.seconds
    );
    for m in &v.missing_estimators {
        r += &format!("Not judged: {m}.\n\n");
    }
    r += &scenes_section(v);
    r += &sample_section(v);
    r += &properties_section(v);
    r += &noise_section(v);
    r += "\nFigures: `figures/scatter_<estimator>_<reference>.png` (and `.svg`).\n";
    r
}

/// The sanity scenes' table and what each measure meets.
fn scenes_section(v: &Validity) -> String {
    let mut r = String::new();
    r += "## Sanity scenes (Linear robot, invisible)\n\n| scene | implied |";
    let names: Vec<String> =
        v.scenes.first().map(|s| s.measures.iter().map(|m| m.measure.clone()).collect()).unwrap_or_default();
    for n in &names {
        r += &format!(" {n} mean (min - max) |");
    }
    r += "\n|---|---|";
    r += &"---|".repeat(names.len());
    r += "\n";
    for s in &v.scenes {
        r += &format!("| {} | {:?} |", s.scene.trim_end_matches(".json"), s.implied);
        for m in &s.measures {
            let mark = match m.pass {
                Some(true) => " pass",
                Some(false) => " **fail**",
                None => "",
            };
            r += &format!(" {:.3} ({:.3} - {:.3}){mark} |", m.mean, m.min, m.max);
        }
        r += "\n";
    }
    r += "\n";
    for name in &names {
        let judged: Vec<&SceneMeasure> = v
            .scenes
            .iter()
            .flat_map(|s| s.measures.iter().filter(|m| &m.measure == name))
            .filter(|m| m.pass.is_some())
            .collect();
        let passed = judged.iter().filter(|m| m.pass == Some(true)).count();
        r += &format!(
            "- {name} meets what the definitions imply in {passed} of {} judged scenes.\n",
            judged.len()
        );
    }
    if let Some(walker) = v.scenes.iter().find(|s| s.scene == "lone-walker.json") {
        for m in &walker.measures {
            r += &format!(
                "- A lone walker, whose map is empty whatever it does, gets {} = {:.3} nats on average.\n",
                m.measure, m.mean
            );
        }
    }
    r
}

/// The sample's correlations, with a sentence each.
fn sample_section(v: &Validity) -> String {
    let mut r = String::new();
    r += &format!(
        "\n## The sample\n\n{} human-steps from {} episodes of CrowdNav's test seeds ({} x crowd sizes {:?} x both settings, \
         {} episodes each).\n\n| estimator | reference | level | n | Spearman rho | 95% CI |\n|---|---|---|---|---|---|\n",
        v.sample_human_steps,
        v.sample_episodes,
        v.config.policies.iter().map(|p| p.name()).collect::<Vec<_>>().join(", "),
        v.config.crowd_sizes,
        v.config.episodes
    );
    for c in &v.correlations {
        let ci = c.ci.map(|(a, b)| format!("[{a:.3}, {b:.3}]")).unwrap_or_else(|| "-".into());
        r += &format!(
            "| {} | {} | {} | {} | {} | {ci} |\n",
            c.estimator,
            c.reference,
            c.level,
            c.n,
            num(c.rho)
        );
    }
    r += "\n";
    for c in v.correlations.iter().filter(|c| c.level == "human-step") {
        let strength = match c.rho.map(f64::abs) {
            Some(a) if a >= 0.8 => "strongly",
            Some(a) if a >= 0.5 => "moderately",
            Some(a) if a >= 0.2 => "weakly",
            Some(_) => "hardly",
            None => "not measurably",
        };
        let sign = if c.rho.unwrap_or(0.0) < 0.0 { " (inversely)" } else { "" };
        r += &format!(
            "- Per human-step, {} follows {} {strength}{sign}: rho = {}.\n",
            c.estimator,
            c.reference,
            num(c.rho)
        );
    }
    r
}

/// The theorem's and the extra neighbour's rates.
fn properties_section(v: &Validity) -> String {
    let mut r = String::new();
    r += "\n## Properties\n\n";
    for p in &v.invisible_robot {
        r += &rate_line(
            p,
            "With the invisible robot,",
            "exceeds its no-robot value at the same step in",
            "human-steps",
        );
    }
    r += if v.invisible_robot_violations.is_empty() {
        "- The theorem (an invisible robot only cuts paths short) held at every step.\n"
    } else {
        "- **The theorem was violated**: see `invisible_robot_violations` in validity.json for each scene and step.\n"
    };
    for p in &v.extra_neighbour {
        r += &rate_line(p, "An extra standing neighbour 0.8 m away raised", "in", "tries");
    }
    r
}

/// The estimators' Monte Carlo noise.
fn noise_section(v: &Validity) -> String {
    let mut r = String::new();
    r += "\n## Monte Carlo noise\n\n";
    for n in &v.noise {
        r += &format!(
            "- {}: the same states under noise seeds {:?} differ with SD {:.4} nats per human-step and {:.4} per episode mean.\n",
            n.estimator, v.config.noise_seeds, n.sd_per_step, n.sd_per_episode
        );
    }
    r
}

/// One property's rate as a sentence: "- {before} {measure} {between} {k} of {n} {cases} (rate r)."
fn rate_line(p: &Rate, before: &str, between: &str, cases: &str) -> String {
    format!(
        "- {before} {} {between} {} of {} {cases} (rate {}).\n",
        p.measure,
        p.violations,
        p.cases,
        num(p.rate)
    )
}

fn write(
    out: &Path,
    v: &Validity,
    estimators: &Estimators,
    sampled: &[Sampled],
) -> Result<(), ExperimentError> {
    std::fs::create_dir_all(out.join("figures"))
        .map_err(|e| ExperimentError::Io(format!("{}: {e}", out.display())))?;
    for (i, (name, _)) in estimators.iter().enumerate() {
        for reference in ["reach", "map_exact"] {
            let all: Vec<(f64, f64)> = sampled
                .iter()
                .flat_map(|s| s.points.iter())
                .map(|p| {
                    (if reference == "reach" { p.exact.reach } else { p.exact.map_exact }, p.estimates[i])
                })
                .collect();
            // Every k-th point: a few thousand show the shape, and the SVG stays small.
            let every = all.len().div_ceil(SCATTER_POINTS).max(1);
            let points = all.iter().copied().step_by(every).collect();
            let scatter = Scatter {
                title: format!(
                    "{name} estimator against {reference}, 1 in {every} of {} human-steps",
                    all.len()
                ),
                x_desc: format!("{reference} (nats)"),
                y_desc: format!("{name} E_hat (nats)"),
                points,
            };
            save_scatter(out, &format!("scatter_{name}_{reference}"), &scatter)?;
        }
    }
    let json = serde_json::to_string_pretty(v).map_err(|e| ExperimentError::Io(e.to_string()))? + "\n";
    crate::store::write_set(out, &[("report.md", report(v).as_bytes()), ("validity.json", json.as_bytes())])?;
    Ok(())
}
