//! The visualiser's state changes, headless: switching policy mid-episode, the crowd slider at its
//! ends, CrowdNav's cases, missing models; none may panic, and each does what it says.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use empowernav::config::RobotPolicyKind;
use empowernav::live::{
    LiveCommand, LiveModels, LiveSeries, LiveSettings, Playback, advance, apply, headless_live_app,
};
use empowernav::scenario::generate;
use empowernav::sim::{Episode, Human, Position, Robot, SimClock, SimConfig};

fn models() -> LiveModels {
    LiveModels::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"))
}

fn humans(world: &mut World) -> usize {
    world.query::<&Human>().iter(world).count()
}

fn robot_position(world: &mut World) -> Vec2 {
    world.query_filtered::<&Position, With<Robot>>().single(world).unwrap().0.as_vec2()
}

#[test]
fn policies_switch_mid_episode_and_keep_the_episode_going() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    advance(world, 1.0);
    let steps = world.resource::<SimClock>().step;
    assert_eq!(steps, 4, "1 s at 1x is 4 steps of 0.25 s");
    assert_eq!(world.resource::<LiveSeries>().times.len(), 4);
    assert!(world.resource::<LiveSeries>().empowerment[0].len() == 4, "every human is scored each step");
    for policy in
        [RobotPolicyKind::SARL, RobotPolicyKind::SAC, RobotPolicyKind::Linear, RobotPolicyKind::Orca]
    {
        let before = (world.resource::<SimClock>().step, robot_position(world));
        apply(world, LiveCommand::SetPolicy(policy)).unwrap();
        assert_eq!(
            (world.resource::<SimClock>().step, robot_position(world)),
            before,
            "no reset on a switch"
        );
        assert_eq!(world.resource::<SimConfig>().config.robot.policy, policy);
        advance(world, 0.5);
    }
    assert!(world.resource::<SimClock>().step > steps);
    // Faster playback takes more steps per second of wall time.
    world.resource_mut::<Playback>().speed = 4.0;
    let before = world.resource::<SimClock>().step;
    advance(world, 0.5);
    let after = world.resource::<SimClock>().step;
    assert!(after - before == 8 || world.resource::<Episode>().is_done(), "{before} -> {after}");
}

#[test]
fn the_crowd_slider_goes_to_0_and_30_and_refuses_31() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    apply(world, LiveCommand::SetHumans(0)).unwrap();
    assert_eq!(humans(world), 0);
    advance(world, 2.0);
    assert!(world.resource::<SimClock>().step > 0);
    apply(world, LiveCommand::SetHumans(30)).unwrap();
    assert_eq!(humans(world), 30);
    advance(world, 2.0);
    assert_eq!(world.resource::<LiveSeries>().empowerment.len(), 30);
    let err = apply(world, LiveCommand::SetHumans(31)).unwrap_err();
    assert_eq!(err.to_string(), "humans = 31 is out of range: allowed 0..=30");
    assert_eq!(humans(world), 30, "a refused change changes nothing");
}

#[test]
fn a_crowdnav_case_loads_its_scene() {
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    advance(world, 1.0);
    apply(world, LiveCommand::CrowdNavCase(3)).unwrap();
    assert_eq!(world.resource::<LiveSettings>().seed, 1003);
    assert_eq!(world.resource::<SimClock>().step, 0, "a new episode");
    let spec = world.resource::<SimConfig>().config.scenario_spec();
    let scene = generate(&spec, 1003).unwrap();
    let mut positions: Vec<(usize, [f64; 2])> =
        world.query::<(&Human, &Position)>().iter(world).map(|(h, p)| (h.index, p.0.to_array())).collect();
    positions.sort_by_key(|p| p.0);
    for ((_, p), h) in positions.iter().zip(&scene.humans) {
        assert_eq!(*p, h.position);
    }
    assert!(apply(world, LiveCommand::CrowdNavCase(1000)).is_err());
    // Paused: no time passes, but a single step still steps.
    world.resource_mut::<Playback>().playing = false;
    advance(world, 5.0);
    assert_eq!(world.resource::<SimClock>().step, 0);
    apply(world, LiveCommand::Step).unwrap();
    assert_eq!(world.resource::<SimClock>().step, 1);
}

