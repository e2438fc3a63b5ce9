//! A live session: the simulation as the visualiser drives it, without any rendering, so its
//! state changes are tested headless. The GUI edits [`LiveSettings`] and sends [`LiveCommand`]s;
//! [`apply`] brings the world in line; [`advance`] steps it in real time; [`LiveSeries`] keeps
//! what the plots show. UI-only state (selection, panels) stays in the GUI; [`view`] is the math
//! of its pan, zoom and gestures, here so that it is tested headless.

pub mod compare;
pub mod downloads;
pub mod edit;
pub mod export;
pub mod lessons;
pub mod link;
pub mod measure;
pub mod models;
pub mod opening;
pub mod playback;
pub mod replay;
pub mod series;
pub mod timeline;
pub mod view;

use std::path::Path;

use bevy::prelude::*;

use crate::config::{Config, RobotPolicyKind};
use crate::policy::make_robot_policy;
use crate::scenario::{ScenarioKind, SeedSpec, generate};
use crate::sim::env::{self, mean_empowerment_of};
use crate::sim::{Episode, MetricsPlugin, PolicyPlugin, ScoringPlugin, SimClock, SimConfig, SimPlugin};
pub use models::LiveModels;
pub use opening::Opening;
pub use playback::{LINGER_SECONDS, MAX_STEPS_PER_FRAME, Playback, SPEED_RANGE, StepClock};
pub use series::LiveSeries;
pub use timeline::{Frame, LiveTimeline};

/// The most humans the crowd slider offers.
pub const MAX_LIVE_HUMANS: i64 = 30;

/// What the user has chosen.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct LiveSettings {
    pub policy: RobotPolicyKind,
    pub humans: i64,
    pub scenario: ScenarioKind,
    pub visible: bool,
    pub seed: u32,
    /// A hand-made scene in force (edited, loaded from a file, a lesson's): episodes restart from
    /// it instead of the seed's. Choosing a seed, crowd size or scenario drops it.
    pub scene: Option<crate::scenario::Scene>,
    /// The measure the colours, the plot and the teaching view show.
    pub measure: crate::empowerment::Measure,
}

impl Default for LiveSettings {
    fn default() -> Self {
        Self {
            policy: RobotPolicyKind::Orca,
            humans: 5,
            scenario: ScenarioKind::CircleCrossing,
            visible: false,
            seed: SeedSpec::CrowdNavTest.seed(0),
            scene: None,
            measure: crate::empowerment::Measure::Paper,
        }
    }
}

/// What the live view measures of each state (the stochastic estimator where it loaded).
fn measuring(world: &World) -> measure::Measuring {
    measure::Measuring { stochastic: world.resource::<LiveModels>().stochastic.clone() }
}

/// Shows `m`: the series' colour values become its values, from the kept frames.
fn show_measure(world: &mut World, m: crate::empowerment::Measure) {
    world.resource_mut::<LiveSettings>().measure = m;
    let frames = &world.resource::<LiveTimeline>().frames;
    let humans = frames.first().map_or(0, |f| f.humans.len());
    let shown: Vec<Vec<f32>> =
        (0..humans).map(|h| frames.iter().filter_map(|f| f.value(h, m)).collect()).collect();
    world.resource_mut::<LiveSeries>().empowerment = shown;
}

