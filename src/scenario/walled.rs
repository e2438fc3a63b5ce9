//! The standard social-navigation scenarios (Francis et al. 2023, "Principles and Guidelines for
//! Evaluating Social Robot Navigation Algorithms", its scenario list; and CrowdNav_HEIGHT's circle
//! crossing among random rectangles), each a fixed layout of walls with a seeded crowd.
//!
//! Every scene is drawn from numpy's MT19937 seeded with the scene's seed, as CrowdNav draws its
//! own, so a seed means one scene. The robot's way is about 8 m (CrowdNav's (0, -4) -> (0, 4)
//! unless the layout turns), inside CrowdNav's 25 s time limit at 1 m/s. Each human is placed by
//! rejection, as CrowdNav places them: clear of every start and goal placed so far (the robot's
//! first) by both radii and `discomfort_dist`, and clear of the walls by its radius and
//! `discomfort_dist`. The layouts' sizes are their own; `circle_radius` and `square_width`
//! shape CrowdNav's two scenarios only.

use super::{AgentInit, MAX_PLACEMENT_TRIES, ScenarioKind, ScenarioSpec, clear_of, human_at, new_human};
use crate::rng::NumpyRandomState;
use crate::walls::{Polygon, Walls};

/// A rectangle as a counter-clockwise polygon (RVO2's solid obstacle).
pub fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// A wall segment.
fn wall(a: [f64; 2], b: [f64; 2]) -> Polygon {
    vec![a, b]
}

/// Where a human starts and heads (through `route`, a doorway or a corner), and its own v_pref
/// where the scenario sets one.
struct Draw {
    start: [f64; 2],
    goal: [f64; 2],
    route: Vec<[f64; 2]>,
    v_pref: Option<f64>,
}

/// How human `index` of a layout is drawn.
type HumanDraw = Box<dyn Fn(&mut NumpyRandomState, usize) -> Draw>;

/// A layout: its walls, the robot's start and goal, and how each human is drawn.
struct Layout {
    walls: Vec<Polygon>,
    robot: ([f64; 2], [f64; 2]),
    human: HumanDraw,
}

fn u(rng: &mut NumpyRandomState, lo: f64, hi: f64) -> f64 {
    rng.uniform(lo, hi)
}

/// A sign drawn fairly: -1 or 1.
fn side(rng: &mut NumpyRandomState) -> f64 {
    if rng.random_sample() > 0.5 { 1.0 } else { -1.0 }
}

fn walk(start: [f64; 2], goal: [f64; 2]) -> Draw {
    Draw { start, goal, route: Vec::new(), v_pref: None }
}

/// A walk through `via` (a doorway, a corner).
fn walk_via(start: [f64; 2], via: [f64; 2], goal: [f64; 2]) -> Draw {
    Draw { start, goal, route: vec![via], v_pref: None }
}

/// Two parallel walls at x = +-half_width from y = -length to length: a hallway along y.
fn hallway(half_width: f64, length: f64) -> Vec<Polygon> {
    vec![
        wall([-half_width, length], [-half_width, -length]),
        wall([half_width, -length], [half_width, length]),
    ]
}

const UP: ([f64; 2], [f64; 2]) = ([0.0, -4.0], [0.0, 4.0]);

