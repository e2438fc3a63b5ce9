//! Links that reproduce a view (the browser's URL query): a link opens the state it names, the
//! state writes the same link back, and hostile values (unicode, NaN, negative, 10 kB, broken
//! percent escapes, unknown fields) are ignored with a notice naming the field, never a panic.

use std::path::PathBuf;

use bevy::prelude::*;
use empowernav::config::RobotPolicyKind;
use empowernav::live::compare::{CompareMode, PaneRobot};
use empowernav::live::edit::{Handle, SceneEdit};
use empowernav::live::link::{Link, open_link, parse_query, percent_decode, percent_encode};
use empowernav::live::{
    LiveCommand, LiveModels, LiveSettings, LiveTimeline, OpenLesson, Playback, apply, headless_live_app,
};
use empowernav::scenario::ScenarioKind;

fn models() -> LiveModels {
    LiveModels::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"))
}

/// Opens `query` in a fresh session.
fn opened(query: &str) -> (App, Vec<String>) {
    let mut app = headless_live_app(models());
    let (link, mut notices) = parse_query(query);
    notices.extend(open_link(app.world_mut(), &link));
    (app, notices)
}

#[test]
fn a_link_opens_its_state_and_the_state_writes_the_same_link() {
    let query = "?policy=linear&humans=7&scenario=square&visible=1&case=3&speed=2&step=5";
    let (mut app, notices) = opened(query);
    assert!(notices.is_empty(), "{notices:?}");
    let world = app.world_mut();
    let settings = world.resource::<LiveSettings>().clone();
    assert_eq!(settings.policy, RobotPolicyKind::Linear);
    assert_eq!(settings.humans, 7);
    assert_eq!(settings.scenario, ScenarioKind::SquareCrossing);
    assert!(settings.visible);
    assert_eq!(settings.seed, 1003, "case 3 is seed 1003");
    assert_eq!(world.resource::<Playback>().speed, 2.0);
    assert!(!world.resource::<Playback>().playing, "a link with a step opens paused there");
    assert_eq!(world.resource::<LiveTimeline>().shown(), 5);
    assert_eq!(Link::of_world(world).query(), query, "the state writes the link it was opened from");
}

#[test]
fn compare_lesson_and_edited_scene_links_reopen_what_wrote_them() {
    // Compare mode at a step.
    let (mut app, notices) = opened("?case=2&compare=orca,none&step=3");
    assert!(notices.is_empty(), "{notices:?}");
    let world = app.world_mut();
    {
        let mode = world.resource::<CompareMode>();
        let c = mode.0.as_ref().expect("compare mode opened");
        assert_eq!(
            c.panes.iter().map(|p| p.robot).collect::<Vec<_>>(),
            [PaneRobot::Policy(RobotPolicyKind::Orca), PaneRobot::None]
        );
        assert_eq!(c.cursor, 3);
    }
    let written = Link::of_world(world).query();
    assert!(written.contains("compare=orca%2Cnone") && written.contains("step=3"), "{written}");

    // A lesson with panes, and its written link opened again.
    let (mut app, notices) = opened("?lesson=5");
    assert!(notices.is_empty(), "{notices:?}");
    let world = app.world_mut();
    assert_eq!(world.resource::<OpenLesson>().0, Some(5));
    assert!(world.resource::<CompareMode>().0.is_some(), "lesson 5 compares policies");
    let written = Link::of_world(world).query();
    let (mut again, notices) = opened(&written);
    assert!(notices.is_empty(), "{notices:?}");
    assert_eq!(Link::of_world(again.world_mut()).query(), written);

    // An edited scene travels in the link, exactly.
    let mut app = headless_live_app(models());
    let world = app.world_mut();
    apply(world, LiveCommand::Edit(SceneEdit::Move { handle: Handle::Human(1), to: [0.321, 1.5] })).unwrap();
    apply(world, LiveCommand::Edit(SceneEdit::AddHuman([-3.3, 1.1]))).unwrap();
    let scene = world.resource::<LiveTimeline>().scene.clone().unwrap();
    let written = Link::of_world(world).query();
    assert!(written.contains("scene=") && !written.contains("humans="), "{written}");
    assert!(written.len() < 4000, "{} characters", written.len());
    let (mut again, notices) = opened(&written);
    assert!(notices.is_empty(), "{notices:?}");
    let world = again.world_mut();
    assert_eq!(world.resource::<LiveTimeline>().scene.as_ref(), Some(&scene));
    assert_eq!(world.resource::<LiveSettings>().scene.as_ref(), Some(&scene));
}

