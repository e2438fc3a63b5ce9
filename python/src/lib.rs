//! `empowernav._native`: CrowdNav worlds stepped from Python (the Gymnasium environments in
//! `pysrc/empowernav/` wrap it). A [`Worlds`] holds one or more worlds, steps them all at once with
//! the GIL released (in parallel across cores where a step is work enough: see `Worlds::step`),
//! resets an ended one on its next step when asked
//! (Gymnasium's next-step autoreset), and returns every array as little-endian bytes that numpy
//! reads in place. Arguments are checked as the TOML config is: an error names the argument and
//! its allowed range, and raises `ValueError`.

use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};

use bevy::math::DVec2;
use empowernav::config::{Config, ConfigError, MAX_HUMANS, OnnxName, RobotPolicyKind};
use empowernav::empowerment::{Estimator, Measure, Measures};
use empowernav::experiment::eval::{EPISODE_COLUMNS, episode_row, run_cases, summarize};
use empowernav::metrics::{EpisodeSummary, Outcome};
use empowernav::policy::sac::{observation, velocity_of};
use empowernav::policy::{LearnedModels, RobotObservation, RobotPolicy};
use empowernav::scenario::{ScenarioKind, SeedSpec, generate};
use empowernav::sim::{Env, Scorers};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The robot of a Python-driven world: it takes the velocity the last action asked for.
struct Commanded(Arc<Mutex<DVec2>>);

impl RobotPolicy for Commanded {
    fn name(&self) -> &'static str {
        "python"
    }

    fn act(&mut self, _: &RobotObservation) -> DVec2 {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Where a world's scenes come from: CrowdNav's cases of a phase, or seeds; each reset takes the
/// next (a vector env's world i steps by the number of worlds, so worlds never share a scene).
#[derive(Clone, Copy, Debug)]
enum Scenes {
    Cases { phase: SeedSpec, next: usize },
    Seeds { next: u64 },
}

/// What the robot observes: SAC's vector (the ONNX contract), or CrowdNav's joint state.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ObsType {
    /// `[5 + 7 m]`: see `policy::sac::observation`.
    Sac(usize),
    /// `[5 + 7 m + 16]`: the same, then the rays to the walls (the ONNX contract 2,
    /// `policy::onnx_policy::rays_of`).
    SacWalls(usize),
    /// The robot's full state (px, py, vx, vy, radius, gx, gy, v_pref, theta), then each human's
    /// observable state (px, py, vx, vy, radius), in scene order: `[9 + 5 n]`.
    Joint,
}

impl ObsType {
    fn of(&self, ob: &empowernav::sim::env::Observation, env: &Env) -> Vec<f32> {
        match *self {
            Self::Sac(m) => observation(&ob.robot, &ob.humans, m),
            Self::SacWalls(m) => {
                let walls = &env.world().resource::<empowernav::sim::SceneWalls>().0;
                let walls = Some((&**walls, ob.waypoint));
                empowernav::policy::onnx_policy::contract_observation(&ob.robot, &ob.humans, m, walls)
            }
            Self::Joint => {
                let r = &ob.robot;
                let mut out = vec![
                    r.position.x,
                    r.position.y,
                    r.velocity.x,
                    r.velocity.y,
                    r.radius,
                    r.goal.x,
                    r.goal.y,
                    r.v_pref,
                    r.theta,
                ];
                for h in &ob.humans {
                    out.extend([h.position.x, h.position.y, h.velocity.x, h.velocity.y, h.radius]);
                }
                out.into_iter().map(|x| x as f32).collect()
            }
        }
    }
}

/// One world and what its episode needs.
struct World {
    env: Env,
    command: Arc<Mutex<DVec2>>,
    scenes: Scenes,
    /// The episode running: its case (for seeds: the running count) and seed.
    episode: (usize, u32),
    started: bool,
    done: bool,
    /// Episodes that ended here.
    episodes: usize,
    /// With `record`: every episode that ended here, (case, seed, summary), for
    /// [`Worlds::summary`] (a training loop's millions of episodes are not kept).
    record: bool,
    ended: Vec<(usize, u32, EpisodeSummary)>,
}

