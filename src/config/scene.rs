//! Scene files: a hand-made (or edited) episode's initial layout as JSON, for `eval --scene`,
//! `render --scene` and the visualiser. Every field is checked, and a bad one is named.
//!
//! ```json
//! { "format": "empowernav-scene/1",
//!   "seed": 0,
//!   "robot":  { "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1.0 },
//!   "humans": [ { "position": [-3, 0], "goal": [3, 0], "radius": 0.3, "v_pref": 1.0 } ] }
//! ```
//! `velocity` ([0, 0]) and `theta` (0) may be left out; `seed` seeds the estimator's noise.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{ConfigError, MAX_HUMANS};
use crate::scenario::{AgentInit, Scene};

/// The format this build reads and writes.
pub const SCENE_FORMAT: &str = "empowernav-scene/1";
/// How far from the origin a position or goal may be (metres).
pub const MAX_COORDINATE: f64 = 100.0;

/// One agent as a scene file writes it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AgentEntry {
    position: [f64; 2],
    goal: [f64; 2],
    #[serde(default, skip_serializing_if = "is_zero2")]
    velocity: [f64; 2],
    radius: f64,
    v_pref: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    theta: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero2(v: &[f64; 2]) -> bool {
    v.iter().all(is_zero)
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    format: String,
    #[serde(default)]
    seed: u32,
    robot: AgentEntry,
    humans: Vec<AgentEntry>,
}

impl From<AgentEntry> for AgentInit {
    fn from(a: AgentEntry) -> Self {
        Self {
            position: a.position,
            goal: a.goal,
            velocity: a.velocity,
            radius: a.radius,
            v_pref: a.v_pref,
            theta: a.theta,
        }
    }
}

impl From<&AgentInit> for AgentEntry {
    fn from(a: &AgentInit) -> Self {
        Self {
            position: a.position,
            goal: a.goal,
            velocity: a.velocity,
            radius: a.radius,
            v_pref: a.v_pref,
            theta: a.theta,
        }
    }
}

/// Checks one agent; `name` is its place in the file (`robot`, `humans[2]`).
fn check_agent(name: &str, a: &AgentInit) -> Result<(), ConfigError> {
    let coordinate = |field: &str, v: [f64; 2]| {
        if v.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
            Ok(())
        } else {
            Err(ConfigError::out_of_range(
                &format!("{name}.{field}"),
                format!("{v:?}"),
                &format!("two finite numbers within +-{MAX_COORDINATE} m"),
            ))
        }
    };
    coordinate("position", a.position)?;
    coordinate("goal", a.goal)?;
    if !(a.radius.is_finite() && (0.05..=2.0).contains(&a.radius)) {
        return Err(ConfigError::out_of_range(&format!("{name}.radius"), a.radius, "0.05..=2 m"));
    }
    if !(a.v_pref.is_finite() && a.v_pref > 0.0 && a.v_pref <= 5.0) {
        return Err(ConfigError::out_of_range(
            &format!("{name}.v_pref"),
            a.v_pref,
            "more than 0, at most 5 m/s",
        ));
    }
    let speed = (a.velocity[0].powi(2) + a.velocity[1].powi(2)).sqrt();
    if !(speed.is_finite() && speed <= a.v_pref) {
        return Err(ConfigError::out_of_range(
            &format!("{name}.velocity"),
            format!("{:?}", a.velocity),
            "a speed of at most its v_pref",
        ));
    }
    if !a.theta.is_finite() {
        return Err(ConfigError::out_of_range(&format!("{name}.theta"), a.theta, "a finite angle (radians)"));
    }
    Ok(())
}

