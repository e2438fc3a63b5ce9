//! The scenarios with walls: every one draws valid, seeded scenes, and in its episodes no agent
//! passes through a wall, a robot that drives into one has collided, and ORCA's humans keep off
//! them.

use bevy::math::DVec2;
use empowernav::config::scene::check_scene;
use empowernav::config::{Config, RobotPolicyKind};
use empowernav::metrics::Outcome;
use empowernav::policy::{Linear, make_robot_policy};
use empowernav::scenario::{AgentInit, ScenarioKind, Scene, generate};
use empowernav::sim::Env;
use empowernav::walls::Walls;

fn config(kind: ScenarioKind, humans: i64) -> Config {
    let mut config = Config::default();
    config.scenario.kind = kind;
    config.scenario.humans = humans;
    config
}

#[test]
fn every_scenario_draws_checked_seeded_scenes_and_names_parse() {
    for kind in ScenarioKind::ALL {
        assert_eq!(ScenarioKind::parse(kind.short_name()), Some(kind));
        assert_eq!(ScenarioKind::parse(kind.name()), Some(kind));
        let spec = config(kind, 5).scenario_spec();
        for seed in 0..40 {
            let scene = generate(&spec, seed).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
            assert_eq!(scene, generate(&spec, seed).unwrap(), "{}: a seed is one scene", kind.name());
            assert_eq!(scene.humans.len(), 5);
            assert_eq!(!scene.obstacles.is_empty(), kind.has_walls(), "{} seed {seed}", kind.name());
            check_scene(&scene).unwrap_or_else(|e| panic!("{} seed {seed}: {e}", kind.name()));
        }
        let a = generate(&spec, 1).unwrap();
        let b = generate(&spec, 2).unwrap();
        assert_ne!(a.humans, b.humans, "{}: seeds differ", kind.name());
    }
    assert_eq!(ScenarioKind::parse("doorway"), Some(ScenarioKind::NarrowDoorway));
    assert_eq!(ScenarioKind::parse("hexagon"), None);
}

/// Whether the centre's move from `a` to `b` crosses a wall edge.
fn crosses(walls: &Walls, a: DVec2, b: DVec2) -> bool {
    walls.clearance_along(a, b) == 0.0 && walls.clearance(a) > 0.0
}

#[test]
fn no_agent_passes_through_a_wall_and_humans_keep_off_them() {
    for kind in ScenarioKind::ALL.into_iter().filter(|k| k.has_walls()) {
        let config = config(kind, 5);
        for seed in 0..6 {
            let scene = generate(&config.scenario_spec(), seed).unwrap();
            let walls = Walls::new(&scene.obstacles);
            let mut env = Env::new(config.clone());
            let robot = make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()).unwrap();
            let mut before = env.reset(&scene, robot, true);
            let mut closest = f64::INFINITY;
            while !env.is_done() {
                let after = env.step().observation;
                for (h, (a, b)) in before.humans.iter().zip(&after.humans).enumerate() {
                    assert!(
                        !crosses(&walls, a.position, b.position),
                        "{} seed {seed}: human {h} crossed a wall",
                        kind.name()
                    );
                    closest = closest.min(walls.clearance(b.position) - b.radius);
                }
                assert!(
                    !crosses(&walls, before.robot.position, after.robot.position),
                    "{}: the robot crossed",
                    kind.name()
                );
                before = after;
            }
            // ORCA's obstacle term keeps humans off the walls (a body's width of slack at most).
            assert!(closest > -0.05, "{} seed {seed}: a human came {closest:.3} m into a wall", kind.name());
        }
    }
}

#[test]
fn a_robot_that_drives_into_a_wall_has_collided_and_stops_there() {
    let agent = |position: [f64; 2], goal: [f64; 2]| AgentInit {
        position,
        goal,
        velocity: [0.0, 0.0],
        radius: 0.3,
        v_pref: 1.0,
        theta: 0.0,
        route: vec![],
    };
    // A wall across the robot's way (no door): Linear drives straight into it.
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -2.0], [0.0, 2.0]),
        humans: vec![agent([4.0, 4.0], [4.0, 4.0])],
        obstacles: vec![vec![[-3.0, 0.0], [3.0, 0.0]]],
    };
    let config = Config::default();
    let mut env = Env::new(config.clone());
    let result = env.run(&scene, Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Collision);
    let y = env.observe().robot.position.y;
    assert!(y < -0.3 + 1e-6 && y > -0.6, "the robot stopped short of the wall, not through it: {y}");
    // With a doorway in it, ORCA's robot (which sees walls) goes through; Linear still hits.
    let door =
        Scene { obstacles: vec![vec![[-3.0, 0.0], [-0.2, 0.0]], vec![[0.7, 0.0], [3.0, 0.0]]], ..scene };
    let orca = make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()).unwrap();
    assert_eq!(env.run(&door, orca, false).summary.outcome, Outcome::Success, "ORCA passes the doorway");
    assert_eq!(env.run(&door, Box::new(Linear), false).summary.outcome, Outcome::Collision);
}