#[test]
fn missing_models_disable_their_policy_without_panicking() {
    let live = LiveModels::load(Path::new("/nonexistent/models"));
    let sarl = live.problem(RobotPolicyKind::SARL).expect("SARL cannot run");
    assert!(sarl.contains("/nonexistent/models/sarl"), "the problem names the folder: {sarl}");
    assert!(live.problem(RobotPolicyKind::SAC).is_some() && live.empowerment_problem.is_some());
    assert_eq!(live.problem(RobotPolicyKind::Orca), None);
    let mut app = headless_live_app(live);
    let world = app.world_mut();
    let err = apply(world, LiveCommand::SetPolicy(RobotPolicyKind::SAC)).unwrap_err();
    assert!(err.to_string().starts_with("sac is unavailable"), "{err}");
    assert_eq!(world.resource::<LiveSettings>().policy, RobotPolicyKind::Orca);
    advance(world, 3.0);
    assert!(world.resource::<SimClock>().step > 0, "ORCA runs unscored");
    assert!(world.resource::<LiveSeries>().empowerment.iter().all(|h| h.is_empty()));
}

#[test]
fn a_finished_episode_moves_on_to_the_next_seed() {
    use empowernav::live::LINGER_SECONDS;
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    world.resource_mut::<Playback>().speed = 8.0;
    let mut guard = 0;
    while !world.resource::<Episode>().is_done() && guard < 1000 {
        advance(world, 0.25);
        guard += 1;
    }
    assert!(world.resource::<Episode>().is_done(), "an episode ends within its time limit");
    advance(world, LINGER_SECONDS / 2.0);
    assert!(world.resource::<Episode>().is_done(), "the outcome stays on screen a moment");
    advance(world, LINGER_SECONDS);
    assert_eq!(world.resource::<LiveSeries>().seed, 1001);
    assert_eq!(world.resource::<SimClock>().step, 0);
    // With auto_next off, the finished episode stays.
    world.resource_mut::<Playback>().auto_next = false;
    while !world.resource::<Episode>().is_done() {
        advance(world, 0.25);
    }
    advance(world, 10.0);
    assert_eq!(world.resource::<LiveSeries>().seed, 1001);
}

#[test]
fn the_live_mean_empowerment_is_evals_for_the_same_episode() {
    use empowernav::config::Config;
    use empowernav::empowerment::Estimator;
    use empowernav::experiment::eval::run_cases;
    use empowernav::policy::LearnedModels;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    let estimator = std::sync::Arc::new(Estimator::load(&dir.join("empowerment")).unwrap());
    let mut rule_mattered = 0;
    let cases = [(RobotPolicyKind::Orca, 3u32), (RobotPolicyKind::Orca, 11), (RobotPolicyKind::SARL, 7)];
    for (policy, case) in cases {
        let mut app = headless_live_app(models());
        let world = app.world_mut();
        world.resource_mut::<Playback>().auto_next = false;
        apply(world, LiveCommand::SetPolicy(policy)).unwrap();
        apply(world, LiveCommand::CrowdNavCase(case)).unwrap();
        while !world.resource::<Episode>().is_done() {
            advance(world, 1.0);
        }
        let live = world.resource::<LiveSeries>().clone();

        let mut config = Config::default();
        config.robot.policy = policy;
        let models = LearnedModels::load_for(&[policy], &empowernav::policy::ModelDirs::under(&dir)).unwrap();
        let seed = 1000 + case;
        let out = run_cases(&config, Some(estimator.clone()), &models, vec![(0, seed)], 1, &|| {}).unwrap();
        let eval = out.episodes[0].summary.mean_empowerment.unwrap();
        assert_eq!(
            live.mean_empowerment,
            Some(eval),
            "{policy:?} case {case}: the number on screen is eval's"
        );

        // Averaging every scored step (the old on-screen number) differs once a human reaches its
        // goal before the episode ends: from then on it stops counting.
        let all_steps = live
            .empowerment
            .iter()
            .map(|h| h.iter().map(|&x| f64::from(x)).sum::<f64>() / h.len() as f64)
            .sum::<f64>()
            / live.empowerment.len() as f64;
        if (all_steps - eval).abs() > 1e-6 {
            rule_mattered += 1;
        }
    }
    assert!(rule_mattered > 0, "no case tells the two rules apart: pick cases where humans arrive early");
}