/// What one step gave one world.
struct StepOut {
    observation: Vec<f32>,
    reward: f64,
    outcome: Option<Outcome>,
    gaps: Vec<f64>,
    empowerment: Option<Vec<f32>>,
    /// Per human (reach, options_free, map_exact) of the state the step started from, when computed.
    exact: Option<Vec<[f64; 3]>>,
    /// The ended episode's `episodes.csv` row.
    row: Option<String>,
    /// The world was reset (autoreset) instead of stepped.
    reset: bool,
}

/// A bad argument: `ValueError` naming it and what is allowed.
fn bad(field: &str, value: impl std::fmt::Display, allowed: &str) -> PyErr {
    PyValueError::new_err(ConfigError::out_of_range(field, value, allowed).to_string())
}

/// CrowdNav's seed set of a phase (`SeedSpec::parse`'s names; not an integer base).
fn phase_of(phase: &str) -> PyResult<SeedSpec> {
    match SeedSpec::parse(phase) {
        Ok(set) if !matches!(set, SeedSpec::Base(_)) => Ok(set),
        _ => Err(bad(
            "phase",
            format!("{phase:?}"),
            "\"test\" (seed 1000 + case), \"val\" (seed case) or \"train\" (seed 2000 + case)",
        )),
    }
}

/// The simulation config the arguments ask for, checked as the TOML config is.
fn config_of(humans: i64, scenario: &str, visible: bool, config: Option<&str>) -> PyResult<Config> {
    let mut c = match config {
        Some(path) => {
            Config::load(Path::new(path)).map_err(|e| PyValueError::new_err(format!("config: {e}")))?
        }
        None => Config::default(),
    };
    if !(0..=MAX_HUMANS).contains(&humans) {
        return Err(bad("humans", humans, &format!("an integer in 0..={MAX_HUMANS}")));
    }
    c.scenario.humans = humans;
    c.scenario.kind = ScenarioKind::parse(scenario)
        .ok_or_else(|| bad("scenario", format!("{scenario:?}"), &ScenarioKind::allowed()))?;
    c.robot.visible = visible;
    c.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(c)
}

/// The shipped estimator, compiled in (a wheel has no assets folder).
fn shipped_estimator() -> PyResult<Arc<Estimator>> {
    static ESTIMATOR: std::sync::OnceLock<Result<Arc<Estimator>, String>> = std::sync::OnceLock::new();
    ESTIMATOR
        .get_or_init(|| {
            let live = empowernav::live::LiveModels::embedded();
            live.estimator.ok_or_else(|| live.empowerment_problem.unwrap_or_default())
        })
        .clone()
        .map_err(PyRuntimeError::new_err)
}

impl World {
    fn new(config: &Config, scorers: Scorers, scenes: Scenes, record: bool) -> Self {
        Self {
            env: {
                // The vector env estimates its worlds' humans together (`estimate_together`).
                let mut env = Env::with_estimator(config.clone(), scorers);
                env.defer_estimates();
                env
            },
            command: Arc::new(Mutex::new(DVec2::ZERO)),
            scenes,
            episode: (0, 0),
            started: false,
            done: false,
            episodes: 0,
            record,
            ended: Vec::new(),
        }
    }

    /// Starts the next scene of its source; the first observation.
    fn reset(&mut self, stride: usize, obs: ObsType) -> Result<Vec<f32>, String> {
        let (case, seed) = match &mut self.scenes {
            Scenes::Cases { phase, next } => {
                let case = *next;
                if case as u64 >= phase.capacity() {
                    return Err(format!(
                        "case = {case} is out of range: allowed 0..={}",
                        phase.capacity() - 1
                    ));
                }
                *next += stride;
                (case, phase.seed(case))
            }
            Scenes::Seeds { next } => {
                let seed = u32::try_from(*next)
                    .map_err(|_| format!("seed = {next} is out of range: allowed 0..=4294967295"))?;
                *next += stride as u64;
                (self.episodes, seed)
            }
        };
        let scene =
            generate(&self.env.config().scenario_spec(), seed).map_err(|e| format!("seed {seed}: {e}"))?;
        *self.command.lock().unwrap_or_else(PoisonError::into_inner) = DVec2::ZERO;
        let visible = self.env.config().robot.visible;
        let ob = self.env.reset(&scene, Box::new(Commanded(self.command.clone())), visible);
        self.episode = (case, seed);
        self.started = true;
        self.done = false;
        Ok(obs.of(&ob, &self.env))
    }

