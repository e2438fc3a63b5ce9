//! Editing a scene by hand (the visualiser's "Edit scene"): move the robot, a human or either's
//! goal, add a human, remove one, draw a wall (a segment or a rectangle) or remove one. An edit applies to the episode's *initial* scene, which is then
//! checked as a scene file is ([`crate::config::scene::check_scene`]) and restarted from step 0.
//! Coordinates are kept to the millimetre, so a scene written into a link or a file reads back
//! exactly.

use crate::config::HumanConfig;
use crate::config::scene::check_scene;
use crate::scenario::{AgentInit, Scene};

/// Something that can be dragged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle {
    Robot,
    RobotGoal,
    Human(usize),
    HumanGoal(usize),
}

/// One change to a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneEdit {
    /// Puts a body or a goal at a point (metres).
    Move {
        handle: Handle,
        to: [f64; 2],
    },
    /// A new human standing at a point, heading through the centre to the other side.
    AddHuman([f64; 2]),
    RemoveHuman(usize),
    /// A wall drawn by a drag from one point to another (metres).
    AddWall {
        shape: WallShape,
        from: [f64; 2],
        to: [f64; 2],
    },
    RemoveWall(usize),
}

/// What a drag in the editor's wall mode draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WallShape {
    /// A wall segment from the press to the release.
    #[default]
    Segment,
    /// A solid rectangle with the press and the release at opposite corners.
    Rectangle,
}

impl WallShape {
    /// The polygon a drag from `from` to `to` draws (a rectangle counter-clockwise, as RVO2's
    /// solid obstacles are).
    pub fn polygon(self, from: [f64; 2], to: [f64; 2]) -> crate::walls::Polygon {
        match self {
            Self::Segment => vec![from, to],
            Self::Rectangle => {
                let (x0, x1) = (from[0].min(to[0]), from[0].max(to[0]));
                let (y0, y1) = (from[1].min(to[1]), from[1].max(to[1]));
                crate::scenario::walled::rectangle(x0, y0, x1, y1)
            }
        }
    }
}

/// The shortest wall or rectangle side a drag draws (metres): a shorter drag is a tap.
pub const MIN_WALL: f64 = 0.1;

/// How close to a body or goal a press picks it (metres beyond its radius; goals count as 0.2 m).
pub const PICK_REACH: f64 = 0.25;

/// Rounds to the millimetre.
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

fn mm2(v: [f64; 2]) -> [f64; 2] {
    [mm(v[0]), mm(v[1])]
}

/// `scene` to the millimetre (every coordinate, radius and speed).
pub fn to_millimetres(scene: &Scene) -> Scene {
    let round = |a: &AgentInit| AgentInit {
        position: mm2(a.position),
        goal: mm2(a.goal),
        velocity: mm2(a.velocity),
        radius: mm(a.radius),
        v_pref: mm(a.v_pref),
        theta: mm(a.theta),
        route: a.route.iter().map(|&v| mm2(v)).collect(),
    };
    let corners = |p: &Vec<[f64; 2]>| p.iter().map(|&v| mm2(v)).collect();
    Scene {
        seed: scene.seed,
        robot: round(&scene.robot),
        humans: scene.humans.iter().map(round).collect(),
        obstacles: scene.obstacles.iter().map(corners).collect(),
    }
}