#[test]
fn the_live_timeline_scrubs_back_and_plays_on_as_an_uninterrupted_run() {
    use empowernav::live::LiveTimeline;
    let (mut a, mut b) = (headless_live_app(models()), headless_live_app(models()));
    for app in [&mut a, &mut b] {
        app.world_mut().resource_mut::<Playback>().auto_next = false;
    }
    let world = a.world_mut();
    advance(world, 3.0);
    let kept = world.resource::<LiveTimeline>().frames.clone();
    assert_eq!(kept.len(), 13, "the first state and one per step");
    apply(world, LiveCommand::Seek(4)).unwrap();
    assert_eq!(world.resource::<LiveTimeline>().cursor, Some(4));
    assert!(!world.resource::<Playback>().playing, "scrubbing pauses");
    apply(world, LiveCommand::StepBack).unwrap();
    assert_eq!(world.resource::<LiveTimeline>().scrubbed(), Some(&kept[3]));
    apply(world, LiveCommand::Step).unwrap();
    assert_eq!(world.resource::<LiveTimeline>().cursor, Some(4), "a step forward moves along what was kept");
    assert_eq!(world.resource::<SimClock>().step, 12, "scrubbing does not touch the world");
    // Play on to the end; the other app runs straight through.
    world.resource_mut::<Playback>().playing = true;
    for app in [&mut a, &mut b] {
        let world = app.world_mut();
        for _ in 0..400 {
            if world.resource::<Episode>().is_done() {
                break;
            }
            advance(world, 0.1);
        }
        assert!(world.resource::<Episode>().is_done());
        assert_eq!(world.resource::<LiveTimeline>().cursor, None, "following the simulation again");
    }
    let (ta, tb) = (a.world().resource::<LiveTimeline>(), b.world().resource::<LiveTimeline>());
    assert_eq!(ta.frames, tb.frames, "the same states, step for step");
    assert_eq!(
        a.world().resource::<LiveSeries>().empowerment,
        b.world().resource::<LiveSeries>().empowerment
    );
    // Seeking past the end follows the simulation.
    let world = a.world_mut();
    apply(world, LiveCommand::Seek(usize::MAX)).unwrap();
    assert_eq!(world.resource::<LiveTimeline>().cursor, None);
}

#[test]
fn a_person_takes_a_human_over_steers_it_and_hands_it_back() {
    use empowernav::live::Control;
    use empowernav::sim::{Controlled, Velocity};
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    apply(world, LiveCommand::Control(Some(2))).unwrap();
    apply(world, LiveCommand::Steer([0.0, 3.0])).unwrap();
    assert_eq!(*world.resource::<Control>(), Control { human: Some(2), command: [0.0, 3.0] });
    apply(world, LiveCommand::Step).unwrap();
    let v = world.query::<(&Human, &Velocity)>().iter(world).find(|(h, _)| h.index == 2).unwrap().1.0;
    assert!((v - bevy::math::DVec2::new(0.0, 1.0)).length() < 1e-12, "clipped to v_pref: {v:?}");
    // Hostile values change nothing; a human that is not there is refused.
    apply(world, LiveCommand::Steer([f64::NAN, 1.0])).unwrap();
    assert_eq!(world.resource::<Control>().command, [0.0, 3.0]);
    assert!(apply(world, LiveCommand::Control(Some(99))).is_err());
    assert_eq!(world.resource::<Control>().human, None, "a refused take-over leaves nobody driven");
    assert_eq!(world.query::<&Controlled>().iter(world).count(), 0);
    apply(world, LiveCommand::Control(Some(1))).unwrap();
    apply(world, LiveCommand::Control(None)).unwrap();
    assert_eq!(world.query::<&Controlled>().iter(world).count(), 0, "released");
    // A new episode starts with nobody driven.
    apply(world, LiveCommand::Control(Some(0))).unwrap();
    apply(world, LiveCommand::Reset).unwrap();
    assert_eq!(world.resource::<Control>().human, None);
    assert_eq!(world.query::<&Controlled>().iter(world).count(), 0);
}