/// Why a command was refused (nothing changed).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LiveError {
    #[error("{policy} is unavailable: {problem}")]
    Unavailable { policy: &'static str, problem: String },
    #[error("downloading {policy}'s model: it starts once it is in")]
    Downloading { policy: &'static str },
    #[error("humans = {0} is out of range: allowed 0..={MAX_LIVE_HUMANS}")]
    Humans(i64),
    #[error("CrowdNav test case {case} is out of range: allowed 0..={last}")]
    Case { case: u32, last: u64 },
    #[error("cannot place {0} humans")]
    Unplaceable(i64),
    #[error("compare mode: {0}")]
    Compare(String),
    #[error("replay: {0}")]
    Replay(String),
    #[error("{0}")]
    Lesson(String),
    #[error("there is no human {0} to take over")]
    NoHuman(usize),
    #[error("edit refused: {0}")]
    Edit(String),
    #[error("ONNX policy refused: {0}")]
    Onnx(String),
}

/// Opens compare mode on the live session's scene (its seed, crowd, scenario, visibility and
/// config): one pane per robot in `robots`. The live session pauses meanwhile.
pub fn open_compare(world: &mut World, robots: &[compare::PaneRobot]) -> Result<(), LiveError> {
    let config = world.resource::<SimConfig>().config.clone();
    let scene = match world.resource::<LiveTimeline>().scene.clone() {
        Some(scene) => scene,
        None => generate(&config.scenario_spec(), world.resource::<LiveSeries>().seed)
            .map_err(|e| LiveError::Compare(e.to_string()))?,
    };
    let models = world.resource::<LiveModels>().clone();
    for &r in robots {
        if let compare::PaneRobot::Policy(p) = r
            && let Some(problem) = models.problem(p)
        {
            return Err(LiveError::Unavailable { policy: p.name(), problem });
        }
    }
    let c = compare::Compare::new(&config, robots, &scene, &models)
        .map_err(|e| LiveError::Compare(e.to_string()))?;
    world.resource_mut::<compare::CompareMode>().0 = Some(c);
    world.resource_mut::<Playback>().playing = false;
    Ok(())
}

/// The results folder the visualiser lists (`gui --replay`, "Open results").
#[derive(Resource, Default)]
pub struct Replays {
    pub folder: Option<replay::ResultsFolder>,
    /// The row open now.
    pub open: Option<usize>,
}

/// Opens `folder` row `index`: re-simulated (and checked against the row) first, then loaded into
/// the live session with the folder's config and the row's seed, policy and visibility, and shown
/// in compare mode beside the same crowd without a robot.
pub fn open_replay(world: &mut World, index: usize) -> Result<(), LiveError> {
    let folder = world
        .resource::<Replays>()
        .folder
        .clone()
        .ok_or(LiveError::Replay("no results folder is open".into()))?;
    let row = folder.rows.get(index).cloned().ok_or(LiveError::Replay(format!("no row {index}")))?;
    let models = world.resource::<LiveModels>().clone();
    // Refused as a missing model, before any work (the browser then fetches it: `downloads`).
    if let Some(problem) = models.problem(row.policy) {
        return Err(LiveError::Unavailable { policy: row.policy.name(), problem });
    }
    folder
        .replay(&row, &models.models, models.paper(folder.has_walls(&row)).cloned())
        .map_err(|e| LiveError::Replay(e.to_string()))?;
    let config = folder.config_of(&row);
    let scene = folder.scene_of(&row).map_err(|e| LiveError::Replay(e.to_string()))?;
    let note = format!(
        "replay: {} case {} of {} (re-simulated: {} at {} s, as the folder says)",
        row.policy.name(),
        row.case,
        folder.dir.display(),
        row.outcome,
        row.time
    );
    load_scene(world, config, &scene, note)?;
    world.resource_mut::<Replays>().open = Some(index);
    // Shown beside its no-robot baseline, on a timeline (close compare for the live view of it).
    open_compare(world, &[compare::PaneRobot::Policy(row.policy), compare::PaneRobot::None])
}

/// Loads `scene` under `config` (its policy and visibility) into the live session, with `note` for
/// the user; the episode stays when it ends (no next seed).
fn load_scene(
    world: &mut World,
    config: Config,
    scene: &crate::scenario::Scene,
    note: String,
) -> Result<(), LiveError> {
    close_compare(world);
    let measure = world.resource::<LiveSettings>().measure;
    let settings = LiveSettings {
        policy: config.robot.policy,
        humans: scene.humans.len() as i64,
        scenario: config.scenario.kind,
        visible: config.robot.visible,
        seed: scene.seed,
        scene: None,
        measure,
    };
    start_episode(world, settings, config, scene, Some(note))?;
    let mut playback = world.resource_mut::<Playback>();
    playback.auto_next = false;
    playback.playing = true;
    Ok(())
}

/// The lesson open now (1-based), for the panel's title and text.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpenLesson(pub Option<usize>);

/// Opens lesson `n` (1-based): its scene, policy and visibility, and compare mode where it has panes.
pub fn open_lesson(world: &mut World, n: usize) -> Result<lessons::Lesson, LiveError> {
    let lesson = lessons::lesson(n).map_err(LiveError::Lesson)?;
    if let Some(problem) = world.resource::<LiveModels>().problem(lesson.policy) {
        return Err(LiveError::Unavailable { policy: lesson.policy.name(), problem });
    }
    match &lesson.scene {
        lessons::LessonScene::Made(scene) => {
            let mut config = Config::default();
            config.robot.policy = lesson.policy;
            config.robot.visible = lesson.visible;
            config.scenario.humans = scene.humans.len() as i64;
            load_scene(world, config, scene, format!("lesson {n}: {}", lesson.title))?;
            // Restarting the lesson restarts its scene.
            world.resource_mut::<LiveSettings>().scene = Some(scene.clone());
        }
        lessons::LessonScene::Seed { humans, seed } => {
            close_compare(world);
            let settings = LiveSettings {
                policy: lesson.policy,
                humans: *humans,
                scenario: ScenarioKind::CircleCrossing,
                visible: lesson.visible,
                seed: *seed,
                scene: None,
                measure: world.resource::<LiveSettings>().measure,
            };
            reset(world, settings)?;
            world.resource_mut::<Playback>().auto_next = false;
            world.resource_mut::<LiveSeries>().note = Some(format!("lesson {n}: {}", lesson.title));
        }
    }
    world.resource_mut::<OpenLesson>().0 = Some(n);
    if let Some(m) = lesson.measure {
        show_measure(world, m);
    }
    if let Some(panes) = &lesson.compare {
        open_compare(world, panes)?;
    }
    Ok(lesson)
}

/// Closes compare mode (the live session stays paused where it was).
pub fn close_compare(world: &mut World) {
    world.resource_mut::<compare::CompareMode>().0 = None;
}

/// A change the user asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum LiveCommand {
    /// Restart the episode with the current settings.
    Reset,
    /// Switch the robot's policy, keeping the episode going.
    SetPolicy(RobotPolicyKind),
    /// Change the crowd size (restarts).
    SetHumans(i64),
    SetScenario(ScenarioKind),
    /// Show or hide the robot from the humans, mid-episode.
    SetVisible(bool),
    SetSeed(u32),
    /// CrowdNav's test case i (seed 1000 + i).
    CrowdNavCase(u32),
    /// One step, paused or not (along the timeline first, when it is scrubbed back).
    Step,
    /// One step back along the timeline (pauses).
    StepBack,
    /// Shows kept step `k` (pauses); past the last kept step: follows the simulation again.
    Seek(usize),
    /// Opens compare mode on this scene with these panes.
    Compare(Vec<compare::PaneRobot>),
    CloseCompare,
    /// Lists a results folder (checking its models against `models_dir`).
    OpenResults {
        dir: std::path::PathBuf,
        models_dir: std::path::PathBuf,
    },
    /// Re-simulates and opens row `i` of the listed folder.
    Replay(usize),
    /// Lists the paper experiment's worst episodes compiled into the build.
    OpenPaperEpisodes,
    /// "Be the human": take human `i` over (`Some`), or hand it back to its policy (`None`).
    Control(Option<usize>),
    /// The controlled human's commanded velocity (m/s; clipped to its v_pref as it moves).
    Steer([f64; 2]),
    /// Shows this measure (colours, plot, teaching view), keeping the episode.
    SetMeasure(crate::empowerment::Measure),
    /// Opens lesson `n` (1-based).
    Lesson(usize),
    /// Hides the open lesson's text (its scene stays).
    CloseLesson,
    /// Changes the episode's initial scene and restarts it from there, paused.
    Edit(edit::SceneEdit),
    /// Plays this hand-made scene (checked first), from its start.
    LoadScene(crate::scenario::Scene),
    /// "Load ONNX policy...": a file's name (the policy is named after it) and bytes, checked
    /// against the contract, added to the policies and chosen. The same name again replaces it.
    LoadOnnx {
        file_name: String,
        bytes: Vec<u8>,
    },
}

