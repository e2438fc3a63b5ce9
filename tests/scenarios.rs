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

/// A standing CrowdNav-sized agent at `position` bound for `goal`.
fn agent(position: [f64; 2], goal: [f64; 2]) -> AgentInit {
    AgentInit { position, goal, velocity: [0.0, 0.0], radius: 0.3, v_pref: 1.0, theta: 0.0, route: vec![] }
}

#[test]
fn a_robot_that_drives_into_a_wall_has_collided_and_stops_there() {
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

#[test]
fn robots_head_for_their_waypoint_through_a_door_off_their_straight_way() {
    // A wall across the way with its 1 m door 2 m to the side: the straight way is blocked, and a
    // robot heading straight for its goal stalls against the wall (ORCA) or hits it (Linear).
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -2.0], [0.0, 2.5]),
        humans: vec![agent([-4.0, 4.0], [-4.0, 4.0])],
        obstacles: vec![vec![[-4.0, 0.0], [1.5, 0.0]], vec![[2.5, 0.0], [4.0, 0.0]]],
    };
    let config = Config::default();
    let mut env = Env::new(config.clone());
    let first = env.reset(&scene, Box::new(Linear), false);
    // The robot heads toward the door (the observation's point lies along the way's first leg,
    // as far off as the way to the goal is long).
    let (start, door) = (bevy::math::DVec2::new(0.0, -2.0), bevy::math::DVec2::new(2.0, 0.0));
    let to = first.waypoint - start;
    assert!(
        to.normalize().dot((door - start).normalize()) > 0.9 && to.length() > (door - start).length(),
        "the heading is toward the door: {:?}",
        first.waypoint
    );
    let models = empowernav::policy::LearnedModels::load_all(&empowernav::policy::ModelDirs::under(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"),
    ));
    for kind in [RobotPolicyKind::Orca, RobotPolicyKind::SARL] {
        let policy = make_robot_policy(kind, &config, &models).unwrap();
        let result = env.run(&scene, policy, false);
        assert_eq!(result.summary.outcome, Outcome::Success, "{} goes round through the door", kind.name());
    }
    assert_eq!(env.run(&scene, Box::new(Linear), false).summary.outcome, Outcome::Collision);
}

/// Human 0's reach, its y and the robot's at every step of an episode of the doorway lesson's
/// scene (`robot`: none for the no-robot world).
fn doorway_episode(robot: Option<RobotPolicyKind>) -> Vec<(f64, f64, f64)> {
    use empowernav::live::lessons::{LessonScene, lesson};
    use empowernav::sim::scoring::{Scorers, Scoring};
    let l = lesson(6).unwrap();
    assert_eq!(l.title, "A doorway");
    let LessonScene::Made(scene) = l.scene else { panic!("a made scene") };
    let config = Config::default();
    let scorers = Scorers { estimator: None, exact: true };
    let mut env = match robot {
        Some(_) => Env::with_estimator(config.clone(), scorers),
        None => Env::without_robot(config.clone(), scorers),
    };
    let policy = match robot {
        Some(kind) => make_robot_policy(kind, &config, &Default::default()).unwrap(),
        None => Box::new(empowernav::policy::Absent),
    };
    env.reset(&scene, policy, robot.is_some());
    let mut steps = Vec::new();
    while !env.is_done() && steps.len() < 60 {
        let o = env.step().observation;
        let reach = env.world().resource::<Scoring>().exact_values[0].reach;
        steps.push((reach, o.humans[0].position.y, o.robot.position.y));
    }
    steps
}

/// The first step at which `passed` holds.
fn first(steps: &[(f64, f64, f64)], passed: impl Fn(&(f64, f64, f64)) -> bool) -> usize {
    steps.iter().position(passed).unwrap_or(usize::MAX)
}