/// `scene` with `edit` made, checked; `humans` gives a new human's radius and v_pref, and
/// `max_humans` caps the crowd. A refused edit names why (overlap, range, no such human).
pub fn edited(
    scene: &Scene,
    edit: &SceneEdit,
    humans: &HumanConfig,
    max_humans: usize,
) -> Result<Scene, String> {
    let mut out = to_millimetres(scene);
    let count = out.humans.len();
    let human = |i: usize| if i < count { Ok(i) } else { Err(format!("there is no human {i}")) };
    match *edit {
        SceneEdit::Move { handle, to } => {
            if !to.iter().all(|v| v.is_finite()) {
                return Err(format!("cannot move to {to:?}"));
            }
            let to = mm2(to);
            match handle {
                Handle::Robot => out.robot.position = to,
                Handle::RobotGoal => out.robot.goal = to,
                Handle::Human(i) => {
                    let i = human(i)?;
                    out.humans[i].position = to;
                }
                Handle::HumanGoal(i) => {
                    let i = human(i)?;
                    out.humans[i].goal = to;
                }
            }
        }
        SceneEdit::AddHuman(at) => {
            if out.humans.len() >= max_humans {
                return Err(format!("the scene has {} humans, the most it may hold", out.humans.len()));
            }
            if !at.iter().all(|v| v.is_finite()) {
                return Err(format!("cannot add a human at {at:?}"));
            }
            let at = mm2(at);
            // Across the centre, as CrowdNav's circle crossing sends its humans; from the centre
            // itself, upwards.
            let goal = if (at[0] * at[0] + at[1] * at[1]).sqrt() >= 1.0 {
                [-at[0], -at[1]]
            } else {
                [at[0], at[1] + 4.0]
            };
            out.humans.push(AgentInit {
                position: at,
                goal: mm2(goal),
                velocity: [0.0, 0.0],
                radius: mm(humans.radius),
                v_pref: mm(humans.v_pref),
                theta: 0.0,
                route: Vec::new(),
            });
        }
        SceneEdit::RemoveHuman(i) => {
            let i = human(i)?;
            out.humans.remove(i);
        }
        SceneEdit::AddWall { shape, from, to } => {
            if !from.iter().chain(&to).all(|v| v.is_finite()) {
                return Err(format!("cannot draw a wall from {from:?} to {to:?}"));
            }
            let (from, to) = (mm2(from), mm2(to));
            let (dx, dy) = ((to[0] - from[0]).abs(), (to[1] - from[1]).abs());
            let short = match shape {
                WallShape::Segment => dx.hypot(dy) < MIN_WALL,
                WallShape::Rectangle => dx < MIN_WALL || dy < MIN_WALL,
            };
            if short {
                return Err(format!("a wall needs at least {MIN_WALL} m (drag further)"));
            }
            out.obstacles.push(shape.polygon(from, to));
        }
        SceneEdit::RemoveWall(i) => {
            if i >= out.obstacles.len() {
                return Err(format!("there is no wall {i}"));
            }
            out.obstacles.remove(i);
        }
    }
    check_scene(&out).map_err(|e| e.to_string())?;
    Ok(out)
}

/// The wall nearest `point` within [`PICK_REACH`] (or that holds it), if any.
pub fn wall_at(scene: &Scene, point: [f64; 2]) -> Option<usize> {
    scene
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, polygon)| {
            (i, crate::walls::Walls::new(std::slice::from_ref(polygon)).clearance(point.into()))
        })
        .filter(|&(_, d)| d <= PICK_REACH)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// The handle nearest `point` within reach: bodies before goals.
pub fn handle_at(scene: &Scene, point: [f64; 2]) -> Option<Handle> {
    let distance = |p: [f64; 2]| ((p[0] - point[0]).powi(2) + (p[1] - point[1]).powi(2)).sqrt();
    let nearest = |candidates: Vec<(Handle, f64)>| {
        candidates
            .into_iter()
            .filter(|&(_, d)| d <= PICK_REACH)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(h, _)| h)
    };
    let bodies = scene
        .humans
        .iter()
        .enumerate()
        .map(|(i, h)| (Handle::Human(i), distance(h.position) - h.radius))
        .chain(std::iter::once((Handle::Robot, distance(scene.robot.position) - scene.robot.radius)))
        .collect();
    let goals = scene
        .humans
        .iter()
        .enumerate()
        .map(|(i, h)| (Handle::HumanGoal(i), distance(h.goal) - 0.2))
        .chain(std::iter::once((Handle::RobotGoal, distance(scene.robot.goal) - 0.2)))
        .collect();
    nearest(bodies).or_else(|| nearest(goals))
}