impl LiveCommand {
    /// Whether it starts an episode anew (then the selected human and its teaching view go). The
    /// one list: [`apply`] keeps the episode for every other command, and the visualiser keeps
    /// the selection for them (switching the measure or loading an ONNX policy keeps both).
    pub fn restarts(&self) -> bool {
        matches!(
            self,
            Self::Reset
                | Self::SetHumans(_)
                | Self::SetScenario(_)
                | Self::SetSeed(_)
                | Self::CrowdNavCase(_)
                | Self::Replay(_)
                | Self::Lesson(_)
                | Self::Edit(_)
                | Self::LoadScene(_)
        )
    }
}

/// Which human a person drives, if any (see [`crate::sim::Controlled`]).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Control {
    pub human: Option<usize>,
    pub command: [f64; 2],
}

/// The live world: simulation, policies, metrics and scoring plus the session's resources.
pub struct LivePlugin {
    pub models: LiveModels,
}

impl Plugin for LivePlugin {
    fn build(&self, app: &mut App) {
        let estimator = self.models.estimator.clone();
        let map = estimator.as_ref().map(|e| e.config.map.clone()).unwrap_or_default();
        app.add_plugins((
            SimPlugin { config: Config::default() },
            PolicyPlugin,
            MetricsPlugin,
            // The exact references too: the measure selector shows any of them.
            ScoringPlugin {
                map,
                scorers: crate::sim::Scorers { estimator, exact: true },
                robot_present: true,
            },
        ))
        .insert_resource(self.models.clone())
        .init_resource::<LiveSettings>()
        .init_resource::<Playback>()
        .init_resource::<LiveSeries>()
        .init_resource::<Replays>()
        .init_resource::<LiveTimeline>()
        .init_resource::<Control>()
        .init_resource::<OpenLesson>()
        .init_resource::<compare::CompareMode>()
        .init_resource::<downloads::Downloads>();
    }
}