#[test]
fn every_lesson_opens_its_scene_and_a_bad_number_is_refused() {
    use empowernav::live::lessons::{LessonScene, lessons};
    use empowernav::live::{OpenLesson, open_lesson};
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    for (i, lesson) in lessons().iter().enumerate() {
        let opened = open_lesson(world, i + 1).unwrap_or_else(|e| panic!("lesson {}: {e}", i + 1));
        assert_eq!(opened, *lesson);
        assert_eq!(world.resource::<OpenLesson>().0, Some(i + 1));
        let expected = match &lesson.scene {
            LessonScene::Made(scene) => scene.humans.len(),
            LessonScene::Seed { humans, .. } => *humans as usize,
        };
        assert_eq!(humans(world), expected, "lesson {}", i + 1);
        assert_eq!(world.resource::<SimConfig>().config.robot.policy, lesson.policy);
        assert_eq!(world.resource::<LiveSettings>().visible, lesson.visible);
        assert_eq!(
            world.resource::<empowernav::live::compare::CompareMode>().0.is_some(),
            lesson.compare.is_some(),
            "lesson {}",
            i + 1
        );
        assert!(!world.resource::<Playback>().auto_next, "a lesson stays on its scene");
        advance(world, 1.0);
    }
    assert!(apply(world, LiveCommand::Lesson(9)).unwrap_err().to_string().contains("allowed 1..=8"));
}

#[test]
fn the_live_views_worst_moments_rank_the_kept_steps() {
    use empowernav::empowerment::Measure;
    use empowernav::live::timeline::AgentFrame;
    use empowernav::live::{Frame, LiveTimeline};
    let at = |x: f64| AgentFrame { position: [x, 0.0], velocity: [0.0, 0.0], radius: 0.3 };
    let frame = |t: f64, e: [Option<f32>; 2]| Frame {
        time: t,
        robot: Some(at(0.0)),
        humans: vec![at(2.0), at(5.0)],
        values: e.iter().map(|&v| [v, None, None, None]).collect(),
        gaps: Some(vec![1.0, 1.0]),
        crowd: None,
        maps: None,
        outcome: None,
    };
    let mut timeline = LiveTimeline::default();
    timeline.frames = vec![
        frame(0.0, [None, None]),
        frame(0.25, [Some(3.0), Some(2.0)]),
        frame(0.5, [Some(2.0), Some(2.5)]),
        frame(0.75, [Some(2.5), Some(1.0)]),
    ];
    let m = timeline.worst_moments(10, Measure::Paper);
    let got: Vec<(usize, usize, f32)> = m.iter().map(|m| (m.human, m.step, m.drop)).collect();
    assert_eq!(
        got,
        vec![(1, 3, 1.5), (0, 2, 1.0)],
        "drops only, largest first; rises and unscored steps skipped"
    );
    assert!((m[1].distance.unwrap() - 1.4).abs() < 1e-12, "distance between bodies");
    assert_eq!(timeline.worst_moments(1, Measure::Paper).len(), 1);
    assert!(timeline.worst_moments(10, Measure::Reach).is_empty(), "reach was not measured here");
}

