//! A learned policy is one file and one registration line (`policy::registry`): a dummy one
//! registered here appears in every list a user sees (the CLI's, the menus') and loads, runs and
//! reports its problems through `LearnedModels` like the built-ins.

use std::path::Path;
use std::sync::Arc;

use bevy::math::DVec2;
use empowernav::config::{Config, PolicySpec, RobotPolicyKind};
use empowernav::policy::registry::{self, LearnedPolicy, LoadedPolicy};
use empowernav::policy::{LearnedModels, ModelDirs, RobotObservation, RobotPolicy, make_robot_policy};
use empowernav::store::StoreError;

/// The dummy: walks straight at its goal at the speed its model folder's `speed.txt` holds.
struct Walker;

#[derive(Debug)]
struct WalkerModel(f64);

struct WalkerRobot(f64);

impl RobotPolicy for WalkerRobot {
    fn name(&self) -> &'static str {
        "walker"
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        (ob.robot.goal - ob.robot.position).normalize_or_zero() * self.0
    }
}

impl LoadedPolicy for WalkerModel {
    fn robot(&self, _: RobotPolicyKind, _: &Config) -> Box<dyn RobotPolicy> {
        Box::new(WalkerRobot(self.0))
    }
}

impl LearnedPolicy for Walker {
    fn name(&self) -> &'static str {
        "walker"
    }

    fn label(&self) -> &'static str {
        "Walker"
    }

    fn files(&self) -> &'static [&'static str] {
        &["speed.txt"]
    }

    fn load(&self, dir: &Path) -> Result<Arc<dyn LoadedPolicy>, StoreError> {
        let path = dir.join("speed.txt");
        let text = std::fs::read_to_string(&path).map_err(StoreError::io(&path))?;
        let speed: f64 =
            text.trim().parse().map_err(|_| StoreError::io(&path)(std::io::ErrorKind::InvalidData.into()))?;
        Ok(Arc::new(WalkerModel(speed)))
    }
}

static WALKER: Walker = Walker;

#[test]
fn a_dummy_policy_registered_in_one_line_is_listed_loaded_and_run() {
    let walker = RobotPolicyKind::parse("walker").unwrap();
    // Before: not a policy, and the CLI's list says what is.
    let before = registry::check(walker).unwrap_err();
    assert!(
        before.contains("orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e or onnx:NAME"),
        "{before}"
    );
    assert!(LearnedModels::load_for(&[walker], &ModelDirs::default()).is_err());

    registry::register(&WALKER).unwrap(); // the one line

    assert!(registry::register(&WALKER).unwrap_err().contains("already registered"));
    assert_eq!(
        registry::names_allowed(),
        "orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e, walker or onnx:NAME"
    );
    assert!(registry::kinds().contains(&walker), "the menus list it");
    assert_eq!(registry::label(walker), "Walker");
    assert_eq!(PolicySpec::parse("walker").unwrap().kind, walker);
    registry::check(walker).unwrap();

    // Its model folder: missing, then there.
    let tmp = tempfile::tempdir().unwrap();
    let dirs = ModelDirs::under(tmp.path());
    let missing = LearnedModels::load_for(&[walker], &dirs).unwrap_err();
    assert!(missing.contains("the Walker model") && missing.contains("speed.txt"), "{missing}");
    let all = LearnedModels::load_all(&dirs);
    assert!(all.problem(walker).unwrap().contains("speed.txt"), "the menus say why it is off");
    std::fs::create_dir(tmp.path().join("walker")).unwrap();
    std::fs::write(tmp.path().join("walker/speed.txt"), "0.5\n").unwrap();
    let models = LearnedModels::load_for(&[walker], &dirs).unwrap();
    assert!(models.get(walker).is_some() && models.problem(walker).is_none());
    assert_eq!(models.model::<WalkerModel>(walker).unwrap().0, 0.5);
    assert_eq!(dirs.files_of(&[walker]), vec![tmp.path().join("walker/speed.txt")]);

    // It drives a robot: 0.5 m/s straight up, CrowdNav's robot from (0, -4) to (0, 4).
    let mut config = Config::default();
    config.robot.policy = walker;
    config.scenario.humans = 0;
    let scene = empowernav::scenario::generate(&config.scenario_spec(), 1000).unwrap();
    let mut env = empowernav::sim::Env::new(config.clone());
    env.reset(&scene, make_robot_policy(walker, &config, &models).unwrap(), false);
    let mut robot = Default::default();
    for _ in 0..4 {
        robot = env.step().observation.robot;
    }
    let robot: empowernav::policy::FullState = robot;
    assert!((robot.position.y - (-4.0 + 4.0 * 0.25 * 0.5)).abs() < 1e-9, "{:?}", robot.position);
    assert!(robot.position.x.abs() < 1e-9);
}

#[test]
fn an_unregistered_name_is_refused_naming_the_policies_there_are() {
    let teleport = RobotPolicyKind::parse("teleport").unwrap();
    let why = LearnedModels::default().problem(teleport).unwrap();
    assert!(
        why.starts_with("`teleport` is not a policy: allowed orca, linear, sarl, sac, sarl-walls, sac-walls"),
        "{why}"
    );
    assert!(make_robot_policy(teleport, &Config::default(), &LearnedModels::default()).is_err());
    assert!(registry::register(&BadName).unwrap_err().contains("lower-case"));
}

struct BadName;

impl LearnedPolicy for BadName {
    fn name(&self) -> &'static str {
        "Bad Name"
    }

    fn label(&self) -> &'static str {
        "Bad"
    }

    fn files(&self) -> &'static [&'static str] {
        &[]
    }

    fn load(&self, _: &Path) -> Result<Arc<dyn LoadedPolicy>, StoreError> {
        unreachable!("never registered")
    }
}

#[test]
fn the_cli_lists_the_registered_policies_when_refusing_a_name() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(["eval", "--policy", "teleport", "--episodes", "1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "`teleport` is not a policy: allowed orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e or onnx:NAME"
        ),
        "{err}"
    );
    // A learned policy's folder by name, checked as a name.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(["eval", "--policy", "sarl", "--model", "teleport=/tmp", "--episodes", "1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--model teleport=/tmp: `teleport` is not a policy"));
}

#[test]
fn an_experiment_names_a_learned_policys_folder_by_its_name_and_nothing_else() {
    use empowernav::experiment::ExperimentConfig;
    let parse = |text: &str| empowernav::config::parse_toml::<ExperimentConfig>(text).unwrap();
    let config = parse("[models]\nsarl = \"elsewhere/sarl\"\n");
    let dirs = config.models.policy_dirs().unwrap();
    assert_eq!(dirs.dir("sarl"), std::path::PathBuf::from("elsewhere/sarl"));
    assert_eq!(dirs.dir("sac"), std::path::PathBuf::from("assets/models/sac"));
    // A misspelt key is no policy: refused naming it, before any work.
    let err = parse("[models]\nsarll = \"x\"\n").validate().unwrap_err().to_string();
    assert!(err.contains("models.sarll") && err.contains("`sarll` is not a policy"), "{err}");
}