/// A headless live app (tests), with its first episode loaded.
pub fn headless_live_app(models: LiveModels) -> App {
    let mut app = App::empty();
    app.add_plugins(LivePlugin { models });
    apply(app.world_mut(), LiveCommand::Reset).expect("the default scene loads");
    app
}

/// The simulation config the settings ask for.
fn config_of(settings: &LiveSettings) -> Config {
    let mut config = Config::default();
    config.robot.policy = settings.policy;
    config.robot.visible = settings.visible;
    config.scenario.humans = settings.humans;
    config.scenario.kind = settings.scenario;
    config
}

/// The robot `kind` drives, from the session's models; the error says why it cannot.
fn robot_of(
    world: &World,
    kind: RobotPolicyKind,
    config: &Config,
) -> Result<Box<dyn crate::policy::RobotPolicy>, LiveError> {
    make_robot_policy(kind, config, &world.resource::<LiveModels>().models)
        .map_err(|problem| LiveError::Unavailable { policy: kind.name(), problem })
}

/// Checks a user's ONNX file (its name and its graph) and adds it to the session's policies.
fn load_onnx(world: &mut World, file_name: &str, bytes: &[u8]) -> Result<RobotPolicyKind, LiveError> {
    let refused = |e: String| LiveError::Onnx(format!("{file_name}: {e}"));
    let name = crate::config::OnnxName::of_path(Path::new(file_name)).map_err(refused)?;
    let model = crate::policy::onnx_policy::OnnxModel::from_bytes(bytes).map_err(refused)?;
    world.resource_mut::<LiveModels>().models.add_onnx(name, model);
    Ok(RobotPolicyKind::Onnx(name))
}

