//! Scenario generators: CrowdNav's two exactly as its `CrowdSim.reset` draws them, and the walled
//! scenarios of the social-navigation benchmarks ([`walled`]).
//!
//! `numpy.random.seed(offset + case)`, then per human (in order): circle_crossing or
//! square_crossing with rejection against every agent placed so far (the robot first). No bevy.

pub mod seeds;
pub mod walled;

use serde::{Deserialize, Serialize};

use crate::rng::NumpyRandomState;
use crate::walls::Walls;
pub use seeds::{SeedError, SeedSpec};

/// How the crowd is laid out, and the walls it moves among.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// Humans on a circle of `circle_radius`, each heading to the antipode.
    #[serde(alias = "circle")]
    CircleCrossing,
    /// Humans start on one side of a square of `square_width` and cross to the other.
    #[serde(alias = "square")]
    SquareCrossing,
    /// Francis et al.'s: a group walks straight at the robot (open floor).
    FrontalApproach,
    /// Someone stands in the middle of a 3 m hallway, others walk along it.
    #[serde(alias = "obstruction")]
    PedestrianObstruction,
    /// Faster people overtake the robot in a 3 m hallway.
    PedestrianOvertaking,
    /// The robot overtakes slow people in a 4 m hallway.
    RobotOvertaking,
    /// Two 3 m corridors cross; people cross the robot's way.
    Intersection,
    /// A 2 m corridor turns round a solid corner; people come round it.
    BlindCorner,
    /// A 2 m hallway, people walking towards the robot.
    #[serde(alias = "hallway")]
    NarrowHallway,
    /// A wall with a 1.2 m doorway, people coming through from the other side.
    #[serde(alias = "doorway")]
    NarrowDoorway,
    /// The robot enters a room through its door while people leave.
    EnteringRoom,
    /// The robot leaves a room while people go in.
    ExitingRoom,
    /// People walk along a 5 m corridor both ways.
    ParallelTraffic,
    /// A stream of people crosses the robot's way (open floor).
    PerpendicularTraffic,
    /// People mill about round the middle of the robot's way (open floor).
    RobotCrowding,
    /// CrowdNav_HEIGHT's: circle crossing among random rectangular pillars.
    #[serde(alias = "pillars")]
    CircleCrossingPillars,
}

impl ScenarioKind {
    /// Every scenario, CrowdNav's two first.
    pub const ALL: [ScenarioKind; 16] = [
        Self::CircleCrossing,
        Self::SquareCrossing,
        Self::FrontalApproach,
        Self::PedestrianObstruction,
        Self::PedestrianOvertaking,
        Self::RobotOvertaking,
        Self::Intersection,
        Self::BlindCorner,
        Self::NarrowHallway,
        Self::NarrowDoorway,
        Self::EnteringRoom,
        Self::ExitingRoom,
        Self::ParallelTraffic,
        Self::PerpendicularTraffic,
        Self::RobotCrowding,
        Self::CircleCrossingPillars,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::CircleCrossing => "circle_crossing",
            Self::SquareCrossing => "square_crossing",
            Self::FrontalApproach => "frontal_approach",
            Self::PedestrianObstruction => "pedestrian_obstruction",
            Self::PedestrianOvertaking => "pedestrian_overtaking",
            Self::RobotOvertaking => "robot_overtaking",
            Self::Intersection => "intersection",
            Self::BlindCorner => "blind_corner",
            Self::NarrowHallway => "narrow_hallway",
            Self::NarrowDoorway => "narrow_doorway",
            Self::EnteringRoom => "entering_room",
            Self::ExitingRoom => "exiting_room",
            Self::ParallelTraffic => "parallel_traffic",
            Self::PerpendicularTraffic => "perpendicular_traffic",
            Self::RobotCrowding => "robot_crowding",
            Self::CircleCrossingPillars => "circle_crossing_pillars",
        }
    }

    /// Its short name, as `--scenario`, links and the Python package write it: `circle`,
    /// `square`, `doorway`, `hallway`, `obstruction`, `pillars`, else its name.
    pub fn short_name(self) -> &'static str {
        match self {
            Self::CircleCrossing => "circle",
            Self::SquareCrossing => "square",
            Self::PedestrianObstruction => "obstruction",
            Self::NarrowHallway => "hallway",
            Self::NarrowDoorway => "doorway",
            Self::CircleCrossingPillars => "pillars",
            other => other.name(),
        }
    }

    /// The scenario a short or full name spells.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| name == k.short_name() || name == k.name())
    }

    /// The short names, for an error's list of what is allowed.
    pub fn allowed() -> String {
        Self::ALL.iter().map(|k| k.short_name()).collect::<Vec<_>>().join(", ")
    }

    /// Whether its scenes have walls.
    pub fn has_walls(self) -> bool {
        !matches!(
            self,
            Self::CircleCrossing
                | Self::SquareCrossing
                | Self::FrontalApproach
                | Self::PerpendicularTraffic
                | Self::RobotCrowding
        )
    }
}

