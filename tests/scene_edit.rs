//! Editing the scene by hand: an edit restarts the episode from the edited initial scene,
//! deterministically; the scene round-trips through its JSON file and runs as `Env` runs it
//! (so `eval --scene` of the saved file is the episode the window showed); refused edits change
//! nothing and say why.

use std::path::PathBuf;

use bevy::prelude::*;
use empowernav::config::scene::{parse_scene, scene_json};
use empowernav::live::edit::{Handle, SceneEdit, WallShape, handle_at, wall_at};
use empowernav::live::{
    LiveCommand, LiveError, LiveModels, LiveSeries, LiveSettings, LiveTimeline, Playback, advance, apply,
    headless_live_app,
};
use empowernav::policy::make_robot_policy;
use empowernav::scenario::Scene;
use empowernav::sim::{Env, SimClock, SimConfig};

fn models() -> LiveModels {
    LiveModels::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"))
}

fn scene(world: &World) -> Scene {
    world.resource::<LiveTimeline>().scene.clone().expect("a scene is loaded")
}

/// A kept frame: time, each human's position, each human's colour value.
type Shown = (f64, Vec<[f64; 2]>, Vec<[Option<f32>; 4]>);

/// Every kept frame after playing `seconds`.
fn play(world: &mut World, seconds: f64) -> Vec<Shown> {
    world.resource_mut::<Playback>().playing = true;
    for _ in 0..(seconds * 10.0) as usize {
        advance(world, 0.1);
    }
    world
        .resource::<LiveTimeline>()
        .frames
        .iter()
        .map(|f| (f.time, f.humans.iter().map(|h| h.position).collect(), f.values.clone()))
        .collect()
}

fn edits() -> Vec<SceneEdit> {
    vec![
        SceneEdit::Move { handle: Handle::Human(0), to: [1.234_567, -0.5] },
        SceneEdit::Move { handle: Handle::HumanGoal(0), to: [-2.0, 3.0] },
        SceneEdit::AddHuman([2.5, 2.5]),
        SceneEdit::RemoveHuman(1),
        SceneEdit::Move { handle: Handle::Robot, to: [0.0, -3.5] },
        SceneEdit::Move { handle: Handle::RobotGoal, to: [0.5, 3.5] },
    ]
}

#[test]
fn edits_restart_from_the_edited_scene_paused_and_deterministically() {
    let run = || {
        let mut app = headless_live_app(models());
        let world = app.world_mut();
        apply(world, LiveCommand::CrowdNavCase(4)).unwrap();
        advance(world, 2.0);
        let original = scene(world);
        for e in edits() {
            apply(world, LiveCommand::Edit(e.clone())).unwrap();
            assert_eq!(world.resource::<SimClock>().step, 0, "{e:?} restarts the episode");
            assert!(!world.resource::<Playback>().playing, "an edit pauses");
        }
        let edited = scene(world);
        assert_eq!(edited.humans.len(), original.humans.len(), "one added, one removed");
        assert_eq!(edited.humans[0].position, [1.235, -0.5], "kept to the millimetre");
        assert_eq!(edited.humans[0].goal, [-2.0, 3.0]);
        assert_eq!(edited.humans.last().unwrap().position, [2.5, 2.5]);
        assert_eq!(edited.humans.last().unwrap().goal, [-2.5, -2.5], "a new human crosses the centre");
        assert_eq!(
            edited.humans[1].position,
            original.humans[2].position.map(|v| (v * 1000.0).round() / 1000.0)
        );
        assert_eq!((edited.robot.position, edited.robot.goal), ([0.0, -3.5], [0.5, 3.5]));
        assert!(
            world.resource::<LiveSeries>().note.as_deref().unwrap().contains("edited scene (from seed 1004;")
        );
        assert_eq!(world.resource::<LiveSettings>().scene.as_ref(), Some(&edited));
        (edited, play(world, 6.0))
    };
    let (scene_a, run_a) = run();
    let (scene_b, run_b) = run();
    assert_eq!(scene_a, scene_b);
    assert!(run_a.len() > 20, "{} frames", run_a.len());
    assert_eq!(run_a, run_b, "the same edits, the same episode, bit for bit");
    assert_ne!(run_a[5].1[0], run_a[0].1[0], "the edited episode plays");
}

