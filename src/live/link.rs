//! Links that reproduce a view: the live session's choices as a URL query
//! (`?policy=sarl&humans=10&scenario=circle&visible=1&case=3&speed=2&step=40`), read when the
//! browser page loads and written back as they change. A value that is not allowed (unicode,
//! NaN, negative, over-long) is ignored with a notice that names the field and what it allows;
//! the rest of the link still opens.
//!
//! Fields: `policy` (orca, linear, sarl, sac), `humans` (0..=30), `scenario` (circle, square),
//! `visible` (0/1, true/false), `seed` (a u32) or `case` (CrowdNav test case 0..=999), `speed`
//! (0.25..=8), `step` (the step shown, paused there), `lesson` (1..=8), `compare` (2-4 of orca,
//! linear, sarl, sac, none), `scene` (a scene file's JSON, percent-encoded, for an edited scene),
//! `measure` (paper, stochastic, reach, map_exact: what the colours and the plot show).

use bevy::prelude::*;

use super::{LiveCommand, LiveSettings, LiveTimeline, OpenLesson, Playback, SPEED_RANGE, compare, lessons};
use crate::config::RobotPolicyKind;
use crate::config::scene::{parse_scene, scene_json_line};
use crate::scenario::{ScenarioKind, Scene, SeedSpec};

/// The longest query read; a longer one is ignored whole.
pub const MAX_QUERY: usize = 16_384;
/// The longest value of any field but `scene`.
pub const MAX_VALUE: usize = 64;
/// The longest `scene` value (30 humans take about 6,000 characters).
pub const MAX_SCENE: usize = 12_000;
/// The furthest `step` a link may ask for.
pub const MAX_STEP: usize = 2_000;

/// What a link asks for; `None` leaves that choice as it is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Link {
    pub policy: Option<RobotPolicyKind>,
    pub humans: Option<i64>,
    pub scenario: Option<ScenarioKind>,
    pub visible: Option<bool>,
    pub seed: Option<u32>,
    pub speed: Option<f64>,
    pub step: Option<usize>,
    pub lesson: Option<usize>,
    pub compare: Option<Vec<compare::PaneRobot>>,
    pub scene: Option<Scene>,
    /// The measure shown (`measure=reach`).
    pub measure: Option<crate::empowerment::Measure>,
}

/// `%XX` and `+` decoded (by the `percent-encoding` crate); `None` where a `%` is not followed by
/// two hex digits (`%+9` is no tab) or the bytes are not UTF-8.
pub fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let well_formed = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'%')
        .all(|(i, _)| bytes.get(i + 1..i + 3).is_some_and(|h| h.iter().all(u8::is_ascii_hexdigit)));
    if !well_formed {
        return None;
    }
    let spaced = text.replace('+', " ");
    percent_encoding::percent_decode_str(&spaced).decode_utf8().ok().map(|s| s.into_owned())
}