/// An agent's initial state (CrowdNav's `agent.set(px, py, gx, gy, vx, vy, theta)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentInit {
    pub position: [f64; 2],
    pub goal: [f64; 2],
    pub velocity: [f64; 2],
    pub radius: f64,
    pub v_pref: f64,
    pub theta: f64,
    /// Points a human walks through on its way to `goal`, in order (a doorway, a corner); none
    /// for the robot, whose policy finds its own way.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub route: Vec<[f64; 2]>,
}

/// One episode's initial layout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The numpy seed it was drawn with (0 for hand-made scenes); also seeds the estimator's noise.
    #[serde(default)]
    pub seed: u32,
    pub robot: AgentInit,
    pub humans: Vec<AgentInit>,
    /// The walls: RVO2's polygons (counter-clockwise; two points = a wall segment). None on the
    /// open floor.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<crate::walls::Polygon>,
}

/// What the generator needs to know.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenarioSpec {
    pub kind: ScenarioKind,
    pub humans: usize,
    pub circle_radius: f64,
    pub square_width: f64,
    /// The extra gap kept between agents' starts (and goals) when placing them.
    pub discomfort_dist: f64,
    pub randomize_attributes: bool,
    pub human_radius: f64,
    pub human_v_pref: f64,
    pub robot_radius: f64,
    pub robot_v_pref: f64,
}

/// Share of the circle's circumference a crowd may take: 20 humans on CrowdNav's 4 m circle take
/// 0.64 and are usually placed; denser crowds mostly fail, each failure costing 10,000 tries per
/// human.
pub const MAX_CIRCLE_PACKING: f64 = 0.65;

impl ScenarioSpec {
    /// The radius a circle needs for this crowd (at most [`MAX_CIRCLE_PACKING`] of it taken).
    pub fn circle_radius_needed(&self) -> f64 {
        let spacing = 2.0 * self.human_radius + self.discomfort_dist;
        self.humans as f64 * spacing / (std::f64::consts::TAU * MAX_CIRCLE_PACKING)
    }

    /// The most humans this circle holds by that rule.
    pub fn max_circle_crowd(&self) -> usize {
        let spacing = 2.0 * self.human_radius + self.discomfort_dist;
        (self.circle_radius * std::f64::consts::TAU * MAX_CIRCLE_PACKING / spacing).floor() as usize
    }
}

/// Tries per human before the generator gives up (CrowdNav would loop forever).
pub const MAX_PLACEMENT_TRIES: usize = 10_000;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScenarioError {
    #[error(
        "scenario.humans = {humans}: human {index} could not be placed in {kind} after {tries} tries \
         (seed {seed}{case}: agents must start and end {gap} m apart beyond their radii); lower \
         scenario.humans or enlarge the scene (scenario.circle_radius = {circle_radius}, \
         scenario.square_width = {square_width})",
        case = case.map(|c| format!(", case {c}")).unwrap_or_default()
    )]
    CannotPlace {
        humans: usize,
        seed: u32,
        case: Option<usize>,
        index: usize,
        kind: &'static str,
        tries: usize,
        gap: f64,
        circle_radius: f64,
        square_width: f64,
    },
}

impl ScenarioError {
    /// The same error, naming the case it happened in.
    pub fn in_case(mut self, at: usize) -> Self {
        let Self::CannotPlace { case, .. } = &mut self;
        *case = Some(at);
        self
    }
}

fn norm(x: f64, y: f64) -> f64 {
    // numpy.linalg.norm of a 2-vector.
    (x * x + y * y).sqrt()
}

