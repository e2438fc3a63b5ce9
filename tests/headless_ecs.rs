//! The simulation as a headless bevy app, driven step by step.

use bevy::math::DVec2;
use empowernav::config::{CollisionRule, Config, RobotPolicyKind};
use empowernav::metrics::{Outcome, StepEvent};
use empowernav::policy::{Linear, make_robot_policy};
use empowernav::scenario::{AgentInit, Scene};
use empowernav::sim::{Env, SimClock};

fn agent(position: [f64; 2], goal: [f64; 2]) -> AgentInit {
    AgentInit { position, goal, velocity: [0.0, 0.0], radius: 0.3, v_pref: 1.0, theta: 0.0, route: vec![] }
}

#[test]
fn an_env_steps_a_scene_and_entities_move() {
    let config = Config::default();
    let mut env = Env::new(config.clone());
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -4.0], [0.0, 4.0]),
        humans: vec![agent([-3.0, 0.0], [3.0, 0.0]), agent([3.0, 1.0], [-3.0, 1.0])],
        obstacles: vec![],
    };
    let start = env.reset(
        &scene,
        make_robot_policy(RobotPolicyKind::Linear, &config, &Default::default()).unwrap(),
        false,
    );
    assert_eq!(start.robot.position, DVec2::new(0.0, -4.0));
    assert_eq!(start.humans.len(), 2);

    // Step 1: every agent moves 0.25 s at (at most) v_pref.
    let step = env.step();
    let humans: Vec<DVec2> = step.observation.humans.iter().map(|h| h.position).collect();
    assert!(humans[0].x > -3.0 && humans[1].x < 3.0, "humans walk toward their goals: {humans:?}");
    let robot = step.observation.robot.position;
    assert!(robot.distance(DVec2::new(0.0, -3.75)) < 1e-12, "linear robot: 1 m/s north, {robot:?}");
    assert!(step.action.distance(DVec2::new(0.0, 1.0)) < 1e-12, "the velocity taken: {:?}", step.action);
    assert_eq!(env.world().resource::<SimClock>().step, 1);
    assert!(!step.done && step.gaps.len() == 2);

    // Steps 2 and 3: the clock follows the steps.
    env.step();
    let step = env.step();
    let clock = *env.world().resource::<SimClock>();
    assert_eq!((clock.step, clock.global_time), (3, 0.75));
    assert_eq!(step.observation.time, 0.75);
    assert!(!env.is_done());
}

/// A human 0.5 m ahead of the robot: the bodies (0.3 + 0.3) already overlap.
fn overlapping() -> Scene {
    Scene {
        seed: 0,
        robot: agent([0.0, -4.0], [0.0, 4.0]),
        humans: vec![agent([0.0, -3.5], [0.0, -3.5])],
        obstacles: vec![],
    }
}

#[test]
fn an_overlap_ends_the_episode_in_a_collision() {
    let mut env = Env::new(Config::default());
    let result = env.run(&overlapping(), Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Collision);
    assert_eq!(result.summary.steps, 1, "judged on the first step");
    assert!(result.summary.min_gap < 0.0);
    // CrowdNav still moves every agent on the terminal step.
    assert!(env.observe().robot.position.distance(DVec2::new(0.0, -3.75)) < 1e-12);
}

#[test]
fn under_collision_rule_continue_a_collision_is_reported_and_the_episode_goes_on() {
    let mut config = Config::default();
    config.env.collision = CollisionRule::Continue;
    let mut env = Env::new(config.clone());
    env.reset(&overlapping(), Box::new(Linear), false);
    let step = env.step();
    assert_eq!(step.event, StepEvent::Done(Outcome::Collision));
    assert_eq!(step.reward, config.env.collision_penalty);
    assert!(!step.done && !env.is_done(), "the episode goes on");
    assert!(step.gaps[0] < 0.0);
    // It still ends at the time limit (or the goal).
    while !env.is_done() {
        env.step();
    }
    assert_ne!(env.outcome(), Some(Outcome::Collision));
}

#[test]
fn an_empty_scene_ends_in_success_and_a_far_goal_in_a_timeout() {
    let mut config = Config::default();
    config.env.time_limit = 5.0;
    let mut env = Env::new(config);
    let empty = Scene { seed: 0, robot: agent([0.0, -4.0], [0.0, -3.0]), humans: vec![], obstacles: vec![] };
    let result = env.run(&empty, Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Success);
    assert_eq!(result.summary.time, 0.75, "1 m to go, within 0.3 m, at 1 m/s: 3 steps");

    let far = Scene {
        seed: 0,
        robot: agent([0.0, -40.0], [0.0, 40.0]),
        humans: vec![agent([5.0, 5.0], [6.0, 5.0])],
        obstacles: vec![],
    };
    let result = env.run(&far, Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Timeout);
    // CrowdNav: timeout once global_time >= time_limit - 1, i.e. on the 17th step at 4 s.
    assert_eq!(result.summary.steps, 17);
    // CrowdNav's ORCA prefers velocity d (not d/|d|) within 1 m of the goal, so the last metre
    // shrinks by a quarter each step: 1, 0.75, 0.56, 0.42, 0.32, 0.24 < 0.3 after 5 steps.
    assert_eq!(result.human_times[0], Some(1.25));
}