    /// One step with `action` (v_pref units, world frame), its E_hat not yet estimated
    /// ([`estimate_together`]); an ended world is reset instead when `autoreset` holds.
    fn advance(
        &mut self,
        action: [f32; 2],
        autoreset: bool,
        stride: usize,
        obs: ObsType,
    ) -> Result<Advanced, String> {
        if self.done && autoreset {
            return Ok(Advanced::Reset(self.reset(stride, obs)?));
        }
        if !self.started || self.done {
            return Err("the episode has ended (or not started): call reset() first".into());
        }
        let v_pref = self.env.config().robot.v_pref;
        *self.command.lock().unwrap_or_else(PoisonError::into_inner) = velocity_of(action, v_pref);
        Ok(Advanced::Stepped(self.env.step()))
    }

    /// What the step gave, once its estimates are recorded.
    fn finish(&mut self, advanced: Advanced, obs: ObsType) -> StepOut {
        let step = match advanced {
            Advanced::Reset(observation) => {
                return StepOut {
                    observation,
                    reward: 0.0,
                    outcome: None,
                    gaps: Vec::new(),
                    empowerment: None,
                    exact: None,
                    row: None,
                    reset: true,
                };
            }
            Advanced::Stepped(step) => step,
        };
        // Each human's E_hat and exact references of the state the step started from.
        let scoring = self.env.scoring();
        let empowerment =
            (scoring.estimator.is_some() && !scoring.values.is_empty()).then(|| scoring.values.clone());
        let exact = scoring.exact.then(|| {
            scoring.exact_values.iter().map(|v| [v.reach, f64::from(v.options_free), v.map_exact]).collect()
        });
        let observation = obs.of(&step.observation, &self.env);
        let (mut outcome, mut row) = (None, None);
        if step.done {
            self.done = true;
            outcome = self.env.outcome();
            let summary = self.env.result().summary;
            let (case, seed) = self.episode;
            let visible = self.env.config().robot.visible;
            row = Some(episode_row(case, seed, &summary, visible, &Default::default()));
            self.episodes += 1;
            if self.record {
                self.ended.push((case, seed, summary));
            }
        }
        StepOut {
            observation,
            reward: step.reward,
            outcome,
            gaps: step.gaps,
            empowerment,
            exact,
            row,
            reset: false,
        }
    }
}

/// A world's step before its estimates are in: the step, or the observation of the reset that
/// took its place.
enum Advanced {
    Stepped(empowernav::sim::env::Step),
    Reset(Vec<f32>),
}

/// E_hat for the humans of every world that stepped, in one forward pass per core (a few worlds'
/// humans each, not one world's five: a batch of 80 costs less than half as much per human as one
/// of 5; `sim::env::estimate_together`, which gives each world exactly what it gets alone, on
/// any number of cores).
fn estimate_together(worlds: &mut [World], advanced: &[Result<Advanced, String>]) {
    let mut stepped: Vec<&mut Env> = worlds
        .iter_mut()
        .zip(advanced)
        .filter(|(_, a)| matches!(a, Ok(Advanced::Stepped(_))))
        .map(|(w, _)| &mut w.env)
        .collect();
    let per_core = stepped.len().div_ceil(rayon::current_num_threads()).max(1);
    stepped.par_chunks_mut(per_core).for_each(empowernav::sim::env::estimate_together);
}