/// Generates the scene CrowdNav's `reset` makes after `numpy.random.seed(seed)`.
pub fn generate(spec: &ScenarioSpec, seed: u32) -> Result<Scene, ScenarioError> {
    let mut rng = NumpyRandomState::new(seed);
    let r = spec.circle_radius;
    let robot = AgentInit {
        position: [0.0, -r],
        goal: [0.0, r],
        velocity: [0.0, 0.0],
        radius: spec.robot_radius,
        v_pref: spec.robot_v_pref,
        theta: std::f64::consts::FRAC_PI_2,
        route: Vec::new(),
    };
    let cannot_place = |index: usize| ScenarioError::CannotPlace {
        humans: spec.humans,
        seed,
        case: None,
        index,
        kind: spec.kind.name(),
        tries: MAX_PLACEMENT_TRIES,
        gap: spec.discomfort_dist,
        circle_radius: spec.circle_radius,
        square_width: spec.square_width,
    };
    let (obstacles, walls) = match spec.kind {
        ScenarioKind::CircleCrossing | ScenarioKind::SquareCrossing => (Vec::new(), Walls::default()),
        ScenarioKind::CircleCrossingPillars => {
            let pillars = walled::pillars(&mut rng, &robot);
            let walls = Walls::new(&pillars);
            (pillars, walls)
        }
        kind => {
            let (robot, humans, obstacles) =
                walled::generate_walled(spec, &mut rng, kind).map_err(cannot_place)?;
            return Ok(Scene { seed, robot, humans, obstacles });
        }
    };
    let mut humans: Vec<AgentInit> = Vec::with_capacity(spec.humans);
    for index in 0..spec.humans {
        let human = match spec.kind {
            ScenarioKind::SquareCrossing => square_crossing_human(spec, &mut rng, &robot, &humans),
            _ => circle_crossing_human(spec, &mut rng, &robot, &humans, &walls),
        };
        humans.push(human.ok_or_else(|| cannot_place(index))?);
    }
    Ok(Scene { seed, robot, humans, obstacles })
}

/// Whether `point` keeps radius + r_agent + discomfort_dist from the chosen point (`at`: start or
/// goal) of every agent placed so far, the robot first (CrowdNav's rejection test).
pub(crate) fn clear_of(
    spec: &ScenarioSpec,
    point: [f64; 2],
    radius: f64,
    robot: &AgentInit,
    humans: &[AgentInit],
    at: fn(&AgentInit) -> [f64; 2],
) -> bool {
    std::iter::once(robot).chain(humans).all(|agent| {
        let p = at(agent);
        norm(point[0] - p[0], point[1] - p[1]) >= radius + agent.radius + spec.discomfort_dist
    })
}

/// CrowdNav's `sample_random_attributes` ranges: v_pref (m/s) and radius (m).
pub const RANDOM_V_PREF: [f64; 2] = [0.5, 1.5];
pub const RANDOM_RADIUS: [f64; 2] = [0.3, 0.5];

/// `Human(...)` then `sample_random_attributes()` when asked.
pub(crate) fn new_human(spec: &ScenarioSpec, rng: &mut NumpyRandomState) -> (f64, f64) {
    if spec.randomize_attributes {
        let v_pref = rng.uniform(RANDOM_V_PREF[0], RANDOM_V_PREF[1]);
        let radius = rng.uniform(RANDOM_RADIUS[0], RANDOM_RADIUS[1]);
        (radius, v_pref)
    } else {
        (spec.human_radius, spec.human_v_pref)
    }
}

pub(crate) fn human_at(position: [f64; 2], goal: [f64; 2], radius: f64, v_pref: f64) -> AgentInit {
    AgentInit { position, goal, velocity: [0.0, 0.0], radius, v_pref, theta: 0.0, route: Vec::new() }
}

