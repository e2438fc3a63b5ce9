//! CrowdNav's own recorded episodes (tests/data/crowdnav), reproduced step by step.

mod common;

use empowernav::config::{Config, RobotPolicyKind};
use empowernav::metrics::Outcome;
use empowernav::metrics::StepEvent;
use empowernav::policy::make_robot_policy;
use empowernav::scenario::generate;
use empowernav::sim::{Env, Observation};
use serde_json::Value;

fn xy(state: &Value) -> [f64; 2] {
    [state["px"].as_f64().unwrap(), state["py"].as_f64().unwrap()]
}

fn positions(observation: &Observation) -> ([f64; 2], Vec<[f64; 2]>) {
    (
        observation.robot.position.to_array(),
        observation.humans.iter().map(|h| h.position.to_array()).collect(),
    )
}

#[test]
fn recorded_episodes_are_reproduced_step_by_step() {
    let files = common::reference_files("crowdnav");
    assert!(files.len() >= 4, "expected CrowdNav episodes");
    for path in files {
        let episode: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let mut config = Config::default();
        config.robot.policy = match episode["robot_policy"].as_str().unwrap() {
            "orca" => RobotPolicyKind::Orca,
            "linear" => RobotPolicyKind::Linear,
            other => panic!("{name}: unknown policy {other}"),
        };
        config.robot.visible = episode["robot_visible"].as_bool().unwrap();
        let seed = episode["numpy_seed"].as_u64().unwrap() as u32;
        let steps = episode["steps"].as_array().unwrap();
        config.scenario.humans = steps[0]["humans"].as_array().unwrap().len() as i64;

        let scene = generate(&config.scenario_spec(), seed).unwrap();
        // The generated scene is CrowdNav's to the last bit.
        for (h, r) in scene.humans.iter().zip(steps[0]["humans"].as_array().unwrap()) {
            assert_eq!(h.position, xy(r), "{name}: initial position");
        }

        let mut env = Env::new(config.clone());
        let policy = make_robot_policy(config.robot.policy, &config, &Default::default()).unwrap();
        env.reset(&scene, policy, config.robot.visible);
        let mut worst: f64 = 0.0;
        for (k, reference) in steps.iter().enumerate().skip(1) {
            assert!(!env.is_done(), "{name}: ended early at {k}");
            let step = env.step();
            let (robot, humans) = positions(&step.observation);
            let mut err = (robot[0] - xy(&reference["robot"])[0])
                .abs()
                .max((robot[1] - xy(&reference["robot"])[1]).abs());
            for (h, r) in humans.iter().zip(reference["humans"].as_array().unwrap()) {
                err = err.max((h[0] - xy(r)[0]).abs()).max((h[1] - xy(r)[1]).abs());
            }
            if k <= 20 {
                assert!(err < 1e-3, "{name}: step {k}: error {err:e}");
            }
            worst = worst.max(err);
            // The same reward and info as CrowdNav's env.step.
            let info = match step.event {
                StepEvent::Nothing => "Nothing",
                StepEvent::Danger(dmin) => {
                    let expected = reference["dmin"].as_f64().unwrap();
                    assert!((dmin - expected).abs() < 1e-9, "{name}: step {k}: dmin {dmin} vs {expected}");
                    "Too close"
                }
                StepEvent::Done(Outcome::Collision) => "Collision",
                StepEvent::Done(Outcome::Timeout) => "Timeout",
                StepEvent::Done(Outcome::Success) => "Reaching goal",
            };
            assert_eq!(info, reference["info"].as_str().unwrap(), "{name}: step {k}: info");
            let reward = reference["reward"].as_f64().unwrap();
            assert!((step.reward - reward).abs() < 1e-12, "{name}: step {k}: reward");
        }
        let outcome = env.outcome();
        let expected = match episode["result"].as_str().unwrap() {
            "Collision" => Outcome::Collision,
            "Timeout" => Outcome::Timeout,
            _ => Outcome::Success,
        };
        assert_eq!(outcome, Some(expected), "{name}: outcome");
        eprintln!("{name:<28} {} steps, worst position error {worst:e}", steps.len() - 1);
    }
}