/// Applies one command. A refused one (a policy whose model is missing, an out-of-range crowd)
/// returns the message and changes nothing. One that needs a model the browser page has not
/// fetched yet starts its download and is applied once it is in ([`downloads`]); meanwhile the
/// answer is [`LiveError::Downloading`].
pub fn apply(world: &mut World, command: LiveCommand) -> Result<(), LiveError> {
    // Kept in case it has to wait; an ONNX file's bytes (up to 64 MiB) are not copied: loading
    // one never waits (it chooses its policy through a command of its own).
    let keep = (!matches!(command, LiveCommand::LoadOnnx { .. })).then(|| command.clone());
    match apply_now(world, command) {
        Err(LiveError::Unavailable { policy, problem }) => {
            if let (Some(kind), Some(command)) = (RobotPolicyKind::parse(policy), keep)
                && downloads::defer(world, kind, command)
            {
                return Err(LiveError::Downloading { policy: crate::policy::registry::label(kind) });
            }
            Err(LiveError::Unavailable { policy, problem })
        }
        result => result,
    }
}

fn apply_now(world: &mut World, command: LiveCommand) -> Result<(), LiveError> {
    let mut settings = world.resource::<LiveSettings>().clone();
    let restarts = command.restarts();
    match command {
        LiveCommand::SetPolicy(policy) => return set_policy(world, settings, policy),
        LiveCommand::SetMeasure(m) => {
            show_measure(world, m);
            return Ok(());
        }
        LiveCommand::SetVisible(visible) => {
            settings.visible = visible;
            *world.resource_mut::<LiveSettings>() = settings;
            env::set_visible(world, visible);
            return Ok(());
        }
        LiveCommand::Step => {
            let mut timeline = world.resource_mut::<LiveTimeline>();
            match timeline.cursor {
                Some(k) if k + 1 < timeline.frames.len() => timeline.cursor = Some(k + 1),
                Some(_) => timeline.cursor = None,
                None => step_once(world),
            }
            return Ok(());
        }
        LiveCommand::StepBack => {
            world.resource_mut::<Playback>().playing = false;
            let mut timeline = world.resource_mut::<LiveTimeline>();
            timeline.cursor = Some(timeline.shown().saturating_sub(1));
            return Ok(());
        }
        LiveCommand::Seek(k) => {
            world.resource_mut::<Playback>().playing = false;
            let mut timeline = world.resource_mut::<LiveTimeline>();
            timeline.cursor = (k < timeline.frames.len().saturating_sub(1)).then_some(k);
            return Ok(());
        }
        LiveCommand::Compare(robots) => return open_compare(world, &robots),
        LiveCommand::CloseCompare => {
            close_compare(world);
            return Ok(());
        }
        LiveCommand::OpenResults { dir, models_dir } => {
            let folder = replay::ResultsFolder::load(&dir).map_err(|e| LiveError::Replay(e.to_string()))?;
            folder.check_models(&models_dir, &[]).map_err(|e| LiveError::Replay(e.to_string()))?;
            *world.resource_mut::<Replays>() = Replays { folder: Some(folder), open: None };
            return Ok(());
        }
        LiveCommand::Replay(i) => return open_replay(world, i),
        LiveCommand::Control(human) => return take_control(world, human),
        LiveCommand::Steer(v) => return steer(world, v),
        LiveCommand::Lesson(n) => return open_lesson(world, n).map(|_| ()),
        LiveCommand::CloseLesson => {
            world.resource_mut::<OpenLesson>().0 = None;
            return Ok(());
        }
        LiveCommand::OpenPaperEpisodes => return open_paper_episodes(world),
        LiveCommand::Edit(change) => return edit_scene(world, settings, change),
        LiveCommand::LoadOnnx { file_name, bytes } => {
            let policy = load_onnx(world, &file_name, &bytes)?;
            return apply(world, LiveCommand::SetPolicy(policy));
        }
        LiveCommand::LoadScene(scene) => return play_scene(world, settings, scene),
        LiveCommand::SetHumans(n) => {
            if !(0..=MAX_LIVE_HUMANS).contains(&n) {
                return Err(LiveError::Humans(n));
            }
            settings.humans = n;
            settings.scene = None;
        }
        LiveCommand::SetScenario(kind) => {
            settings.scenario = kind;
            settings.scene = None;
        }
        LiveCommand::SetSeed(seed) => {
            settings.seed = seed;
            settings.scene = None;
        }
        LiveCommand::CrowdNavCase(i) => {
            let cases = SeedSpec::CrowdNavTest;
            cases
                .check(i as usize + 1)
                .map_err(|_| LiveError::Case { case: i, last: cases.capacity() - 1 })?;
            settings.seed = SeedSpec::CrowdNavTest.seed(i as usize);
            settings.scene = None;
        }
        LiveCommand::Reset => {}
    }
    debug_assert!(restarts, "only a command that restarts reaches the reset");
    reset(world, settings)
}