fn layout(kind: ScenarioKind, rng: &mut NumpyRandomState) -> Layout {
    use ScenarioKind::*;
    match kind {
        // A group walking straight at the robot.
        FrontalApproach => Layout {
            walls: Vec::new(),
            robot: UP,
            human: Box::new(|r, _| {
                let (x, y) = (u(r, -1.5, 1.5), u(r, 2.5, 5.0));
                walk([x, y], [x + u(r, -0.5, 0.5), -y])
            }),
        },
        // Two 3 m corridors crossing: the robot goes north, people cross east or west.
        Intersection => Layout {
            walls: vec![
                rectangle(1.5, 1.5, 7.0, 7.0),
                rectangle(-7.0, 1.5, -1.5, 7.0),
                rectangle(-7.0, -7.0, -1.5, -1.5),
                rectangle(1.5, -7.0, 7.0, -1.5),
            ],
            robot: UP,
            human: Box::new(|r, _| {
                let s = side(r);
                walk([s * u(r, 3.5, 6.5), u(r, -1.0, 1.0)], [-s * u(r, 5.0, 6.5), u(r, -1.0, 1.0)])
            }),
        },
        // A 2 m corridor with a 2 m side corridor joining it from the east behind a corner:
        // people come out of it and turn towards the robot.
        BlindCorner => Layout {
            walls: vec![
                wall([-1.0, 8.0], [-1.0, -8.0]),
                wall([1.0, -8.0], [1.0, -1.0]),
                wall([1.0, -1.0], [9.0, -1.0]),
                wall([9.0, 1.0], [1.0, 1.0]),
                wall([1.0, 1.0], [1.0, 8.0]),
            ],
            robot: UP,
            human: Box::new(|r, _| {
                let corner = [u(r, -0.3, 0.3), u(r, -0.3, 0.3)];
                walk_via([u(r, 2.5, 8.5), u(r, -0.4, 0.4)], corner, [u(r, -0.5, 0.5), u(r, -7.5, -2.5)])
            }),
        },
        // A wall across the way with a 1.2 m doorway (one body through at a time), people
        // coming through it from the other side.
        NarrowDoorway => {
            let door = u(rng, -0.5, 0.5);
            Layout {
                walls: vec![wall([-7.0, 0.0], [door - 0.6, 0.0]), wall([door + 0.6, 0.0], [7.0, 0.0])],
                robot: UP,
                human: Box::new(move |r, _| {
                    let start = [u(r, -3.0, 3.0), u(r, 1.5, 4.5)];
                    walk_via(start, [door + u(r, -0.08, 0.08), 0.0], [u(r, -3.0, 3.0), u(r, -4.5, -1.5)])
                }),
            }
        }
        // A 6 x 5 m room with a 1.2 m door in its south wall: the robot goes in while people leave.
        EnteringRoom => Layout {
            walls: room(),
            robot: ([0.0, -3.0], [0.0, 3.0]),
            human: Box::new(|r, _| walk_via(in_room(r), door(r), outside_room(r))),
        },
        // The same room: the robot leaves while people go in.
        ExitingRoom => Layout {
            walls: room(),
            robot: ([0.0, 3.0], [0.0, -3.0]),
            human: Box::new(|r, _| walk_via(outside_room(r), door(r), in_room(r))),
        },
        // A stream of people crossing the robot's way from west to east.
        PerpendicularTraffic => Layout {
            walls: Vec::new(),
            robot: UP,
            human: Box::new(|r, _| {
                let y = u(r, -2.5, 2.5);
                walk([u(r, -6.5, -3.0), y], [u(r, 4.0, 6.5), y + u(r, -0.5, 0.5)])
            }),
        },
        // People milling about in a 2.5 m disc round the middle of the robot's way.
        RobotCrowding => Layout {
            walls: Vec::new(),
            robot: UP,
            human: Box::new(|r, _| walk(in_disc(r, 2.5), in_disc(r, 2.5))),
        },
        PedestrianObstruction | PedestrianOvertaking | RobotOvertaking | NarrowHallway | ParallelTraffic => {
            hallway_layout(kind)
        }
        CircleCrossing | SquareCrossing | CircleCrossingPillars => {
            unreachable!("{} is drawn by CrowdNav's generators", kind.name())
        }
    }
}

/// The layouts along a hallway, the robot walking up it.
fn hallway_layout(kind: ScenarioKind) -> Layout {
    use ScenarioKind::*;
    match kind {
        // Human 0 stands in the middle of a 3 m hallway; the rest walk either way along it.
        PedestrianObstruction => Layout {
            walls: hallway(1.5, 7.0),
            robot: UP,
            human: Box::new(|r, i| {
                if i == 0 {
                    let p = [u(r, -0.4, 0.4), u(r, -0.5, 0.5)];
                    return walk(p, p);
                }
                let s = side(r);
                walk([u(r, -1.0, 1.0), s * u(r, 2.5, 6.0)], [u(r, -1.0, 1.0), -s * u(r, 5.0, 6.5)])
            }),
        },
        // Faster people come from behind the robot and pass it, in a 3 m hallway.
        PedestrianOvertaking => Layout {
            walls: hallway(1.5, 9.0),
            robot: UP,
            human: Box::new(|r, _| Draw {
                start: [u(r, -1.0, 1.0), u(r, -8.5, -4.8)],
                goal: [u(r, -1.0, 1.0), u(r, 5.0, 8.5)],
                route: Vec::new(),
                v_pref: Some(u(r, 1.3, 1.6)),
            }),
        },
        // Slow people ahead, walking the robot's way, in a 4 m hallway.
        RobotOvertaking => Layout {
            walls: hallway(2.0, 9.0),
            robot: UP,
            human: Box::new(|r, _| Draw {
                start: [u(r, -1.5, 1.5), u(r, -2.5, 1.5)],
                goal: [u(r, -1.5, 1.5), u(r, 5.5, 8.5)],
                route: Vec::new(),
                v_pref: Some(u(r, 0.3, 0.5)),
            }),
        },
        // A 2 m hallway, people walking towards the robot.
        NarrowHallway => Layout {
            walls: hallway(1.0, 9.0),
            robot: UP,
            human: Box::new(|r, _| {
                walk([u(r, -0.5, 0.5), u(r, 2.0, 8.0)], [u(r, -0.5, 0.5), u(r, -8.5, -4.5)])
            }),
        },
        // A 5 m corridor with people walking along it both ways.
        ParallelTraffic => Layout {
            walls: hallway(2.5, 8.0),
            robot: UP,
            human: Box::new(|r, _| {
                let s = side(r);
                walk([u(r, -2.0, 2.0), s * u(r, 2.0, 6.5)], [u(r, -2.0, 2.0), -s * u(r, 6.0, 7.5)])
            }),
        },
        _ => unreachable!("{} is not a hallway", kind.name()),
    }
}