#[test]
fn switching_the_measure_recolours_every_kept_step_and_keeps_the_episode() {
    use empowernav::empowerment::Measure;
    use empowernav::live::LiveTimeline;
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    // Lesson 1: a lone walker (human 0) on open floor, shown on reach.
    apply(world, LiveCommand::Lesson(1)).unwrap();
    assert_eq!(world.resource::<LiveSettings>().measure, Measure::Reach);
    world.resource_mut::<Playback>().playing = true;
    advance(world, 1.0);
    let step = world.resource::<SimClock>().step;
    assert_eq!(step, 4);
    let ln33 = 33f32.ln();
    // What the scene colours a human by: the shown measure at the last scored state.
    let value = |world: &World, h: usize| {
        let m = world.resource::<LiveSettings>().measure;
        world.resource::<LiveTimeline>().coloured_by().unwrap().value(h, m)
    };
    let shown = |world: &World| value(world, 0);
    assert!((shown(world).unwrap() - ln33).abs() < 1e-5, "reach of the lone walker: {:?}", shown(world));
    // What the text says of the knot: its middle (human 2) can go nowhere at first (dark).
    let middle = value(world, 2).unwrap();
    assert!(middle < 0.5, "the knot's middle human has reach {middle}");
    let paper = {
        apply(world, LiveCommand::SetMeasure(Measure::Paper)).unwrap();
        shown(world).unwrap()
    };
    assert!(paper > 2.0, "the paper's estimator on a lone walker: {paper}");
    apply(world, LiveCommand::SetMeasure(Measure::MapExact)).unwrap();
    assert_eq!(shown(world), Some(0.0), "map_exact of a lone walker");
    // Every kept step and the plot's series follow; the episode goes on where it was.
    let timeline = world.resource::<LiveTimeline>();
    let scored: Vec<_> = timeline.frames.iter().filter(|f| f.is_scored()).collect();
    assert_eq!(scored.len(), step, "every state a step started from is scored");
    assert!(scored.iter().all(|f| f.value(0, Measure::MapExact) == Some(0.0)));
    assert!(world.resource::<LiveSeries>().empowerment[0].iter().all(|&v| v == 0.0));
    assert_eq!(world.resource::<SimClock>().step, step);
    // The lesson's text says what each measure gives a lone walker.
    let text = empowernav::live::lessons::lesson(1).unwrap().text;
    for needle in ["ln 33 = 3.50", "map_exact is 0", "stochastic estimator about 0", "about 4 nats"] {
        assert!(text.contains(needle), "lesson 1 lacks {needle:?}");
    }
}

#[test]
fn which_commands_restart_is_said_in_one_place() {
    use empowernav::empowerment::Measure;
    // These keep the episode (and, in the window, the selected human and its teaching view).
    for keeps in [
        LiveCommand::SetMeasure(Measure::Reach),
        LiveCommand::LoadOnnx { file_name: "mine.onnx".into(), bytes: Vec::new() },
        LiveCommand::SetPolicy(empowernav::config::RobotPolicyKind::Linear),
        LiveCommand::SetVisible(true),
        LiveCommand::Step,
        LiveCommand::StepBack,
        LiveCommand::Control(None),
    ] {
        assert!(!keeps.restarts(), "{keeps:?}");
    }
    for restarts in
        [LiveCommand::Reset, LiveCommand::SetSeed(3), LiveCommand::SetHumans(4), LiveCommand::Lesson(1)]
    {
        assert!(restarts.restarts(), "{restarts:?}");
    }
    // And apply agrees: a measure switch keeps the step.
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    apply(world, LiveCommand::Step).unwrap();
    let step = world.resource::<SimClock>().step;
    apply(world, LiveCommand::SetMeasure(Measure::Reach)).unwrap();
    assert_eq!(world.resource::<SimClock>().step, step);
}