#[test]
fn the_robot_policy_can_be_switched_mid_episode() {
    let config = Config::default();
    let mut env = Env::new(config.clone());
    let scene = empowernav::scenario::generate(&config.scenario_spec(), 1000).unwrap();
    env.reset(&scene, make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()).unwrap(), false);
    let before = env.step().observation.robot.position;
    env.set_policy(Box::new(Linear));
    assert_eq!(env.config().robot.policy, RobotPolicyKind::Linear);
    let moved = env.step().observation.robot.position - before;
    // Linear heads straight for the goal at v_pref: (goal - p) direction, 0.25 m.
    assert!((moved.length() - 0.25).abs() < 1e-12, "moved {moved:?}");
}

#[test]
fn the_same_seed_gives_identical_results() {
    use empowernav::experiment::{EvalOptions, run_eval};
    use empowernav::scenario::SeedSpec;
    let mut config = Config::default();
    config.scenario.humans = 10;
    let run = |threads| {
        let options = EvalOptions {
            estimator: None,
            measures: empowernav::empowerment::Measures::NONE,
            models: Default::default(),
            config: config.clone(),
            episodes: 40,
            seeds: SeedSpec::Base(7),
            threads,
            baseline: false,
            model_files: Vec::new(),
            scene: None,
        };
        let out = run_eval(&options, &|| {}).unwrap();
        (out.episodes_csv(), out.steps_csv(0.2, 0.25))
    };
    let (a, b, c) = (run(1), run(1), run(2));
    assert_eq!(a, b, "same seed, same thread count");
    assert_eq!(a, c, "1 and 2 threads");
}

#[test]
fn a_baseline_cut_short_is_the_start_of_the_whole_one() {
    // The experiment runs each seed's no-robot world only as long as its longest episode: that is
    // sound only if every step's values are those of the run to the time limit.
    let estimator = empowernav::empowerment::Estimator::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/models/empowerment"
    )))
    .expect("the shipped estimator loads");
    let estimator = std::sync::Arc::new(estimator);
    let config = Config::default();
    let scene = empowernav::scenario::generate(&config.scenario_spec(), 1003).unwrap();
    let mut env = Env::without_robot(config.clone(), Some(estimator.clone()));
    let whole = env.run_without_robot(&scene, usize::MAX);
    let humans = whole.metrics.humans;
    assert_eq!(whole.summary.outcome, Outcome::Timeout, "the crowd alone runs to the time limit");
    assert!(whole.metrics.steps > 90, "{}", whole.metrics.steps);
    let short = env.run_without_robot(&scene, 37);
    assert_eq!(short.metrics.steps, 37);
    assert_eq!(short.metrics.empowerment.len(), 37 * humans);
    assert_eq!(short.metrics.empowerment[..], whole.metrics.empowerment[..37 * humans]);
}

#[test]
fn a_controlled_human_moves_as_commanded_and_the_others_react_to_it() {
    use empowernav::sim::{Human, Velocity};
    let config = Config::default();
    // Two humans walking at each other; the robot out of the way.
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -8.0], [0.0, -9.0]),
        humans: vec![agent([-3.0, 0.0], [3.0, 0.0]), agent([3.0, 0.0], [-3.0, 0.0])],
        obstacles: vec![],
    };
    let run = |control: bool| {
        let mut env = Env::new(config.clone());
        env.reset(
            &scene,
            make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()).unwrap(),
            false,
        );
        if control {
            // Asked for 2.5 m/s to the north-east: clipped to its v_pref of 1 m/s.
            assert!(env.set_control(1, Some(DVec2::new(2.0, 1.5))));
        }
        (0..8).map(|_| env.step().observation.humans.clone()).collect::<Vec<_>>()
    };
    let (free, driven) = (run(false), run(true));
    let dt = config.env.time_step;
    for k in 0..8 {
        let v = driven[k][1].velocity;
        assert!(
            (v - DVec2::new(0.8, 0.6)).length() < 1e-12,
            "step {k}: the command clipped to v_pref: {v:?}"
        );
        let from = if k == 0 { DVec2::new(3.0, 0.0) } else { driven[k - 1][1].position };
        assert!((driven[k][1].position - (from + v * dt)).length() < 1e-12);
    }
    assert!(
        (0..8).any(|k| (driven[k][0].position - free[k][0].position).length() > 1e-3),
        "human 0 sees the driven human as anyone and moves differently"
    );
    let mut env = Env::new(config.clone());
    env.reset(&scene, make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()).unwrap(), false);
    assert!(!env.set_control(7, Some(DVec2::ZERO)), "no human 7");
    assert!(env.set_control(0, Some(DVec2::ZERO)) && env.set_control(0, None), "released back to ORCA");
    env.step();
    let world = env.world();
    let moving = world.iter_entities().any(|e| {
        e.get::<Human>().is_some_and(|h| h.index == 0)
            && e.get::<Velocity>().is_some_and(|v| v.0.length() > 0.1)
    });
    assert!(moving, "a released human walks on its own");
}