#[test]
fn in_the_doorway_orca_waits_linear_pushes_through_and_the_human_loses_options() {
    let alone = doorway_episode(None);
    let orca = doorway_episode(Some(RobotPolicyKind::Orca));
    let linear = doorway_episode(Some(RobotPolicyKind::Linear));
    // ORCA's robot lets human 0 through the door first; Linear's goes first.
    let through = |s: &[(f64, f64, f64)]| (first(s, |x| x.1 < 0.0), first(s, |x| x.2 > 0.0));
    let ((h_orca, r_orca), (h_linear, r_linear)) = (through(&orca), through(&linear));
    assert!(h_orca < r_orca, "ORCA waits: human through at step {h_orca}, robot at {r_orca}");
    assert!(r_linear < h_linear, "Linear pushes: robot through at step {r_linear}, human at {h_linear}");
    assert!(h_linear > first(&alone, |x| x.1 < 0.0), "with Linear, human 0 is through later than alone");
    // Where the robot passes closest, human 0's reach falls below the no-robot world's.
    for (name, with) in [("orca", &orca), ("linear", &linear)] {
        let n = alone.len().min(with.len());
        let drop = (0..n).map(|k| alone[k].0 - with[k].0).fold(f64::NEG_INFINITY, f64::max);
        eprintln!("{name}: human 0 through at step {}, largest reach drop {drop:.2} nats", through(with).0);
        assert!(drop > 0.3, "{name}: the robot near the doorway cuts human 0's reach ({drop:.2})");
    }
}

#[test]
fn in_the_corridor_the_walls_already_take_options() {
    use empowernav::live::lessons::{LessonScene, lesson};
    use empowernav::sim::scoring::{Scorers, Scoring};
    let l = lesson(7).unwrap();
    assert_eq!(l.title, "A corridor");
    let LessonScene::Made(scene) = l.scene else { panic!("a made scene") };
    let open = Scene { obstacles: vec![], ..scene.clone() };
    let reach = |scene: &Scene| {
        let mut env = Env::without_robot(Config::default(), Scorers { estimator: None, exact: true });
        env.reset(scene, Box::new(empowernav::policy::Absent), false);
        env.step();
        env.world().resource::<Scoring>().exact_values[l.watch].reach
    };
    let (walled, free) = (reach(&scene), reach(&open));
    eprintln!("human {}'s reach: {walled:.2} in the corridor, {free:.2} without its walls", l.watch);
    assert!(walled < free - 0.05, "the walls take options: {walled:.2} against {free:.2}");
}

/// Bad walls in a scene file are refused by `eval --scene` before anything runs, naming the field.
#[test]
fn a_scene_file_with_bad_walls_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let scene = |obstacles: &str, human: &str| {
        format!(
            r#"{{ "format": "empowernav-scene/2",
                 "robot": {{ "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1 }},
                 "humans": [ {human} ], "obstacles": {obstacles} }}"#
        )
    };
    let walker = r#"{ "position": [-3, 2], "goal": [3, 2], "radius": 0.3, "v_pref": 1 }"#;
    for (obstacles, human, message) in [
        (
            "[[[0, 1], [0, 1]]]",
            walker,
            "obstacles[0][1] = [0.0, 1.0] is out of range: allowed a vertex apart",
        ),
        ("[[[-1, 1], [1, 1], [1, 0], [-1, 0]]]", walker, "obstacles[0] = a clockwise polygon"),
        ("[[[0, 0], [2, 2], [2, 0], [0, 2]]]", walker, "obstacles[0] = edges 0 and 2 crossing"),
        ("[[[5, 5]]]", walker, "obstacles[0] = 1 vertices"),
        ("[[[-5, 2], [5, 2]]]", walker, "humans[0].position = [-3.0, 2.0] is out of range"),
        (
            "[[[-9, 0], [9, 0], [9, 9], [-9, 9]]]",
            r#"{ "position": [0, -2], "goal": [0, -2], "radius": 0.3, "v_pref": 1 }"#,
            "robot.goal = [0.0, 4.0]",
        ),
        ("[[[0, 0], [1e300, 0]]]", walker, "obstacles[0][1]"),
    ] {
        let path = dir.path().join("scene.json");
        std::fs::write(&path, scene(obstacles, human)).unwrap();
        let out = dir.path().join("out");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .args(["eval", "--policy", "orca", "--no-empowerment", "--scene"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{obstacles}: {e}");
        assert!(e.contains(message), "{obstacles}: {e}");
        assert!(!out.exists(), "nothing written");
    }
}