#[test]
fn hostile_values_are_ignored_with_a_notice_and_defaults() {
    let long = "9".repeat(10_240);
    let query = format!(
        "?humans=%E4%BA%94&speed=NaN&case=-1&seed={long}&policy=%FF%FE&visible=maybe&lesson=0&step=-3\
         &compare=NaN&scenario=%ZZ&scene=%7Bnot%20json&what=1&=&&speed=1e309&humans=31&humans=-2&case=1000"
    );
    let (link, notices) = parse_query(&query);
    assert_eq!(link, Link::default(), "nothing hostile was taken");
    for needle in [
        "ignored humans=\"五\": allowed a whole number 0..=30",
        "ignored speed=\"NaN\": allowed 0.25..=8",
        "ignored case=\"-1\": allowed a CrowdNav test case 0..=999",
        "ignored seed: 10240 characters long (at most 64)",
        "ignored policy: its value is not readable text",
        "ignored visible=\"maybe\"",
        "ignored lesson=\"0\": allowed a lesson 1..=8",
        "ignored step=\"-3\"",
        "ignored compare=\"NaN\"",
        "ignored scenario: its value is not readable text",
        "ignored scene:",
        "ignored unknown field \"what\"",
        // Repeats: the first value stands (refused above), each repeat is named.
        "ignored the second \"speed\"",
        "ignored the second \"humans\"",
        "ignored the second \"case\"",
    ] {
        assert!(notices.iter().any(|n| n.contains(needle)), "no notice {needle:?} in {notices:#?}");
    }
    // The session opens its defaults.
    let (mut app, _) = opened(&query);
    let world = app.world_mut();
    assert_eq!(*world.resource::<LiveSettings>(), LiveSettings::default());

    // A query over the limit is ignored whole; empty and odd ones open the defaults.
    let (link, notices) = parse_query(&format!("?policy=sarl&x={}", "a".repeat(20_000)));
    assert_eq!(link, Link::default());
    assert!(notices[0].contains("at most 16384"), "{notices:?}");
    for odd in ["", "?", "?&&&", "?=", "?policy", "?%", "?policy=%4", "?\u{1F600}=\u{1F600}"] {
        let (link, _) = parse_query(odd);
        assert_eq!(link, Link::default(), "{odd:?}");
    }
    // A scene in the link that does not check names its field.
    let bad = percent_encode(
        r#"{"format":"empowernav-scene/1","robot":{"position":[0,-4],"goal":[0,4],"radius":0.3,"v_pref":1},"humans":[{"position":[0,-4],"goal":[0,4],"radius":0.3,"v_pref":1}]}"#,
    );
    let (link, notices) = parse_query(&format!("?scene={bad}"));
    assert_eq!(link.scene, None);
    assert!(notices[0].contains("humans[0].position"), "{notices:?}");
}

#[test]
fn percent_encoding_round_trips_any_text() {
    for text in ["", "plain", "a b&c=d%e+f", "{\"x\":[1,-2.5]}", "\u{4E94}\u{1F600}", "100%"] {
        assert_eq!(percent_decode(&percent_encode(text)).as_deref(), Some(text));
    }
    assert_eq!(percent_decode("a+b%20c").as_deref(), Some("a b c"));
    assert_eq!(percent_decode("%"), None);
    assert_eq!(percent_decode("%G0"), None);
    assert_eq!(percent_decode("%C3%28"), None, "not UTF-8");
}

#[test]
fn the_measure_shown_is_part_of_a_link() {
    use empowernav::empowerment::Measure;
    let query = "?policy=orca&humans=5&scenario=circle&visible=0&case=2&measure=reach&step=6";
    let (mut app, notices) = opened(query);
    assert!(notices.is_empty(), "{notices:?}");
    let world = app.world_mut();
    assert_eq!(world.resource::<LiveSettings>().measure, Measure::Reach);
    let frame = world.resource::<LiveTimeline>().coloured_by().expect("a scored step").clone();
    let reach = frame.value(0, Measure::Reach).expect("reach is measured");
    assert!((0.0..=33f32.ln() + 1e-6).contains(&reach), "reach {reach} in 0..=ln 33");
    assert_eq!(Link::of_world(world).query(), query);
    let (_, notices) = opened("?measure=empowerment");
    assert_eq!(notices, vec!["ignored measure=\"empowerment\": allowed paper, stochastic, reach, map_exact"]);
}

#[test]
fn links_naming_no_graph_a_broken_escape_or_a_field_twice_are_refused() {
    for (query, says) in [
        ("?policy=onnx", "ignored policy=\"onnx\""),
        ("?compare=orca,onnx", "ignored compare=\"orca,onnx\""),
        ("?seed=%+9", "ignored seed: its value is not readable text"),
        ("?seed=%4", "ignored seed: its value is not readable text"),
        ("?seed=1&seed=2", "ignored the second \"seed\""),
    ] {
        let (_, notices) = parse_query(query);
        assert!(notices.iter().any(|n| n.contains(says)), "{query}: {notices:?}");
    }
    assert_eq!(percent_decode("%+9"), None, "not a tab");
    assert_eq!(percent_decode("a+b%2Cc"), Some("a b,c".into()));
    let (link, notices) = parse_query("?seed=1&seed=2");
    assert_eq!((link.seed, notices.len()), (Some(1), 1), "the first stands");
    // The command line refuses them, and an ONNX policy that is not loaded, before any window.
    for (query, says) in
        [("?policy=onnx", "policy=\"onnx\""), ("?policy=onnx:mine", "onnx:mine is not loaded")]
    {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .args(["gui", "--link", query])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{query}: {e}");
        assert!(e.contains(says), "{query}: {e}");
    }
}
