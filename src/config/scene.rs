//! Scene files: a hand-made (or edited) episode's initial layout as JSON, for `eval --scene`,
//! `render --scene` and the visualiser. Every field is checked, and a bad one is named.
//!
//! ```json
//! { "format": "empowernav-scene/2",
//!   "seed": 0,
//!   "robot":  { "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1.0 },
//!   "humans": [ { "position": [-3, 0], "goal": [3, 0], "radius": 0.3, "v_pref": 1.0 } ],
//!   "obstacles": [ [[-1, -1], [1, -1], [1, 1], [-1, 1]], [[3, -2], [3, 2]] ] }
//! ```
//! `velocity` ([0, 0]) and `theta` (0) may be left out; `seed` seeds the estimator's noise.
//! `obstacles` (format 2; none if left out) are RVO2's polygons: counter-clockwise vertex lists,
//! two points for a wall segment. Format 1 files (no obstacles) are still read.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{ConfigError, MAX_HUMANS};
use crate::scenario::{AgentInit, Scene};

/// The format this build writes (and reads, with [`SCENE_FORMAT_V1`]).
pub const SCENE_FORMAT: &str = "empowernav-scene/2";
/// The format before walls, still read.
pub const SCENE_FORMAT_V1: &str = "empowernav-scene/1";
/// How far from the origin a position or goal may be (metres).
pub const MAX_COORDINATE: f64 = 100.0;
/// At most this many points on a human's route.
pub const MAX_ROUTE: usize = 16;

/// One agent as a scene file writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Format 2: the points a human walks through before its goal.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    route: Vec<[f64; 2]>,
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
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    obstacles: Vec<crate::walls::Polygon>,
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
            route: a.route,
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
            route: a.route.clone(),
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
    if a.route.len() > MAX_ROUTE {
        return Err(ConfigError::out_of_range(
            &format!("{name}.route"),
            a.route.len(),
            &format!("at most {MAX_ROUTE} points"),
        ));
    }
    for (i, &p) in a.route.iter().enumerate() {
        coordinate(&format!("route[{i}]"), p)?;
    }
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
/// at the start (the first step would be a collision), and the walls ([`check_walls`]).
pub fn check_scene(scene: &Scene) -> Result<(), ConfigError> {
    check_agent("robot", &scene.robot)?;
    if !scene.robot.route.is_empty() {
        return Err(ConfigError::out_of_range(
            "robot.route",
            format!("{:?}", scene.robot.route),
            "none (the robot's policy finds its own way; routes are for humans)",
        ));
    }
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
    check_walls(scene, &names, &agents)
}