/// Switches the robot's policy mid-episode.
fn set_policy(
    world: &mut World,
    mut settings: LiveSettings,
    policy: RobotPolicyKind,
) -> Result<(), LiveError> {
    if let Some(problem) = world.resource::<LiveModels>().problem(policy) {
        return Err(LiveError::Unavailable { policy: policy.name(), problem });
    }
    settings.policy = policy;
    *world.resource_mut::<LiveSettings>() = settings.clone();
    let mut config = world.resource::<SimConfig>().config.clone();
    config.robot.policy = policy;
    let brain = robot_of(world, policy, &config)?;
    env::set_policy(world, brain);
    Ok(())
}

/// Takes human `human` over (or gives it back: none).
fn take_control(world: &mut World, human: Option<usize>) -> Result<(), LiveError> {
    let previous = world.resource::<Control>().human;
    if let Some(p) = previous {
        env::set_control(world, p, None);
    }
    if let Some(i) = human
        && !env::set_control(world, i, Some(bevy::math::DVec2::ZERO))
    {
        *world.resource_mut::<Control>() = Control::default();
        return Err(LiveError::NoHuman(i));
    }
    *world.resource_mut::<Control>() = Control { human, command: [0.0, 0.0] };
    Ok(())
}

/// The controlled human's velocity command.
fn steer(world: &mut World, v: [f64; 2]) -> Result<(), LiveError> {
    if !v.iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    let Some(i) = world.resource::<Control>().human else { return Ok(()) };
    env::set_control(world, i, Some(bevy::math::DVec2::from(v)));
    world.resource_mut::<Control>().command = v;
    Ok(())
}

/// Edits the scene in force and restarts it, paused.
fn edit_scene(
    world: &mut World,
    mut settings: LiveSettings,
    change: edit::SceneEdit,
) -> Result<(), LiveError> {
    if world.resource::<compare::CompareMode>().0.is_some() {
        return Err(LiveError::Edit("close compare mode to edit the scene".into()));
    }
    let scene =
        world.resource::<LiveTimeline>().scene.clone().ok_or(LiveError::Edit("no scene is loaded".into()))?;
    let humans = world.resource::<SimConfig>().config.humans.clone();
    let edited = edit::edited(&scene, &change, &humans, MAX_LIVE_HUMANS as usize).map_err(LiveError::Edit)?;
    // Edits keep the seed the scene was first drawn from (it also seeds the estimator).
    let from = settings.seed;
    settings.humans = edited.humans.len() as i64;
    settings.scene = Some(edited);
    reset(world, settings)?;
    world.resource_mut::<Playback>().playing = false;
    world.resource_mut::<LiveSeries>().note =
        Some(format!("edited scene (from seed {from}; no longer that seed's)"));
    Ok(())
}

/// Plays a hand-made scene (checked as a scene file is).
fn play_scene(
    world: &mut World,
    mut settings: LiveSettings,
    scene: crate::scenario::Scene,
) -> Result<(), LiveError> {
    crate::config::scene::check_scene(&scene).map_err(|e| LiveError::Edit(e.to_string()))?;
    if scene.humans.len() > MAX_LIVE_HUMANS as usize {
        return Err(LiveError::Humans(scene.humans.len() as i64));
    }
    settings.humans = scene.humans.len() as i64;
    settings.seed = scene.seed;
    settings.scene = Some(scene);
    reset(world, settings)?;
    world.resource_mut::<LiveSeries>().note = Some("a hand-made scene".into());
    Ok(())
}