/// The room of [`ScenarioKind::EnteringRoom`]: x in [-3, 3], y in [0, 5], door at x in [-0.6, 0.6].
fn room() -> Vec<Polygon> {
    vec![
        wall([-3.0, 0.0], [-0.6, 0.0]),
        wall([0.6, 0.0], [3.0, 0.0]),
        wall([3.0, 0.0], [3.0, 5.0]),
        wall([3.0, 5.0], [-3.0, 5.0]),
        wall([-3.0, 5.0], [-3.0, 0.0]),
    ]
}

/// A point in the room's doorway.
fn door(r: &mut NumpyRandomState) -> [f64; 2] {
    [u(r, -0.08, 0.08), 0.0]
}

fn in_room(r: &mut NumpyRandomState) -> [f64; 2] {
    [u(r, -2.3, 2.3), u(r, 1.2, 4.3)]
}

fn outside_room(r: &mut NumpyRandomState) -> [f64; 2] {
    [u(r, -3.5, 3.5), u(r, -4.5, -1.5)]
}

fn in_disc(r: &mut NumpyRandomState, radius: f64) -> [f64; 2] {
    let angle = r.random_sample() * std::f64::consts::TAU;
    let d = radius * r.random_sample().sqrt();
    [d * angle.cos(), d * angle.sin()]
}

/// The robot of a layout.
fn robot_at(spec: &ScenarioSpec, (start, goal): ([f64; 2], [f64; 2])) -> AgentInit {
    let theta = (goal[1] - start[1]).atan2(goal[0] - start[0]);
    AgentInit {
        position: start,
        goal,
        velocity: [0.0, 0.0],
        radius: spec.robot_radius,
        v_pref: spec.robot_v_pref,
        theta,
        route: Vec::new(),
    }
}

/// Whether `p` keeps `radius` + `gap` from every wall.
pub(super) fn clear_of_walls(walls: &Walls, p: [f64; 2], radius: f64, gap: f64) -> bool {
    walls.is_empty() || walls.clearance(p.into()) >= radius + gap
}

/// One walled scenario's scene (`kind` one of Francis et al.'s).
pub(super) fn generate_walled(
    spec: &ScenarioSpec,
    rng: &mut NumpyRandomState,
    kind: ScenarioKind,
) -> Result<(AgentInit, Vec<AgentInit>, Vec<Polygon>), usize> {
    let layout = layout(kind, rng);
    let robot = robot_at(spec, layout.robot);
    let walls = Walls::new(&layout.walls);
    let mut humans: Vec<AgentInit> = Vec::with_capacity(spec.humans);
    for index in 0..spec.humans {
        let (radius, v_pref) = new_human(spec, rng);
        let placed = (0..MAX_PLACEMENT_TRIES).find_map(|_| {
            let draw = (layout.human)(rng, index);
            let ok = clear_of(spec, draw.start, radius, &robot, &humans, |a| a.position)
                && clear_of(spec, draw.goal, radius, &robot, &humans, |a| a.goal)
                && clear_of_walls(&walls, draw.start, radius, spec.discomfort_dist)
                && clear_of_walls(&walls, draw.goal, radius, spec.discomfort_dist);
            ok.then(|| AgentInit {
                route: draw.route,
                ..human_at(draw.start, draw.goal, radius, draw.v_pref.unwrap_or(v_pref))
            })
        });
        humans.push(placed.ok_or(index)?);
    }
    Ok((robot, humans, layout.walls))
}

/// CrowdNav_HEIGHT's obstacles: `PILLARS` rectangles of sides 0.4..1.2 m, centres in a 6 m square
/// round the origin, each clear of the robot's start and goal and of the others by 0.5 m.
pub const PILLARS: usize = 4;

/// The pillars of a circle crossing among pillars (drawn after the robot, before the humans).
pub(super) fn pillars(rng: &mut NumpyRandomState, robot: &AgentInit) -> Vec<Polygon> {
    let mut placed: Vec<Polygon> = Vec::new();
    for _ in 0..PILLARS {
        let pillar = (0..MAX_PLACEMENT_TRIES).find_map(|_| {
            let (cx, cy) = (u(rng, -3.0, 3.0), u(rng, -3.0, 3.0));
            let (w, h) = (u(rng, 0.4, 1.2), u(rng, 0.4, 1.2));
            let pillar = rectangle(cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0);
            let one = Walls::new(std::slice::from_ref(&pillar));
            let others = Walls::new(&placed);
            let gap = robot.radius + 0.5;
            let apart = others.is_empty()
                || (one.edges().all(|(a, b)| others.clearance_along(a, b) >= 0.5)
                    && others.edges().all(|(a, _)| !one.inside(a)));
            (apart
                && clear_of_walls(&one, robot.position, gap, 0.0)
                && clear_of_walls(&one, robot.goal, gap, 0.0))
            .then_some(pillar)
        });
        // A 6 m square holds four small pillars easily; should one not fit, the scene has fewer.
        placed.extend(pillar);
    }
    placed
}