/// The walls are simple counter-clockwise polygons within bounds ([`crate::walls::check_polygons`]),
/// no agent starts or has its goal touching one, and every goal can be walked to past them.
fn check_walls(scene: &Scene, names: &[String], agents: &[&AgentInit]) -> Result<(), ConfigError> {
    if scene.obstacles.is_empty() {
        return Ok(());
    }
    crate::walls::check_polygons(&scene.obstacles, MAX_COORDINATE)
        .map_err(|e| ConfigError::out_of_range(&e.field, e.value, &e.allowed))?;
    use parry2d_f64::math::Vector;
    let walls = crate::walls::Walls::new(&scene.obstacles);
    let everywhere: Vec<Vector> = agents
        .iter()
        .flat_map(|a| std::iter::once(a.position).chain(a.route.iter().copied()).chain([a.goal]))
        .map(Vector::from)
        .collect();
    let mut maps: Vec<(u64, crate::walls::reach::ReachMap)> = Vec::new();
    for (name, a) in names.iter().zip(agents) {
        let route = a.route.iter().enumerate().map(|(i, &p)| (format!("route[{i}]"), p));
        let points: Vec<(String, [f64; 2])> = [("position".to_string(), a.position)]
            .into_iter()
            .chain(route)
            .chain([("goal".into(), a.goal)])
            .collect();
        for (field, at) in points.iter().map(|(f, p)| (f.as_str(), *p)) {
            let clearance = walls.clearance(at.into());
            if clearance < a.radius {
                let why = if clearance < 0.0 {
                    "inside a wall".to_string()
                } else {
                    format!("{clearance:.2} m from a wall")
                };
                return Err(ConfigError::out_of_range(
                    &format!("{name}.{field}"),
                    format!("{at:?}"),
                    &format!("a point clear of the walls by its radius {} m ({why})", a.radius),
                ));
            }
        }
        for leg in points.windows(2) {
            let ((_, from), (field, to)) = (&leg[0], &leg[1]);
            let (from, to) = (Vector::from(*from), Vector::from(*to));
            // The straight way first; the grid (one per radius, over the whole scene) only where
            // it is blocked.
            let reached = walls.clearance_along(from, to) >= a.radius || {
                let key = a.radius.to_bits();
                if !maps.iter().any(|(k, _)| *k == key) {
                    maps.push((key, walls.reach_map(&everywhere, a.radius)));
                }
                maps.iter().find(|(k, _)| *k == key).is_some_and(|(_, m)| m.connects(from, to))
            };
            if !reached {
                return Err(ConfigError::out_of_range(
                    &format!("{name}.{field}"),
                    format!("{:?}", to.to_array()),
                    &format!(
                        "a point a body of radius {} m can walk to from the one before past the walls",
                        a.radius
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
    if file.format != SCENE_FORMAT && file.format != SCENE_FORMAT_V1 {
        return Err(ConfigError::out_of_range(
            "format",
            format!("{:?}", file.format),
            &format!("{SCENE_FORMAT:?} or {SCENE_FORMAT_V1:?}"),
        ));
    }
    let routes = std::iter::once(&file.robot).chain(&file.humans).any(|a| !a.route.is_empty());
    if file.format == SCENE_FORMAT_V1 && (!file.obstacles.is_empty() || routes) {
        return Err(ConfigError::out_of_range(
            "format",
            format!("{:?}", file.format),
            &format!("{SCENE_FORMAT:?} for a scene with obstacles or routes"),
        ));
    }
    let scene = Scene {
        seed: file.seed,
        robot: file.robot.clone().into(),
        humans: file.humans.into_iter().map(AgentInit::from).collect(),
        obstacles: file.obstacles,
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
        obstacles: scene.obstacles.clone(),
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
            route: vec![],
        }
    }

    #[test]
    fn a_scene_round_trips_through_its_file() {
        let scene = Scene {
            seed: 7,
            robot: agent(0.0, -4.0),
            humans: vec![agent(-3.0, 0.0), agent(3.0, 1.0)],
            obstacles: vec![],
        };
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
            obstacles: vec![],
        });
        for (from, to, message) in [
            ("empowernav-scene/2", "empowernav-scene/9", "format = \"empowernav-scene/9\" is out of range"),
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
            obstacles: vec![],
        };
        assert!(check_scene(&crowd).unwrap_err().to_string().contains("humans = 51 is out of range"));
        assert!(parse_scene("{").is_err());
        assert!(parse_scene("").is_err());
    }

    /// A doorway: a wall across y = 0 with a 1.2 m gap at x in [-0.6, 0.6].
    fn doorway() -> Vec<crate::walls::Polygon> {
        vec![vec![[-5.0, 0.0], [-0.6, 0.0]], vec![[0.6, 0.0], [5.0, 0.0]]]
    }

    #[test]
    fn scenes_with_walls_round_trip_and_version_1_is_still_read() {
        let scene = Scene {
            seed: 3,
            robot: agent(0.0, -4.0),
            humans: vec![agent(-3.0, 2.0)],
            obstacles: [doorway(), vec![vec![[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]]]].concat(),
        };
        let text = scene_json(&scene);
        assert!(text.contains("empowernav-scene/2") && text.contains("obstacles"), "{text}");
        assert_eq!(parse_scene(&text).unwrap(), scene);
        assert_eq!(parse_scene(&scene_json_line(&scene)).unwrap(), scene);
        let v1 = text.replace("empowernav-scene/2", "empowernav-scene/1");
        assert!(parse_scene(&v1).unwrap_err().to_string().contains("for a scene with obstacles"));
        let open = Scene { obstacles: vec![], ..scene };
        let v1 = scene_json(&open).replace("empowernav-scene/2", "empowernav-scene/1");
        assert_eq!(parse_scene(&v1).unwrap(), open);
    }

    #[test]
    fn walls_that_trap_an_agent_or_its_goal_are_refused_naming_it() {
        let with = |humans: Vec<AgentInit>, obstacles: Vec<crate::walls::Polygon>| Scene {
            seed: 0,
            robot: agent(0.0, -4.0),
            humans,
            obstacles,
        };
        assert!(check_scene(&with(vec![agent(-3.0, 2.0)], doorway())).is_ok());
        let closed = vec![vec![[-5.0, 0.0], [5.0, 0.0]]];
        let long = |x: f64| AgentInit { goal: [x, 9.0], ..agent(x, -1.0) };
        // A closed room of four segments round (8, 9).
        let room: Vec<crate::walls::Polygon> = vec![
            vec![[6.0, 7.0], [10.0, 7.0]],
            vec![[10.0, 7.0], [10.0, 11.0]],
            vec![[10.0, 11.0], [6.0, 11.0]],
            vec![[6.0, 11.0], [6.0, 7.0]],
        ];
        let pillar = vec![vec![[-3.5, 1.5], [-2.5, 1.5], [-2.5, 2.5], [-3.5, 2.5]]];
        for (scene, message) in [
            (
                with(vec![agent(-3.0, 0.1)], doorway()),
                "humans[0].position = [-3.0, 0.1] is out of range: allowed a point clear of the walls by its radius 0.3 m (0.10 m from a wall)",
            ),
            (
                with(vec![agent(-3.0, 2.0)], pillar),
                "humans[0].position = [-3.0, 2.0] is out of range: allowed a point clear of the walls by its radius 0.3 m (inside a wall)",
            ),
            (with(vec![AgentInit { goal: [3.0, -0.2], ..agent(-3.0, 2.0) }], doorway()), "humans[0].goal"),
            (
                with(vec![long(8.0)], room.clone()),
                "humans[0].goal = [8.0, 9.0] is out of range: allowed a point a body of radius 0.3 m can walk to",
            ),
            (with(vec![], vec![vec![[0.0, 0.0]]]), "obstacles[0] = 1 vertices"),
            (with(vec![], vec![vec![[0.0, 0.0], [1e9, 0.0]]]), "obstacles[0][1]"),
        ] {
            let e = check_scene(&scene).unwrap_err().to_string();
            assert!(e.contains(message), "{e}");
        }
        // A wall the body can walk round is no obstacle to reaching the goal.
        assert!(check_scene(&with(vec![], closed)).is_ok());
        // The robot's goal shut in the room.
        let shut = Scene { robot: AgentInit { goal: [8.0, 9.0], ..agent(0.0, -4.0) }, ..with(vec![], room) };
        let e = check_scene(&shut).unwrap_err().to_string();
        assert!(e.contains("robot.goal = [8.0, 9.0]"), "{e}");
    }
}