/// Little-endian bytes of `values` (numpy's `frombuffer` reads them), written straight into the
/// Python object (one copy, not one per byte: this was a sixth of a vector step's time).
fn bytes_of<T: Copy, const N: usize>(
    py: Python<'_>,
    values: impl ExactSizeIterator<Item = T>,
    to: fn(T) -> [u8; N],
) -> Py<PyBytes> {
    let len = values.len() * N;
    let mut values = values;
    PyBytes::new_with(py, len, |buf| {
        for chunk in buf.chunks_exact_mut(N) {
            // The iterator's exact length sized the buffer; no value is left over or missing.
            chunk.copy_from_slice(&to(values.next().expect("an exact-size iterator")));
        }
        Ok(())
    })
    .expect("writing into a new bytes object cannot fail")
    .unbind()
}

/// The outcomes in the order of their codes in `Worlds.step` (code 0: none yet);
/// `Worlds.outcomes` gives Python their names.
const OUTCOMES: [Outcome; 3] = [Outcome::Success, Outcome::Collision, Outcome::Timeout];

/// `value` of each world's each human in turn, `none` where a world has none.
fn per_human<T: Copy>(
    outs: &[StepOut],
    humans: usize,
    value: impl Fn(&StepOut, usize) -> Option<T>,
    none: T,
) -> Vec<T> {
    outs.iter()
        .flat_map(|o| (0..humans).map(move |i| (o, i)))
        .map(|(o, i)| value(o, i).unwrap_or(none))
        .collect()
}

/// An outcome as the byte `Worlds.step` returns for it.
fn outcome_code(outcome: Option<Outcome>) -> u8 {
    outcome.map_or(0, |o| 1 + OUTCOMES.iter().position(|&x| x == o).expect("every outcome is listed") as u8)
}

/// From this many worlds, unscored worlds step in parallel too.
const PARALLEL_UNSCORED: usize = 64;

/// One or more CrowdNav worlds driven from Python.
#[pyclass(module = "empowernav._native")]
struct Worlds {
    worlds: Vec<World>,
    config: Config,
    obs: ObsType,
    /// The measures the infos carry (the exact ones computed when reach or map_exact is asked for).
    measures: Measures,
    record: bool,
}