/// Every byte but `A-Z a-z 0-9 - _ . ~` as `%XX`.
pub fn percent_encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// A query's text (with or without its `?`) as a link, and a notice for every value ignored.
pub fn parse_query(query: &str) -> (Link, Vec<String>) {
    let mut link = Link::default();
    let mut notices = Vec::new();
    let query = query.strip_prefix('?').unwrap_or(query);
    if query.len() > MAX_QUERY {
        notices.push(format!(
            "the link is {} characters long (at most {MAX_QUERY}); it was ignored",
            query.len()
        ));
        return (link, notices);
    }
    let mut seen = std::collections::BTreeSet::new();
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (key, raw) = pair.split_once('=').unwrap_or((pair, ""));
        let Some(key) = percent_decode(key).filter(|k| k.len() <= MAX_VALUE) else {
            notices.push("ignored a field whose name is not readable".into());
            continue;
        };
        // A repeated field would silently take its last value: the first stands, and says so.
        if !seen.insert(key.clone()) {
            notices.push(format!("ignored the second {key:?}: each field once"));
            continue;
        }
        let limit = if key == "scene" { MAX_SCENE } else { MAX_VALUE };
        if raw.len() > limit {
            notices.push(format!("ignored {key}: {} characters long (at most {limit})", raw.len()));
            continue;
        }
        let Some(value) = percent_decode(raw) else {
            notices.push(format!("ignored {key}: its value is not readable text"));
            continue;
        };
        let shown: String = value.chars().take(24).collect();
        let mut ignore = |allowed: &str| notices.push(format!("ignored {key}={shown:?}: allowed {allowed}"));
        match key.as_str() {
            // `onnx` alone names no graph (a config's placeholder until its file is read).
            "policy" => match crate::policy::registry::parse(&value) {
                Some(p) if p != RobotPolicyKind::Onnx(crate::config::OnnxName::UNNAMED) => {
                    link.policy = Some(p)
                }
                _ => ignore(&crate::policy::registry::names_allowed()),
            },
            "humans" => match value.parse::<i64>() {
                Ok(n) if (0..=super::MAX_LIVE_HUMANS).contains(&n) => link.humans = Some(n),
                _ => ignore(&format!("a whole number 0..={}", super::MAX_LIVE_HUMANS)),
            },
            "scenario" => match ScenarioKind::parse(&value) {
                Some(kind) => link.scenario = Some(kind),
                None => ignore("circle, square"),
            },
            "visible" => match value.as_str() {
                "1" | "true" => link.visible = Some(true),
                "0" | "false" => link.visible = Some(false),
                _ => ignore("0, 1, true, false"),
            },
            "seed" => match value.parse::<u32>() {
                Ok(s) => link.seed = Some(s),
                Err(_) => ignore(&format!("a whole number 0..={}", u32::MAX)),
            },
            "case" => {
                let cases = SeedSpec::CrowdNavTest;
                match value.parse::<u64>() {
                    Ok(i) if i < cases.capacity() => link.seed = Some(cases.seed(i as usize)),
                    _ => ignore(&format!("a CrowdNav test case 0..={}", cases.capacity() - 1)),
                }
            }
            "speed" => match value.parse::<f64>() {
                Ok(v) if v.is_finite() && (SPEED_RANGE.0..=SPEED_RANGE.1).contains(&v) => {
                    link.speed = Some(v)
                }
                _ => ignore(&format!("{}..={} (x real time)", SPEED_RANGE.0, SPEED_RANGE.1)),
            },
            "step" => match value.parse::<usize>() {
                Ok(k) if k <= MAX_STEP => link.step = Some(k),
                _ => ignore(&format!("a whole number 0..={MAX_STEP}")),
            },
            "measure" => match crate::empowerment::Measure::parse(&value) {
                Some(m) => link.measure = Some(m),
                None => ignore("paper, stochastic, reach, map_exact"),
            },
            "lesson" => match value.parse::<usize>() {
                Ok(n) if lessons::lesson(n).is_ok() => link.lesson = Some(n),
                _ => ignore(&format!("a lesson 1..={}", lessons::lessons().len())),
            },
            "compare" => match compare::PaneRobot::parse_list(&value) {
                Ok(panes)
                    if !panes.contains(&compare::PaneRobot::Policy(RobotPolicyKind::Onnx(
                        crate::config::OnnxName::UNNAMED,
                    ))) =>
                {
                    link.compare = Some(panes)
                }
                _ => ignore("2 to 4 distinct of orca, linear, sarl, sac, onnx:NAME, none, comma-separated"),
            },
            "scene" => match parse_scene(&value) {
                Ok(scene) if scene.humans.len() <= super::MAX_LIVE_HUMANS as usize => {
                    link.scene = Some(scene)
                }
                Ok(scene) => ignore(&format!(
                    "at most {} humans (it has {})",
                    super::MAX_LIVE_HUMANS,
                    scene.humans.len()
                )),
                Err(crate::config::ConfigError::Parse { message, .. }) => {
                    notices.push(format!("ignored scene: not a scene file's JSON: {message}"))
                }
                Err(e) => notices.push(format!("ignored scene: {e}")),
            },
            _ => notices.push(format!(
                "ignored unknown field {shown:?}",
                shown = key.chars().take(24).collect::<String>()
            )),
        }
    }
    (link, notices)
}

impl Link {
    /// The link as a query (with its `?`), fields in a fixed order.
    pub fn query(&self) -> String {
        let mut fields: Vec<(&str, String)> = Vec::new();
        if let Some(n) = self.lesson {
            fields.push(("lesson", n.to_string()));
        }
        if let Some(p) = self.policy {
            fields.push(("policy", p.name().into()));
        }
        if let Some(n) = self.humans {
            fields.push(("humans", n.to_string()));
        }
        if let Some(s) = self.scenario {
            fields.push(("scenario", s.short_name().into()));
        }
        if let Some(v) = self.visible {
            fields.push(("visible", u8::from(v).to_string()));
        }
        if let Some(seed) = self.seed {
            let cases = SeedSpec::CrowdNavTest;
            let first = cases.seed(0);
            match seed.checked_sub(first) {
                Some(i) if u64::from(i) < cases.capacity() => fields.push(("case", i.to_string())),
                _ => fields.push(("seed", seed.to_string())),
            }
        }
        if let Some(panes) = &self.compare {
            fields.push(("compare", panes.iter().map(|p| p.name()).collect::<Vec<_>>().join(",")));
        }
        if let Some(m) = self.measure {
            fields.push(("measure", m.name().into()));
        }
        if let Some(v) = self.speed {
            fields.push(("speed", format!("{v}")));
        }
        if let Some(k) = self.step {
            fields.push(("step", k.to_string()));
        }
        if let Some(scene) = &self.scene {
            fields.push(("scene", scene_json_line(scene)));
        }
        let parts: Vec<String> =
            fields.into_iter().map(|(k, v)| format!("{k}={}", percent_encode(&v))).collect();
        format!("?{}", parts.join("&"))
    }