/// Lists the paper's worst episodes (compiled in) to replay.
fn open_paper_episodes(world: &mut World) -> Result<(), LiveError> {
    let folder = replay::ResultsFolder::from_texts(
        "the paper's experiment (docs/paper, worst episodes)",
        include_str!("../../docs/paper/run.json"),
        include_str!("../../docs/paper/worst_episodes.csv"),
    )
    .map_err(|e| LiveError::Replay(e.to_string()))?;
    *world.resource_mut::<Replays>() = Replays { folder: Some(folder), open: None };
    Ok(())
}

/// Widens a circle too small for its crowd up front (in 0.5 m steps); true if it did.
fn widen_for_crowd(config: &mut Config) -> bool {
    if config.scenario.kind != ScenarioKind::CircleCrossing {
        return false;
    }
    let needed = config.scenario_spec().circle_radius_needed();
    if needed <= config.scenario.circle_radius {
        return false;
    }
    config.scenario.circle_radius = (needed * 2.0).ceil() / 2.0;
    true
}

/// Loads the scene the settings ask for. A crowd that cannot be placed tries the next seeds, then
/// a wider circle, and says so in [`LiveSeries::note`].
fn reset(world: &mut World, settings: LiveSettings) -> Result<(), LiveError> {
    if let Some(problem) = world.resource::<LiveModels>().problem(settings.policy) {
        return Err(LiveError::Unavailable { policy: settings.policy.name(), problem });
    }
    let mut config = config_of(&settings);
    if let Some(scene) = settings.scene.clone() {
        config.scenario.humans = scene.humans.len() as i64;
        return start_episode(world, settings, config, &scene, None);
    }
    let mut note = widen_for_crowd(&mut config).then(|| {
        format!(
            "{} humans do not fit the default circle; widened to radius {:.1} m",
            settings.humans, config.scenario.circle_radius
        )
    });
    let scene = 'found: {
        loop {
            let spec = config.scenario_spec();
            for k in 0..5u32 {
                let seed = settings.seed.wrapping_add(k);
                if let Ok(scene) = generate(&spec, seed) {
                    if k > 0 {
                        note = Some(format!(
                            "seed {} cannot place {} humans; showing seed {seed}",
                            settings.seed, settings.humans
                        ));
                    }
                    break 'found scene;
                }
            }
            // Widen the circle (or square) until the crowd fits.
            if config.scenario.circle_radius >= 20.0 {
                return Err(LiveError::Unplaceable(settings.humans));
            }
            config.scenario.circle_radius += 0.5;
            config.scenario.square_width += 1.0;
            note = Some(format!(
                "{} humans do not fit the default scene; widened to radius {:.1} m / width {:.0} m",
                settings.humans, config.scenario.circle_radius, config.scenario.square_width
            ));
        }
    };
    start_episode(world, settings, config, &scene, note)
}

/// Starts `scene` under `config` with `settings` in force.
fn start_episode(
    world: &mut World,
    settings: LiveSettings,
    config: Config,
    scene: &crate::scenario::Scene,
    note: Option<String>,
) -> Result<(), LiveError> {
    env::configure(world, config.clone());
    *world.resource_mut::<LiveSettings>() = settings.clone();
    let policy = robot_of(world, settings.policy, &config)?;
    let estimator = world.resource::<LiveModels>().paper(!scene.obstacles.is_empty()).cloned();
    world.resource_mut::<crate::sim::scoring::Scoring>().use_estimator(estimator);
    env::reset_world(world, scene, policy, settings.visible);
    *world.resource_mut::<LiveSeries>() = LiveSeries {
        empowerment: vec![Vec::new(); scene.humans.len()],
        seed: scene.seed,
        note,
        ..Default::default()
    };
    restart_timeline(world, scene);
    *world.resource_mut::<Control>() = Control::default();
    let mut playback = world.resource_mut::<Playback>();
    playback.clock.reset();
    playback.shown_finished = 0.0;
    Ok(())
}