#[pymethods]
impl Worlds {
    #[new]
    #[pyo3(signature = (num_envs, humans, scenario, visible, empowerment, config, humans_observed, obs_type="sac", record_episodes=false, measures=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: i64,
        humans: i64,
        scenario: &str,
        visible: bool,
        empowerment: bool,
        config: Option<&str>,
        humans_observed: i64,
        obs_type: &str,
        record_episodes: bool,
        measures: Option<&str>,
    ) -> PyResult<Self> {
        // Every measure with empowerment on (none with it off), unless named.
        let measures = match measures {
            Some(list) => {
                Measures::parse(list).map_err(|e| PyValueError::new_err(format!("measures: {e}")))?
            }
            None if empowerment => Measures::default(),
            None => Measures::NONE,
        };
        if measures.has(Measure::Paper) && !empowerment {
            return Err(bad(
                "measures",
                "paper",
                "reach, map_exact (the paper's estimator needs empowerment=True)",
            ));
        }
        if !(1..=1024).contains(&num_envs) {
            return Err(bad("num_envs", num_envs, "an integer in 1..=1024"));
        }
        if !(1..=MAX_HUMANS).contains(&humans_observed) {
            return Err(bad(
                "humans_observed",
                humans_observed,
                &format!("an integer in 1..={MAX_HUMANS} (the m of the observation [5 + 7 m])"),
            ));
        }
        let obs = match obs_type {
            "sac" => ObsType::Sac(humans_observed as usize),
            "sac-walls" => ObsType::SacWalls(humans_observed as usize),
            "joint" => ObsType::Joint,
            other => {
                return Err(bad(
                    "obs_type",
                    format!("{other:?}"),
                    "\"sac\" (the SAC vector, the ONNX contract), \"sac-walls\" (with rays to the walls, \
                     contract 2) or \"joint\"",
                ));
            }
        };
        let config = config_of(humans, scenario, visible, config)?;
        if config.scenario.kind.has_walls() && !matches!(obs, ObsType::SacWalls(_)) {
            return Err(bad(
                "obs_type",
                format!("{obs_type:?}"),
                &format!(
                    "\"sac-walls\" for scenario {:?}, which has walls (\"{obs_type}\" observes none)",
                    config.scenario.kind.short_name()
                ),
            ));
        }
        let estimator = if measures.has(Measure::Paper) { Some(shipped_estimator()?) } else { None };
        let scorers = Scorers { estimator, exact: measures.exact() };
        let worlds = (0..num_envs as usize)
            .map(|i| World::new(&config, scorers.clone(), Scenes::Seeds { next: i as u64 }, record_episodes))
            .collect();
        Ok(Self { worlds, config, obs, measures, record: record_episodes })
    }

    /// The observation's width: 5 + 7 m (SAC's), or 9 + 5 n (the joint state).
    #[getter]
    fn observation_width(&self) -> usize {
        match self.obs {
            ObsType::Sac(m) => 5 + 7 * m,
            ObsType::SacWalls(m) => empowernav::policy::onnx_policy::contract_width(m, true),
            ObsType::Joint => 9 + 5 * self.humans(),
        }
    }

    #[getter]
    fn humans(&self) -> usize {
        self.config.scenario.humans as usize
    }

    #[getter]
    fn time_step(&self) -> f64 {
        self.config.env.time_step
    }

    #[getter]
    fn time_limit(&self) -> f64 {
        self.config.env.time_limit
    }

    #[getter]
    fn discomfort_dist(&self) -> f64 {
        self.config.env.discomfort_dist
    }

    /// The names of the outcome codes `step` returns, from code 1 on (0: the episode goes on).
    #[staticmethod]
    fn outcomes() -> Vec<&'static str> {
        OUTCOMES.iter().map(|o| o.name()).collect()
    }

    /// The columns of an ended episode's row (as `episodes.csv`).
    #[staticmethod]
    fn episode_columns() -> &'static str {
        EPISODE_COLUMNS
    }

    /// Resets every world: world i to `case + i` of `phase` (CrowdNav's seeds), or to seed
    /// `seed + i`; later autoresets go on by the number of worlds. The observations, as bytes.
    #[pyo3(signature = (seed=None, case=None, phase="test"))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: Option<i64>,
        case: Option<i64>,
        phase: &str,
    ) -> PyResult<Py<PyBytes>> {
        let n = self.worlds.len();
        let phase = phase_of(phase)?;
        let scenes: Vec<Scenes> = match (case, seed) {
            (Some(case), _) => {
                let last = phase.capacity() as i64 - n as i64;
                if !(0..=last).contains(&case) {
                    return Err(bad("case", case, &format!("an integer in 0..={last} for {n} world(s)")));
                }
                (0..n).map(|i| Scenes::Cases { phase, next: case as usize + i }).collect()
            }
            (None, Some(seed)) => {
                let last = i64::from(u32::MAX) - n as i64 + 1;
                if !(0..=last).contains(&seed) {
                    return Err(bad("seed", seed, &format!("an integer in 0..={last}")));
                }
                (0..n).map(|i| Scenes::Seeds { next: seed as u64 + i as u64 }).collect()
            }
            (None, None) => return Err(PyValueError::new_err("reset needs a seed or a case")),
        };
        let obs = self.obs;
        let observations: Result<Vec<Vec<f32>>, String> = py.detach(|| {
            self.worlds
                .par_iter_mut()
                .zip(scenes)
                .map(|(w, s)| {
                    w.scenes = s;
                    w.reset(n, obs)
                })
                .collect()
        });
        let observations = observations.map_err(PyValueError::new_err)?;
        let observations: Vec<f32> = observations.into_iter().flatten().collect();
        Ok(bytes_of(py, observations.into_iter(), f32::to_le_bytes))
    }

    /// Steps every world with its action (`actions`: float32 bytes, 2 per world). Returns
    /// (observations f32; numbers f64: rewards [worlds], gaps [worlds x humans], min_gap
    /// [worlds]; codes u8: outcomes [worlds: 0 none, 1 success, 2 collision, 3 timeout], resets
    /// [worlds: 0 or 1], discomfort [worlds x humans: 0 or 1]; empowerment f32 [worlds x humans]
    /// or None; rows [str or None] or None where no world ended; the exact references f64 [worlds
    /// x humans x (reach, options_free, map_exact)] or None; and the names of the measures asked
    /// for). Two packed buffers, not one per array: each array numpy reads costs the Python side
    /// about a microsecond, a tenth of an unscored world's step.
    #[pyo3(signature = (actions, autoreset=false))]
    #[allow(clippy::type_complexity)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: &[u8],
        autoreset: bool,
    ) -> PyResult<(
        Py<PyBytes>,
        Py<PyBytes>,
        Py<PyBytes>,
        Option<Py<PyBytes>>,
        Option<Vec<Option<String>>>,
        Option<Py<PyBytes>>,
        Vec<&'static str>,
    )> {
        let n = self.worlds.len();
        if actions.len() != n * 8 {
            return Err(bad(
                "action",
                format!("{} numbers", actions.len() / 4),
                &format!("shape ({n}, 2) of float32 for {n} world(s)"),
            ));
        }
        let actions: Vec<[f32; 2]> = actions
            .chunks_exact(8)
            .map(|c| {
                [f32::from_le_bytes([c[0], c[1], c[2], c[3]]), f32::from_le_bytes([c[4], c[5], c[6], c[7]])]
            })
            .collect();
        if let Some(a) = actions.iter().find(|a| !a.iter().all(|x| x.is_finite())) {
            return Err(bad("action", format!("{a:?}"), "finite numbers (vx, vy in units of v_pref)"));
        }
        let obs = self.obs;
        // In parallel where each world's step is work enough: waking rayon's workers costs more
        // than stepping 16 unscored worlds (about 4 us each) one after the other; from about 64
        // worlds, parallel wins again (they no longer fit the caches together).
        let scored = self.measures.has(Measure::Paper);
        let parallel = scored || self.measures.exact() || n >= PARALLEL_UNSCORED;
        let outs: Result<Vec<StepOut>, String> = py.detach(|| {
            let advance = |(w, a): (&mut World, [f32; 2])| w.advance(a, autoreset, n, obs);
            let advanced: Vec<Result<Advanced, String>> = if parallel {
                self.worlds.par_iter_mut().zip(actions).map(advance).collect()
            } else {
                self.worlds.iter_mut().zip(actions).map(advance).collect()
            };
            if scored {
                estimate_together(&mut self.worlds, &advanced);
            }
            // Every world that stepped is finished (its estimates recorded, an ended episode
            // marked) before a failure elsewhere is reported, so none is left half-stepped.
            let mut failure = None;
            let mut outs = Vec::with_capacity(n);
            for (world, advanced) in self.worlds.iter_mut().zip(advanced) {
                match advanced {
                    Ok(advanced) => outs.push(world.finish(advanced, obs)),
                    Err(e) => failure = failure.or(Some(e)),
                }
            }
            failure.map_or(Ok(outs), Err)
        });
        let outs = outs.map_err(PyRuntimeError::new_err)?;
        let humans = self.humans();
        // Per world and human: a reset world reports no gaps (+inf, no human near) and no scores
        // (NaN).
        let gaps = per_human(&outs, humans, |o, i| (!o.reset).then(|| o.gaps[i]), f64::INFINITY);
        // Each world's nearest human (+inf with none).
        let min_gaps =
            (0..n).map(|w| gaps[w * humans..(w + 1) * humans].iter().copied().fold(f64::INFINITY, f64::min));
        let discomfort = self.config.env.discomfort_dist;
        let empowerment = scored.then(|| {
            let values = per_human(&outs, humans, |o, i| o.empowerment.as_ref().map(|e| e[i]), f32::NAN);
            bytes_of(py, values.into_iter(), f32::to_le_bytes)
        });
        let exact = self.measures.exact().then(|| {
            let values = per_human(&outs, humans, |o, i| o.exact.as_ref().map(|e| e[i]), [f64::NAN; 3]);
            bytes_of(py, values.into_iter().flatten().collect::<Vec<f64>>().into_iter(), f64::to_le_bytes)
        });
        let observations = outs.iter().flat_map(|o| o.observation.iter().copied()).collect::<Vec<f32>>();
        // Rows only when some world ended (most steps end none).
        let rows = outs.iter().any(|o| o.row.is_some()).then(|| outs.iter().map(|o| o.row.clone()).collect());
        let numbers = outs.iter().map(|o| o.reward).chain(gaps.iter().copied()).chain(min_gaps);
        let codes =
            outs.iter().map(|o| outcome_code(o.outcome)).chain(outs.iter().map(|o| u8::from(o.reset)));
        let codes = codes.chain(gaps.iter().map(|&g| u8::from(g < discomfort)));
        Ok((
            bytes_of(py, observations.into_iter(), f32::to_le_bytes),
            bytes_of(py, numbers.collect::<Vec<f64>>().into_iter(), f64::to_le_bytes),
            bytes_of(py, codes.collect::<Vec<u8>>().into_iter(), u8::to_le_bytes),
            empowerment,
            rows,
            exact,
            self.measures.list().into_iter().map(|m| m.name()).collect(),
        ))
    }

    /// CrowdNav's summary (as `eval`'s summary.json) of every episode that ended in these worlds,
    /// as JSON (worlds made with `record_episodes`).
    fn summary(&self) -> PyResult<String> {
        if !self.record {
            return Err(PyRuntimeError::new_err(
                "summary(): these worlds keep no episodes; make them with record_episodes=True",
            ));
        }
        let mut ended: Vec<&(usize, u32, EpisodeSummary)> =
            self.worlds.iter().flat_map(|w| &w.ended).collect();
        ended.sort_by_key(|e| (e.0, e.1));
        let summaries: Vec<EpisodeSummary> = ended.iter().map(|e| e.2.clone()).collect();
        Ok(serde_json::to_string(&summarize(&self.config, &summaries)).expect("a summary serializes"))
    }
}