    /// What the session shows now. The step is written only while paused (a playing episode's
    /// link opens at its start); a hand-made scene replaces the crowd size.
    pub fn of_world(world: &World) -> Self {
        let settings = world.resource::<LiveSettings>();
        let playback = world.resource::<Playback>();
        let compare_mode = world.resource::<compare::CompareMode>();
        let (compare, step, playing, speed) = match &compare_mode.0 {
            Some(session) => (
                Some(session.panes.iter().map(|p| p.robot).collect()),
                session.cursor,
                session.playing,
                session.speed,
            ),
            None => (None, world.resource::<LiveTimeline>().shown(), playback.playing, playback.speed),
        };
        Self {
            policy: Some(settings.policy),
            humans: settings.scene.is_none().then_some(settings.humans),
            scenario: Some(settings.scenario),
            visible: Some(settings.visible),
            seed: Some(settings.seed),
            speed: (speed != 1.0).then_some(speed),
            step: (!playing && step > 0).then_some(step),
            lesson: world.resource::<OpenLesson>().0,
            compare,
            scene: settings.scene.clone(),
            measure: (settings.measure != crate::empowerment::Measure::Paper).then_some(settings.measure),
        }
    }
}

/// Opens `link` in the session: lesson first, then the scene (hand-made, or a seed's crowd),
/// policy, visibility, compare panes, speed and the step (played to, then paused). Returns a
/// notice for each part that could not be opened (a policy whose model is missing, say).
pub fn open_link(world: &mut World, link: &Link) -> Vec<String> {
    let mut notices = Vec::new();
    let run = |world: &mut World, notices: &mut Vec<String>, what: &str, command: LiveCommand| {
        if let Err(e) = super::apply(world, command) {
            notices.push(format!("{what}: {e}"));
        }
    };
    if let Some(n) = link.lesson {
        run(world, &mut notices, "lesson", LiveCommand::Lesson(n));
    }
    // A lesson may open compare mode itself.
    if link.lesson.is_none() {
        super::close_compare(world);
    }
    if let Some(p) = link.policy
        && world.resource::<LiveSettings>().policy != p
    {
        run(world, &mut notices, "policy", LiveCommand::SetPolicy(p));
    }
    let current = world.resource::<LiveSettings>().clone();
    if let Some(scene) = &link.scene {
        if current.scene.as_ref() != Some(scene) {
            run(world, &mut notices, "scene", LiveCommand::LoadScene(scene.clone()));
        }
    } else {
        let wanted = LiveSettings {
            humans: link.humans.unwrap_or(current.humans),
            scenario: link.scenario.unwrap_or(current.scenario),
            seed: link.seed.unwrap_or(current.seed),
            scene: if link.humans.is_some() || link.seed.is_some() || link.scenario.is_some() {
                None
            } else {
                current.scene.clone()
            },
            ..current.clone()
        };
        if wanted != current
            && let Err(e) = super::reset(world, wanted)
        {
            notices.push(format!("scene: {e}"));
        }
    }
    if let Some(v) = link.visible
        && world.resource::<LiveSettings>().visible != v
    {
        run(world, &mut notices, "visible", LiveCommand::SetVisible(v));
    }
    if let Some(panes) = &link.compare {
        run(world, &mut notices, "compare", LiveCommand::Compare(panes.clone()));
    }
    if let Some(m) = link.measure {
        run(world, &mut notices, "measure", LiveCommand::SetMeasure(m));
    }
    let speed = link.speed.unwrap_or(world.resource::<Playback>().speed);
    world.resource_mut::<Playback>().speed = speed;
    if let Some(session) = world.resource_mut::<compare::CompareMode>().0.as_mut() {
        session.speed = speed;
    }
    if let Some(k) = link.step {
        world.resource_mut::<Playback>().playing = false;
        if let Some(session) = world.resource_mut::<compare::CompareMode>().0.as_mut() {
            session.playing = false;
            while session.cursor < k && session.step_forward() {}
        } else {
            while world.resource::<LiveTimeline>().shown() < k
                && !world.resource::<crate::sim::Episode>().is_done()
            {
                super::step_once(world);
            }
        }
    }
    notices
}