#[test]
fn a_saved_scene_reloads_exactly_and_runs_as_env_runs_it() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    for e in edits() {
        apply(world, LiveCommand::Edit(e)).unwrap();
    }
    let edited = scene(world);
    let text = scene_json(&edited);
    let read = parse_scene(&text).expect("the saved scene reads back");
    assert_eq!(read, edited, "the file round-trips exactly");
    let shown = play(world, 5.0);

    let mut other = headless_live_app(models());
    let world2 = other.world_mut();
    apply(world2, LiveCommand::SetHumans(12)).unwrap();
    apply(world2, LiveCommand::LoadScene(read.clone())).unwrap();
    assert_eq!(world2.resource::<LiveSettings>().humans, edited.humans.len() as i64);
    assert_eq!(play(world2, 5.0), shown, "the loaded file plays the same episode");

    // `eval --scene` drives the same scene through `Env`: the same positions and values.
    let config = world.resource::<SimConfig>().config.clone();
    let m = models();
    let mut env = Env::with_estimator(config.clone(), m.estimator.clone());
    env.reset(
        &read,
        make_robot_policy(config.robot.policy, &config, &m.models).unwrap(),
        config.robot.visible,
    );
    for (k, frame) in shown.iter().enumerate().skip(1) {
        let step = env.step();
        let positions: Vec<[f64; 2]> =
            step.observation.humans.iter().map(|h| [h.position.x, h.position.y]).collect();
        assert_eq!(positions, frame.1, "step {k}");
        if step.done {
            break;
        }
    }
}

#[test]
fn a_hand_made_scene_stays_until_a_seed_crowd_or_scenario_is_chosen() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    world.resource_mut::<Playback>().auto_next = true;
    apply(world, LiveCommand::Edit(SceneEdit::AddHuman([3.0, 0.0]))).unwrap();
    let edited = scene(world);
    apply(world, LiveCommand::Reset).unwrap();
    assert_eq!(scene(world), edited, "restart keeps the edited scene");
    apply(world, LiveCommand::SetPolicy(empowernav::config::RobotPolicyKind::Linear)).unwrap();
    apply(world, LiveCommand::Reset).unwrap();
    assert_eq!(scene(world), edited, "so does a policy change");
    // An edited episode that ends stays on screen (no next seed).
    play(world, 60.0);
    assert_eq!(scene(world), edited, "the episode ended and its scene stayed");
    apply(world, LiveCommand::SetSeed(1010)).unwrap();
    assert_eq!(world.resource::<LiveSettings>().scene, None, "a seed drops the hand-made scene");
    assert_eq!(scene(world).seed, 1010);
}

#[test]
fn refused_edits_change_nothing_and_say_why() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    let before = scene(world);
    let robot = before.robot.position;
    let refused = [
        (SceneEdit::Move { handle: Handle::Human(0), to: robot }, "clear of robot"),
        (SceneEdit::Move { handle: Handle::Human(9), to: [0.0, 0.0] }, "no human 9"),
        (SceneEdit::RemoveHuman(5), "no human 5"),
        (SceneEdit::Move { handle: Handle::Robot, to: [f64::NAN, 0.0] }, "cannot move"),
        (SceneEdit::Move { handle: Handle::RobotGoal, to: [500.0, 0.0] }, "robot.goal"),
        (SceneEdit::AddHuman(before.humans[2].position), "clear of"),
    ];
    for (edit, says) in refused {
        let e = apply(world, LiveCommand::Edit(edit.clone())).unwrap_err();
        assert!(matches!(e, LiveError::Edit(_)), "{e}");
        assert!(e.to_string().contains(says), "{edit:?}: {e}");
        assert_eq!(scene(world), before, "{edit:?} changed nothing");
    }
    // A full scene takes no more humans.
    apply(world, LiveCommand::SetHumans(30)).unwrap();
    let e = apply(world, LiveCommand::Edit(SceneEdit::AddHuman([12.0, 12.0]))).unwrap_err();
    assert!(e.to_string().contains("30 humans, the most"), "{e}");
    // Compare mode shows the scene; it is edited in the live view.
    use empowernav::live::compare::PaneRobot;
    apply(
        world,
        LiveCommand::Compare(vec![
            PaneRobot::Policy(empowernav::config::RobotPolicyKind::Orca),
            PaneRobot::None,
        ]),
    )
    .unwrap();
    let e = apply(world, LiveCommand::Edit(SceneEdit::RemoveHuman(0))).unwrap_err();
    assert!(e.to_string().contains("close compare mode"), "{e}");
    // A scene that does not check is not loaded.
    let mut bad = before.clone();
    bad.humans[0].v_pref = -1.0;
    let e = apply(world, LiveCommand::LoadScene(bad)).unwrap_err();
    assert!(e.to_string().contains("humans[0].v_pref"), "{e}");
}