/// Checks a scene: every agent's fields, at most [`MAX_HUMANS`] humans, no two agents overlapping
/// at the start (the first step would be a collision).
pub fn check_scene(scene: &Scene) -> Result<(), ConfigError> {
    check_agent("robot", &scene.robot)?;
    if scene.humans.len() > MAX_HUMANS as usize {
        return Err(ConfigError::out_of_range(
            "humans",
            scene.humans.len(),
            &format!("at most {MAX_HUMANS} humans"),
        ));
    }
    let names: Vec<String> = std::iter::once("robot".to_string())
        .chain((0..scene.humans.len()).map(|i| format!("humans[{i}]")))
        .collect();
    let agents: Vec<&AgentInit> = std::iter::once(&scene.robot).chain(&scene.humans).collect();
    for (i, a) in agents.iter().enumerate().skip(1) {
        check_agent(&names[i], a)?;
    }
    for i in 0..agents.len() {
        for j in 0..i {
            let (a, b) = (agents[i], agents[j]);
            let d =
                ((a.position[0] - b.position[0]).powi(2) + (a.position[1] - b.position[1]).powi(2)).sqrt();
            if d < a.radius + b.radius {
                return Err(ConfigError::out_of_range(
                    &format!("{}.position", names[i]),
                    format!("{:?}", a.position),
                    &format!(
                        "a start clear of {} ({d:.2} m apart, their radii need {:.2} m)",
                        names[j],
                        a.radius + b.radius
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A scene file's text, checked.
pub fn parse_scene(text: &str) -> Result<Scene, ConfigError> {
    let parse = |message: String| ConfigError::Parse { path: "<scene>".into(), message };
    let file: SceneFile = serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
    if file.format != SCENE_FORMAT {
        return Err(ConfigError::out_of_range(
            "format",
            format!("{:?}", file.format),
            &format!("{SCENE_FORMAT:?}"),
        ));
    }
    let scene = Scene {
        seed: file.seed,
        robot: file.robot.into(),
        humans: file.humans.into_iter().map(AgentInit::from).collect(),
    };
    check_scene(&scene)?;
    Ok(scene)
}

/// Reads and checks a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, ConfigError> {
    let text = super::read_file(path, crate::input::MAX_SCENE_BYTES, "scene file")?;
    parse_scene(&text).map_err(|e| match e {
        ConfigError::Parse { message, .. } => {
            ConfigError::Parse { path: path.display().to_string(), message }
        }
        ConfigError::OutOfRange { field, value, allowed } => ConfigError::Parse {
            path: path.display().to_string(),
            message: format!("{field} = {value} is out of range: allowed {allowed}"),
        },
        other => other,
    })
}

fn scene_file(scene: &Scene) -> SceneFile {
    SceneFile {
        format: SCENE_FORMAT.into(),
        seed: scene.seed,
        robot: (&scene.robot).into(),
        humans: scene.humans.iter().map(AgentEntry::from).collect(),
    }
}

/// A scene as a scene file's text.
pub fn scene_json(scene: &Scene) -> String {
    serde_json::to_string_pretty(&scene_file(scene)).expect("a scene serializes") + "\n"
}

/// A scene as a scene file's text on one line (a link's `scene=`).
pub fn scene_json_line(scene: &Scene) -> String {
    serde_json::to_string(&scene_file(scene)).expect("a scene serializes")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(x: f64, y: f64) -> AgentInit {
        AgentInit {
            position: [x, y],
            goal: [-x, -y],
            velocity: [0.0, 0.0],
            radius: 0.3,
            v_pref: 1.0,
            theta: 0.0,
        }
    }

    #[test]
    fn a_scene_round_trips_through_its_file() {
        let scene =
            Scene { seed: 7, robot: agent(0.0, -4.0), humans: vec![agent(-3.0, 0.0), agent(3.0, 1.0)] };
        assert_eq!(parse_scene(&scene_json(&scene)).unwrap(), scene);
        // Velocity and theta may be left out.
        let text = r#"{"format": "empowernav-scene/1", "robot": {"position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1},
            "humans": []}"#;
        let s = parse_scene(text).unwrap();
        assert_eq!((s.seed, s.robot.velocity, s.humans.len()), (0, [0.0, 0.0], 0));
    }

    #[test]
    fn bad_scene_files_name_the_field() {
        let good = scene_json(&Scene {
            seed: 0,
            robot: agent(0.0, -4.0),
            humans: vec![agent(-3.0, 0.0), agent(3.0, 1.0)],
        });
        for (from, to, message) in [
            ("empowernav-scene/1", "empowernav-scene/9", "format = \"empowernav-scene/9\" is out of range"),
            ("\"radius\": 0.3", "\"radius\": -1.0", "robot.radius = -1 is out of range"),
            ("-3.0,", "1e400,", "number out of range"),
            ("\"v_pref\": 1.0", "\"v_pref\": 0.0", "robot.v_pref = 0 is out of range"),
            (
                "3.0,\n        1.0",
                "-3.0,\n        0.2",
                "humans[1].position = [-3.0, 0.2] is out of range: allowed a start clear of humans[0]",
            ),
            ("\"seed\": 0", "\"seed\": -1", "invalid value"),
            ("\"humans\"", "\"people\"", "unknown field `people`"),
        ] {
            let text = good.replacen(from, to, 1);
            assert_ne!(text, good, "{from}");
            let e = parse_scene(&text).unwrap_err().to_string();
            assert!(e.contains(message), "{from} -> {to}: {e}");
        }
        let crowd = Scene {
            seed: 0,
            robot: agent(0.0, -40.0),
            humans: (0..51).map(|i| agent(i as f64, 0.0)).collect(),
        };
        assert!(check_scene(&crowd).unwrap_err().to_string().contains("humans = 51 is out of range"));
        assert!(parse_scene("{").is_err());
        assert!(parse_scene("").is_err());
    }
}
