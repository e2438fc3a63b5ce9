//! The simulation as a headless bevy app, driven step by step.

use bevy::math::DVec2;
use bevy::prelude::*;
use empowernav::config::{Config, RobotPolicyKind};
use empowernav::metrics::Outcome;
use empowernav::policy::{Linear, make_robot_policy};
use empowernav::scenario::{AgentInit, Scene};
use empowernav::sim::{
    Episode, EpisodeRunner, Human, Position, Robot, RobotBrain, SimClock, headless_app, spawn_scene,
};

fn agent(position: [f64; 2], goal: [f64; 2]) -> AgentInit {
    AgentInit { position, goal, velocity: [0.0, 0.0], radius: 0.3, v_pref: 1.0, theta: 0.0 }
}

fn human_positions(world: &mut World) -> Vec<DVec2> {
    let mut humans: Vec<(usize, DVec2)> =
        world.query::<(&Human, &Position)>().iter(world).map(|(h, p)| (h.index, p.0)).collect();
    humans.sort_by_key(|h| h.0);
    humans.into_iter().map(|h| h.1).collect()
}

fn robot_position(world: &mut World) -> DVec2 {
    world.query_filtered::<&Position, With<Robot>>().single(world).unwrap().0
}

#[test]
fn an_app_steps_a_scene_and_entities_move() {
    let config = Config::default();
    let mut app = headless_app(config.clone());
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -4.0], [0.0, 4.0]),
        humans: vec![agent([-3.0, 0.0], [3.0, 0.0]), agent([3.0, 1.0], [-3.0, 1.0])],
    };
    spawn_scene(
        app.world_mut(),
        &scene,
        make_robot_policy(RobotPolicyKind::Linear, &config, &Default::default()),
        false,
    );

    // Step 1: every agent moves 0.25 s at (at most) v_pref.
    app.world_mut().run_schedule(empowernav::SimStep);
    let humans = human_positions(app.world_mut());
    assert!(humans[0].x > -3.0 && humans[1].x < 3.0, "humans walk toward their goals: {humans:?}");
    let robot = robot_position(app.world_mut());
    assert!(robot.distance(DVec2::new(0.0, -3.75)) < 1e-12, "linear robot: 1 m/s north, {robot:?}");
    assert_eq!(app.world().resource::<SimClock>().step, 1);

    // Steps 2 and 3: the clock follows the steps.
    app.world_mut().run_schedule(empowernav::SimStep);
    app.world_mut().run_schedule(empowernav::SimStep);
    let clock = *app.world().resource::<SimClock>();
    assert_eq!((clock.step, clock.global_time), (3, 0.75));
    assert!(!app.world().resource::<Episode>().is_done());
}

#[test]
fn an_overlap_ends_the_episode_in_a_collision() {
    let config = Config::default();
    let mut runner = EpisodeRunner::new(config);
    // A human 0.5 m ahead of the robot: the bodies (0.3 + 0.3) already overlap.
    let scene = Scene {
        seed: 0,
        robot: agent([0.0, -4.0], [0.0, 4.0]),
        humans: vec![agent([0.0, -3.5], [0.0, -3.5])],
    };
    let result = runner.run(&scene, Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Collision);
    assert_eq!(result.summary.steps, 1, "judged on the first step");
    assert!(result.summary.min_gap < 0.0);
    // CrowdNav still moves every agent on the terminal step.
    assert!(robot_position(runner.world()).distance(DVec2::new(0.0, -3.75)) < 1e-12);
}

#[test]
fn an_empty_scene_ends_in_success_and_a_far_goal_in_a_timeout() {
    let mut config = Config::default();
    config.env.time_limit = 5.0;
    let mut runner = EpisodeRunner::new(config);
    let empty = Scene { seed: 0, robot: agent([0.0, -4.0], [0.0, -3.0]), humans: vec![] };
    let result = runner.run(&empty, Box::new(Linear), false);
    assert_eq!(result.summary.outcome, Outcome::Success);
    assert_eq!(result.summary.time, 0.75, "1 m to go, within 0.3 m, at 1 m/s: 3 steps");

    let far = Scene {
        seed: 0,
        robot: agent([0.0, -40.0], [0.0, 40.0]),
        humans: vec![agent([5.0, 5.0], [6.0, 5.0])],
    };
    let result = runner.run(&far, Box::new(Linear), false);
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
    let mut runner = EpisodeRunner::new(config.clone());
    let scene = empowernav::scenario::generate(&config.scenario_spec(), 1000).unwrap();
    spawn_scene(
        runner.world(),
        &scene,
        make_robot_policy(RobotPolicyKind::Orca, &config, &Default::default()),
        false,
    );
    runner.step();
    let world = runner.world();
    let robot = world.query_filtered::<Entity, With<Robot>>().single(world).unwrap();
    world.entity_mut(robot).insert(RobotBrain(Box::new(Linear)));
    let before = robot_position(runner.world());
    runner.step();
    let moved = robot_position(runner.world()) - before;
    // Linear heads straight for the goal at v_pref: (goal - p) direction, 0.25 m.
    assert!((moved.length() - 0.25).abs() < 1e-12, "moved {moved:?}");
}

#[test]
fn the_same_seed_gives_identical_results() {
    use empowernav::experiment::{EvalOptions, SeedSpec, run_eval};
    let mut config = Config::default();
    config.scenario.humans = 10;
    let run = |threads| {
        let options = EvalOptions {
            estimator: None,
            models: Default::default(),
            config: config.clone(),
            episodes: 40,
            seeds: SeedSpec::Base(7),
            threads,
        };
        let out = run_eval(&options, &|| {}).unwrap();
        (out.episodes_csv(), out.steps_csv(0.2, 0.25))
    };
    let (a, b, c) = (run(1), run(1), run(2));
    assert_eq!(a, b, "same seed, same thread count");
    assert_eq!(a, c, "1 and 2 threads");
}