/// CrowdNav's `generate_circle_crossing_human`.
fn circle_crossing_human(
    spec: &ScenarioSpec,
    rng: &mut NumpyRandomState,
    robot: &AgentInit,
    humans: &[AgentInit],
    walls: &Walls,
) -> Option<AgentInit> {
    let (radius, v_pref) = new_human(spec, rng);
    for _ in 0..MAX_PLACEMENT_TRIES {
        let angle = rng.random_sample() * std::f64::consts::PI * 2.0;
        // Noise so that the robot meets every kind of crossing.
        let px_noise = (rng.random_sample() - 0.5) * v_pref;
        let py_noise = (rng.random_sample() - 0.5) * v_pref;
        let px = spec.circle_radius * angle.cos() + px_noise;
        let py = spec.circle_radius * angle.sin() + py_noise;
        // Away from every agent's start and goal (the robot's too).
        let collide = !clear_of(spec, [px, py], radius, robot, humans, |a| a.position)
            || !clear_of(spec, [px, py], radius, robot, humans, |a| a.goal)
            || !walled::clear_of_walls(walls, [px, py], radius, spec.discomfort_dist)
            || !walled::clear_of_walls(walls, [-px, -py], radius, spec.discomfort_dist);
        if !collide {
            return Some(human_at([px, py], [-px, -py], radius, v_pref));
        }
    }
    None
}

/// CrowdNav's `generate_square_crossing_human`.
fn square_crossing_human(
    spec: &ScenarioSpec,
    rng: &mut NumpyRandomState,
    robot: &AgentInit,
    humans: &[AgentInit],
) -> Option<AgentInit> {
    let (radius, v_pref) = new_human(spec, rng);
    let sign = if rng.random_sample() > 0.5 { -1.0 } else { 1.0 };
    let width = spec.square_width;
    let start = (0..MAX_PLACEMENT_TRIES).find_map(|_| {
        let px = rng.random_sample() * width * 0.5 * sign;
        let py = (rng.random_sample() - 0.5) * width;
        clear_of(spec, [px, py], radius, robot, humans, |a| a.position).then_some([px, py])
    })?;
    let goal = (0..MAX_PLACEMENT_TRIES).find_map(|_| {
        let gx = rng.random_sample() * width * 0.5 * -sign;
        let gy = (rng.random_sample() - 0.5) * width;
        clear_of(spec, [gx, gy], radius, robot, humans, |a| a.goal).then_some([gx, gy])
    })?;
    Some(human_at(start, goal, radius, v_pref))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: ScenarioKind, humans: usize, randomize: bool) -> ScenarioSpec {
        ScenarioSpec {
            kind,
            humans,
            circle_radius: 4.0,
            square_width: 10.0,
            discomfort_dist: 0.2,
            randomize_attributes: randomize,
            human_radius: 0.3,
            human_v_pref: 1.0,
            robot_radius: 0.3,
            robot_v_pref: 1.0,
        }
    }

    #[test]
    fn randomized_attributes_stay_in_crowdnavs_ranges_and_are_seeded() {
        for kind in [ScenarioKind::CircleCrossing, ScenarioKind::SquareCrossing] {
            let a = generate(&spec(kind, 10, true), 1234).unwrap();
            assert_eq!(a, generate(&spec(kind, 10, true), 1234).unwrap(), "same seed, same scene");
            assert!(
                a.humans.iter().all(|h| (0.5..1.5).contains(&h.v_pref) && (0.3..0.5).contains(&h.radius))
            );
            assert!(a.humans.windows(2).any(|w| w[0].radius != w[1].radius));
        }
    }

    #[test]
    fn placed_agents_keep_their_distance() {
        for kind in [ScenarioKind::CircleCrossing, ScenarioKind::SquareCrossing] {
            let scene = generate(&spec(kind, 10, false), 7).unwrap();
            let agents: Vec<&AgentInit> = std::iter::once(&scene.robot).chain(&scene.humans).collect();
            for (i, a) in agents.iter().enumerate() {
                for b in &agents[i + 1..] {
                    let d = norm(a.position[0] - b.position[0], a.position[1] - b.position[1]);
                    assert!(d >= a.radius + b.radius + 0.2, "{kind:?}: starts {d} apart");
                }
            }
        }
    }

    #[test]
    fn zero_humans_is_a_robot_alone() {
        let scene = generate(&spec(ScenarioKind::CircleCrossing, 0, false), 1000).unwrap();
        assert!(scene.humans.is_empty());
        assert_eq!((scene.robot.position, scene.robot.goal), ([0.0, -4.0], [0.0, 4.0]));
    }
}