/// A new episode's timeline: its scene and first frame.
fn restart_timeline(world: &mut World, scene: &crate::scenario::Scene) {
    let first = timeline::Frame::unscored(&env::observe_world(world), true, None);
    *world.resource_mut::<LiveTimeline>() =
        LiveTimeline { scene: Some(scene.clone()), frames: vec![first], ..Default::default() };
}

/// One simulation step (none once the episode is over), recorded into the series and the timeline.
fn step_once(world: &mut World) {
    if world.resource::<Episode>().is_done() {
        return;
    }
    let time = world.resource::<SimClock>().global_time;
    let gaps = env::step_world(world).gaps.clone();
    let discomfort_dist = world.resource::<SimConfig>().config.env.discomfort_dist;
    let (seed, step) = (world.resource::<LiveSeries>().seed, world.resource::<SimClock>().step);
    let measuring = measuring(world);
    // The step scored the state it started from (the last kept frame) and measured its gaps.
    let mut last = world.resource_mut::<LiveTimeline>().frames.pop().expect("a timeline has its first frame");
    last.score(world, &measuring, seed, step, &gaps);
    let shown = world.resource::<LiveSettings>().measure;
    let mean_empowerment = mean_empowerment_of(world);
    let mut series = world.resource_mut::<LiveSeries>();
    series.mean_empowerment = mean_empowerment;
    series.times.push(time);
    series.empowerment.resize(last.humans.len(), Vec::new());
    for (i, line) in series.empowerment.iter_mut().enumerate() {
        // A step whose value is not known adds none.
        line.extend(last.value(i, shown));
    }
    series.discomforted_now = last.discomforted(discomfort_dist);
    let now = series.discomforted_now.clone();
    series.discomfort.extend(now.into_iter().map(|i| (time, i)));
    let outcome = world.resource::<Episode>().outcome;
    let next = timeline::Frame::unscored(&env::observe_world(world), true, outcome);
    let mut timeline = world.resource_mut::<LiveTimeline>();
    timeline.frames.push(last);
    timeline.frames.push(next);
}

/// Advances the session by `real_seconds` of wall time at the playback speed.
pub fn advance(world: &mut World, real_seconds: f64) {
    let dt = world.resource::<SimConfig>().config.env.time_step;
    let mut playback = world.resource_mut::<Playback>();
    if !playback.playing {
        return;
    }
    playback.speed = playback.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
    // Scrubbed back: play the kept steps first, then follow the simulation again.
    if world.resource::<LiveTimeline>().cursor.is_some() {
        let speed = world.resource::<Playback>().speed;
        let mut timeline = world.resource_mut::<LiveTimeline>();
        let mut clock = std::mem::take(&mut timeline.clock);
        let last_scored = timeline.frames.len().saturating_sub(2);
        clock.play(real_seconds, speed, dt, || match timeline.cursor {
            Some(k) if k < last_scored => {
                timeline.cursor = Some(k + 1);
                true
            }
            _ => {
                timeline.cursor = None;
                false
            }
        });
        timeline.clock = clock;
        return;
    }
    if world.resource::<Episode>().is_done() {
        // A person driving a human keeps their episode (and their human), a hand-made scene stays.
        let driving =
            world.resource::<Control>().human.is_some() || world.resource::<LiveSettings>().scene.is_some();
        let mut playback = world.resource_mut::<Playback>();
        playback.shown_finished += real_seconds.max(0.0);
        if playback.auto_next && playback.shown_finished >= LINGER_SECONDS && !driving {
            let seed = world.resource::<LiveSeries>().seed.wrapping_add(1);
            // The next seed always loads (a crowd that does not fit moves on or widens).
            let _ = apply(world, LiveCommand::SetSeed(seed));
        }
        return;
    }
    let mut playback = world.resource_mut::<Playback>();
    let speed = playback.speed;
    let mut clock = std::mem::take(&mut playback.clock);
    clock.play(real_seconds, speed, dt, || {
        step_once(world);
        !world.resource::<Episode>().is_done()
    });
    world.resource_mut::<Playback>().clock = clock;
}
