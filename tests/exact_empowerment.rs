//! The exact empowerment references (`empowerment::exact`) on the sanity scenes and on random
//! crowds: what the definitions imply, and the theorem that an invisible robot can only cut a
//! human's options (options_free never above the no-robot world's at the same step).

use std::path::Path;

use empowernav::config::{Config, RobotPolicyKind, scene::load_scene};
use empowernav::metrics::ExactValues;
use empowernav::policy::make_robot_policy;
use empowernav::scenario::{ScenarioKind, Scene, SeedSpec, generate};
use empowernav::sim::{Env, Scorers};
use proptest::prelude::*;

const EXACT: Scorers = Scorers { estimator: None, exact: true };

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/validity").join(name);
    load_scene(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every step's references, `[steps][humans]`, of `scene` with `policy` (invisible robot).
fn run(config: &Config, scene: &Scene, policy: RobotPolicyKind) -> Vec<Vec<ExactValues>> {
    let mut config = config.clone();
    config.scenario.humans = scene.humans.len() as i64;
    let mut env = Env::with_estimator(config.clone(), EXACT);
    let result = env.run(scene, make_robot_policy(policy, &config, &Default::default()).unwrap(), false);
    result.metrics.exact.chunks(scene.humans.len()).map(<[_]>::to_vec).collect()
}

fn run_without_robot(config: &Config, scene: &Scene, steps: usize) -> Vec<Vec<ExactValues>> {
    let mut config = config.clone();
    config.scenario.humans = scene.humans.len() as i64;
    let mut env = Env::without_robot(config, EXACT);
    let result = env.run_without_robot(scene, steps);
    result.metrics.exact.chunks(scene.humans.len()).map(<[_]>::to_vec).collect()
}

#[test]
fn a_lone_walker_and_a_lone_stander_have_every_option_and_no_map_information() {
    let ln33 = 33f64.ln();
    for name in ["lone-walker.json", "lone-stander.json", "robot-4m-away.json"] {
        let steps = run(&Config::default(), &scene(name), RobotPolicyKind::Linear);
        assert!(steps.len() > 10, "{name}: {} steps", steps.len());
        for (t, step) in steps.iter().enumerate() {
            let v = step[0];
            assert!((v.reach - ln33).abs() < 1e-9, "{name} step {t}: reach {}", v.reach);
            assert_eq!(v.options_free, 33, "{name} step {t}");
            assert_eq!(v.map_exact, 0.0, "{name} step {t}");
        }
    }
}

#[test]
fn a_boxed_in_human_and_a_passed_human_lose_options() {
    let ln33 = 33f64.ln();
    let boxed = run(&Config::default(), &scene("boxed-in.json"), RobotPolicyKind::Linear);
    for (t, step) in boxed.iter().enumerate() {
        assert!(step[0].reach < ln33 - 1e-9, "boxed-in step {t}: reach {}", step[0].reach);
        assert!(step[0].options_free < 33, "boxed-in step {t}");
        // Standing still is never blocked; boxed in this tight, no step leaves the start at all,
        // so every action gives the same next map: map_exact is 0, as the definition says.
        assert!(step[0].options_free >= 1, "boxed-in step {t}");
    }
    // The robot passes 0.2 m from a standing human: some step cuts its options, the first do not.
    let passed = run(&Config::default(), &scene("robot-passes.json"), RobotPolicyKind::Linear);
    assert_eq!(passed[0][0].options_free, 33, "the robot starts 6 m away");
    assert!(
        passed.iter().any(|s| s[0].options_free < 33 && s[0].reach < ln33),
        "the robot never cut an option"
    );
}

#[test]
fn the_references_are_deterministic() {
    let s = scene("head-on.json");
    let a = run(&Config::default(), &s, RobotPolicyKind::Orca);
    let b = run(&Config::default(), &s, RobotPolicyKind::Orca);
    assert_eq!(a, b);
    // Two walkers meeting head on see each other coming: their maps carry the other.
    assert!(a.iter().any(|s| s[0].map_exact > 0.0));
}

/// Random crowds of CrowdNav's two scenarios: the same humans with the invisible robot (which
/// they never react to) and with no robot at all.
fn theorem_holds(seed: u32, humans: i64, square: bool, linear: bool) -> Result<(), TestCaseError> {
    let mut config = Config::default();
    config.scenario.humans = humans;
    config.scenario.kind = if square { ScenarioKind::SquareCrossing } else { ScenarioKind::CircleCrossing };
    let spec = config.scenario_spec();
    let Some(&seed) = SeedSpec::Base(u64::from(seed)).placeable(&spec, 1).first() else { return Ok(()) };
    let scene = generate(&spec, seed).expect("placeable");
    let policy = if linear { RobotPolicyKind::Linear } else { RobotPolicyKind::Orca };
    let with = run(&config, &scene, policy);
    let without = run_without_robot(&config, &scene, with.len());
    prop_assert!(!with.is_empty());
    for (t, (a, b)) in with.iter().zip(&without).enumerate() {
        for (k, (a, b)) in a.iter().zip(b).enumerate() {
            prop_assert!(
                a.options_free <= b.options_free,
                "seed {seed}, step {t}, human {k}: {} free with the invisible robot, {} without",
                a.options_free,
                b.options_free
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]
    #[test]
    fn an_invisible_robot_never_frees_an_option(
        seed in 0u32..1_000_000, humans in 1i64..=6, square: bool, linear: bool,
    ) {
        theorem_holds(seed, humans, square, linear)?;
    }
}

/// `empowernav empowerment validate` on a small sample: its files, the stochastic estimator's lone
/// walker (at most 0.1 nats), the theorem's rate, and a refused bad config.
#[test]
fn the_validity_report_is_written_and_judges_the_lone_walker() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("validity.toml");
    std::fs::write(
        &config,
        "policies = [\"orca\", \"linear\"]\ncrowd_sizes = [5]\nepisodes = 1\nbootstrap_resamples = 100\n",
    )
    .unwrap();
    let out = dir.path().join("report");
    let run = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .current_dir(root)
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&[
        "empowerment".as_ref(),
        "validate".as_ref(),
        "--config".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "report.md",
        "validity.json",
        "SHA256SUMS",
        "figures/scatter_paper_reach.png",
        "figures/scatter_stochastic_map_exact.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} is missing");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validity.json")).unwrap()).unwrap();
    let walker = v["scenes"].as_array().unwrap().iter().find(|s| s["scene"] == "lone-walker.json").unwrap();
    let measure = |name: &str| {
        walker["measures"].as_array().unwrap().iter().find(|m| m["measure"] == name).unwrap().clone()
    };
    let stochastic = measure("stochastic");
    assert!(stochastic["max"].as_f64().unwrap() <= 0.1, "stochastic lone walker: {stochastic}");
    assert_eq!(stochastic["pass"], true);
    assert_eq!(measure("reach")["pass"], true);
    // With walls: reach sees the doorway, and the drop when the robot blocks it.
    for wall_scene in ["in-a-doorway.json", "doorway-blocked.json"] {
        let s = v["scenes"].as_array().unwrap().iter().find(|s| s["scene"] == wall_scene).unwrap();
        let reach = s["measures"].as_array().unwrap().iter().find(|m| m["measure"] == "reach").unwrap();
        assert_eq!(reach["pass"], true, "{wall_scene}: {reach}");
    }
    assert_eq!(measure("paper")["pass"], false, "the paper's estimator gives a lone walker about 4 nats");
    assert_eq!(v["invisible_robot"][0]["violations"], 0, "the theorem");
    assert!(v["sample_human_steps"].as_u64().unwrap() > 100);
    // A bad config is refused before anything runs, naming the field.
    std::fs::write(&config, "episodes = 0\n").unwrap();
    let o = run(&[
        "empowerment".as_ref(),
        "validate".as_ref(),
        "--config".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        dir.path().join("bad").as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("episodes = 0 is out of range"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!dir.path().join("bad").exists(), "nothing written");
}

/// Bad `[exact]` fields and an unknown measure are refused before anything runs.
#[test]
fn bad_exact_fields_and_unknown_measures_are_refused_by_name() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("c.toml");
    let eval = |extra: &[&str]| {
        let mut args = vec!["eval", "--policy", "linear", "--episodes", "1", "--out"];
        let out = dir.path().join("out");
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .current_dir(root)
            .args(&args)
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).to_string())
    };
    for (toml, message) in [
        ("[exact]\nhorizon = 0.3", "exact.horizon = 0.3 is out of range"),
        ("[exact]\nheadings = 0", "exact.headings = 0 is out of range: allowed an integer in 1..=64"),
        ("[exact]\nspeeds = [1.5]", "exact.speeds[0] = 1.5 is out of range: allowed a number in (0, 1]"),
        ("[exact]\ncell = 0", "exact.cell = 0 is out of range"),
        ("[exact]\nquantum = inf", "exact.quantum = inf is out of range"),
    ] {
        std::fs::write(&config, toml).unwrap();
        let (code, err) = eval(&["--config", config.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{toml}: {err}");
        assert!(err.contains(message), "{toml}: {err}");
    }
    let (code, err) = eval(&["--measures", "reach,options"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(
            "unknown measure \"options\": allowed a comma-separated list of paper, reach, map_exact"
        ),
        "{err}"
    );
    assert!(!dir.path().join("out").exists(), "nothing ran");
}