#[test]
fn a_press_picks_the_body_before_the_goal_beneath_it() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    let s = scene(world);
    let h = &s.humans[3];
    assert_eq!(handle_at(&s, h.position), Some(Handle::Human(3)));
    assert_eq!(handle_at(&s, [h.position[0] + h.radius + 0.1, h.position[1]]), Some(Handle::Human(3)));
    // A goal is picked where no body stands on it.
    let covered = |p: [f64; 2]| {
        s.humans.iter().chain([&s.robot]).any(|a| {
            ((a.position[0] - p[0]).powi(2) + (a.position[1] - p[1]).powi(2)).sqrt() < a.radius + 0.3
        })
    };
    let free = (0..s.humans.len()).find(|&i| !covered(s.humans[i].goal)).expect("a free goal");
    assert_eq!(handle_at(&s, s.humans[free].goal), Some(Handle::HumanGoal(free)));
    assert_eq!(handle_at(&s, s.robot.position), Some(Handle::Robot));
    assert_eq!(handle_at(&s, s.robot.goal), Some(Handle::RobotGoal));
    assert_eq!(handle_at(&s, [30.0, 30.0]), None, "empty floor");
}

#[test]
fn the_editor_draws_a_wall_the_world_then_has_and_deletes_it() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    apply(world, LiveCommand::CrowdNavCase(4)).unwrap();
    let before = scene(world);
    assert!(before.obstacles.is_empty());
    // A drag draws a segment; a second, a rectangle (counter-clockwise whichever way it went).
    let segment = SceneEdit::AddWall { shape: WallShape::Segment, from: [-6.0, 6.0], to: [-2.0, 6.4567891] };
    let rectangle = SceneEdit::AddWall { shape: WallShape::Rectangle, from: [6.5, 6.5], to: [5.5, 5.0] };
    apply(world, LiveCommand::Edit(segment)).unwrap();
    apply(world, LiveCommand::Edit(rectangle)).unwrap();
    let walled = scene(world);
    assert_eq!(
        walled.obstacles,
        vec![vec![[-6.0, 6.0], [-2.0, 6.457]], vec![[5.5, 5.0], [6.5, 5.0], [6.5, 6.5], [5.5, 6.5]],]
    );
    let kept = empowernav::live::edit::to_millimetres(&before).humans;
    assert_eq!(walled.humans, kept, "a wall changes nothing else (edits keep millimetres)");
    // The world the episode restarted in has them.
    let walls = world.resource::<empowernav::sim::SceneWalls>().0.clone();
    assert_eq!(walls.polygons(), walled.obstacles.as_slice());
    // The saved scene keeps them; a press on a wall picks it; deleting leaves the other.
    assert_eq!(parse_scene(&scene_json(&walled)).unwrap(), walled);
    assert_eq!(wall_at(&walled, [-4.0, 6.3]), Some(0));
    assert_eq!(wall_at(&walled, [6.0, 6.0]), Some(1), "inside the solid rectangle");
    assert_eq!(wall_at(&walled, [0.0, 0.0]), None);
    apply(world, LiveCommand::Edit(SceneEdit::RemoveWall(0))).unwrap();
    assert_eq!(scene(world).obstacles, vec![walled.obstacles[1].clone()]);
    // Refused: a wall through a human, a drag too short, a wall that is not there.
    let through = before.humans[0].position;
    for (edit, says) in [
        (
            SceneEdit::AddWall {
                shape: WallShape::Segment,
                from: [through[0] - 1.0, through[1]],
                to: [through[0] + 1.0, through[1]],
            },
            "clear of the walls",
        ),
        (
            SceneEdit::AddWall { shape: WallShape::Rectangle, from: [1.0, 1.0], to: [1.05, 3.0] },
            "at least 0.1 m",
        ),
        (SceneEdit::RemoveWall(7), "no wall 7"),
    ] {
        let kept = scene(world);
        let e = apply(world, LiveCommand::Edit(edit.clone())).unwrap_err();
        assert!(e.to_string().contains(says), "{edit:?}: {e}");
        assert_eq!(scene(world), kept);
    }
}