/// Runs an ONNX policy on CrowdNav's first `episodes` cases of `phase` (as `eval --policy
/// onnx:PATH`), in parallel; returns (summary JSON, episodes.csv text).
#[pyfunction]
#[pyo3(signature = (path, episodes, humans, scenario, visible, empowerment, config, phase="test"))]
#[allow(clippy::too_many_arguments)]
fn evaluate_onnx(
    py: Python<'_>,
    path: &str,
    episodes: i64,
    humans: i64,
    scenario: &str,
    visible: bool,
    empowerment: bool,
    config: Option<&str>,
    phase: &str,
) -> PyResult<(String, String)> {
    let phase = phase_of(phase)?;
    let capacity = phase.capacity().min(100_000) as i64;
    if !(1..=capacity).contains(&episodes) {
        return Err(bad("episodes", episodes, &format!("an integer in 1..={capacity}")));
    }
    let mut config = config_of(humans, scenario, visible, config)?;
    let name = OnnxName::of_path(Path::new(path)).map_err(|e| bad("policy", path, &e))?;
    let model = empowernav::policy::onnx_policy::OnnxModel::load(Path::new(path))
        .map_err(|e| PyValueError::new_err(format!("policy: {e}")))?;
    let mut models = LearnedModels::default();
    models.add_onnx(name, model);
    config.robot.policy = RobotPolicyKind::Onnx(name);
    config.robot.onnx_model = Some(path.into());
    let estimator = if empowerment { Some(shipped_estimator()?) } else { None };
    let cases: Vec<(usize, u32)> = (0..episodes as usize).map(|i| (i, phase.seed(i))).collect();
    let out = py
        .detach(|| run_cases(&config, estimator, &models, cases, 0, &|| {}))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let summary = serde_json::to_string(&out.summary).expect("a summary serializes");
    Ok((summary, out.episodes_csv()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Worlds>()?;
    m.add_function(wrap_pyfunction!(evaluate_onnx, m)?)?;
    Ok(())
}
