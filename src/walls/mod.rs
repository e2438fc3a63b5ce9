//! Walls: a scene's static obstacles and every question asked of them. Polygons are RVO2's input
//! (vertex lists, counter-clockwise = solid; two points = a wall segment); the humans' ORCA avoids
//! them through [`crate::orca::Obstacles`], and every contact, sweep, ray and point query goes
//! through parry2d's shapes here, so the world, the judge, the robots' rays, the exact references
//! and the editor all see the same walls. Plain Rust (no bevy).

pub mod check;
pub mod reach;
pub mod route;

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, PointQuery, Ray, RayCast, ShapeCastOptions};
use parry2d_f64::shape::{Ball, Cuboid, Segment};

use crate::orca::{Obstacles, Vector2};

pub use check::{MAX_POLYGONS, MAX_VERTICES, WallError, check_polygons};

/// A polygon as scene files write it: its vertices in order.
pub type Polygon = Vec<[f64; 2]>;

/// A polygon's edges in order: a closed polygon's (three or more vertices) last one back to its
/// first, a segment's one. Every view and check walks a polygon through this.
pub fn polygon_edges(polygon: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    let n = polygon.len();
    let count = if n >= 3 { n } else { n.saturating_sub(1) };
    (0..count).map(move |i| (polygon[i], polygon[(i + 1) % n]))
}

/// The gap (m) a body blocked by a wall keeps from it, so that it can slide along it next step
/// (a body at distance 0 is "touching" whichever way it moves).
const CONTACT_GAP: f64 = 1e-6;

/// A scene's walls, with their parry2d edges and RVO2's obstacle tree built once.
#[derive(Clone, Debug, Default)]
pub struct Walls {
    polygons: Vec<Polygon>,
    edges: Vec<Segment>,
    /// The closed polygons (three or more vertices), for inside tests.
    solids: Vec<Vec<Vector>>,
    orca: Obstacles,
}

impl PartialEq for Walls {
    fn eq(&self, other: &Self) -> bool {
        self.polygons == other.polygons
    }
}

impl Walls {
    /// The walls of `polygons`, which [`check_polygons`] has passed.
    pub fn new(polygons: &[Polygon]) -> Self {
        let point = |p: &[f64; 2]| Vector::new(p[0], p[1]);
        let mut edges = Vec::new();
        let mut solids = Vec::new();
        for polygon in polygons {
            edges.extend(polygon_edges(polygon).map(|(a, b)| Segment::new(point(&a), point(&b))));
            if polygon.len() >= 3 {
                solids.push(polygon.iter().map(point).collect());
            }
        }
        let orca_polygons: Vec<Vec<Vector2>> = polygons
            .iter()
            .map(|polygon| polygon.iter().map(|p| Vector2::from_f64(p[0], p[1])).collect())
            .collect();
        Self { polygons: polygons.to_vec(), edges, solids, orca: Obstacles::new(&orca_polygons) }
    }

    /// No walls: the open floor.
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty()
    }

    pub fn polygons(&self) -> &[Polygon] {
        &self.polygons
    }

    /// Every wall edge as its two end points (a closed polygon's last edge back to its first).
    pub fn edges(&self) -> impl Iterator<Item = (Vector, Vector)> + '_ {
        self.edges.iter().map(|s| (s.a, s.b))
    }

    /// RVO2's obstacle tree of these walls (what ORCA avoids).
    pub fn orca(&self) -> &Obstacles {
        &self.orca
    }

    /// Whether `p` lies inside a closed polygon.
    pub fn inside(&self, p: Vector) -> bool {
        self.solids.iter().any(|poly| parry2d_f64::utils::point_in_poly2d(p, poly))
    }

    /// The distance from `p` to the nearest wall (infinite with none; negative inside a solid).
    pub fn clearance(&self, p: Vector) -> f64 {
        let d = self.edges.iter().map(|s| s.distance_to_local_point(p, true)).fold(f64::INFINITY, f64::min);
        if self.inside(p) { -d } else { d }
    }

    /// Whether a body of `radius` at `p` touches or overlaps a wall.
    pub fn touches(&self, p: Vector, radius: f64) -> bool {
        !self.is_empty() && self.clearance(p) < radius
    }

    /// The least distance between the segment `a`-`b` (a body's centre over a step) and a wall:
    /// the judge's test of a robot against the walls (0 if either end is inside a solid).
    pub fn clearance_along(&self, a: Vector, b: Vector) -> f64 {
        if self.inside(a) || self.inside(b) {
            return 0.0;
        }
        let path = Segment::new(a, b);
        self.edges
            .iter()
            .map(|edge| query::distance(&Pose::IDENTITY, &path, &Pose::IDENTITY, edge).unwrap_or(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// The share of `motion` (in [0, 1]) a body of `radius` starting at `from` covers before it
    /// touches a wall: 1 where the way is clear. A body already touching a wall may move away.
    pub fn sweep(&self, from: Vector, motion: Vector, radius: f64) -> f64 {
        if motion == Vector::ZERO {
            return 1.0;
        }
        let ball = Ball::new(radius);
        let at = Pose::from_translation(from);
        let options = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: 0.0,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        self.edges
            .iter()
            .filter_map(|edge| {
                query::cast_shapes(&at, motion, &ball, &Pose::IDENTITY, Vector::ZERO, edge, options)
                    .ok()
                    .flatten()
                    .map(|hit| hit.time_of_impact)
            })
            .fold(1.0, f64::min)
    }

    /// Where a body of `radius` at `from` taking `velocity` for `dt` ends: the whole step where
    /// the way is clear (computed as the open floor computes it, bit for bit), else stopped
    /// [`CONTACT_GAP`] short of the wall it meets. No body passes through a wall.
    pub fn moved(&self, from: Vector, velocity: Vector, radius: f64, dt: f64) -> Vector {
        let free = Vector::new(from.x + velocity.x * dt, from.y + velocity.y * dt);
        if self.is_empty() {
            return free;
        }
        let motion = velocity * dt;
        let t = self.sweep(from, motion, radius);
        if t >= 1.0 {
            return free;
        }
        let length = motion.length();
        let t = (t - CONTACT_GAP / length).max(0.0);
        from + motion * t
    }

    /// The distance along `direction` (a unit vector) from `origin` to the first wall, at most
    /// `range`.
    pub fn ray(&self, origin: Vector, direction: Vector, range: f64) -> f64 {
        let ray = Ray::new(origin, direction);
        self.edges.iter().filter_map(|edge| edge.cast_local_ray(&ray, range, true)).fold(range, f64::min)
    }

    /// Whether a wall lies in the square of half-side `half` centred on `centre` and turned by
    /// `angle` (radians): an edge crossing it, or the square inside a solid (parry2d's
    /// intersection test of a cuboid against each edge). An occupancy map's static channel.
    pub fn in_square(&self, centre: Vector, half: f64, angle: f64) -> bool {
        if self.is_empty() {
            return false;
        }
        let square = Cuboid::new(Vector::splat(half));
        let at = Pose::new(centre, angle);
        self.inside(centre)
            || self
                .edges
                .iter()
                .any(|edge| query::intersection_test(&at, &square, &Pose::IDENTITY, edge).unwrap_or(false))
    }

    /// `count` rays from `origin`, the first along `heading` (radians) and the rest evenly round
    /// counter-clockwise, each the distance to the first wall, at most `range`.
    pub fn rays(&self, origin: Vector, heading: f64, count: usize, range: f64, out: &mut Vec<f64>) {
        out.clear();
        for i in 0..count {
            let angle = heading + std::f64::consts::TAU * i as f64 / count as f64;
            let direction = Vector::new(libm::cos(angle), libm::sin(angle));
            out.push(if self.is_empty() { range } else { self.ray(origin, direction, range) });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 m square pillar centred on the origin, counter-clockwise.
    fn pillar() -> Walls {
        Walls::new(&[vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]])
    }

    #[test]
    fn distances_and_inside_tests_see_the_polygon() {
        let walls = pillar();
        assert!((walls.clearance(Vector::new(3.0, 0.0)) - 2.0).abs() < 1e-12);
        assert!(walls.inside(Vector::new(0.2, 0.3)));
        assert!(walls.clearance(Vector::new(0.5, 0.0)) < 0.0, "inside a solid is negative");
        assert!(walls.touches(Vector::new(1.2, 0.0), 0.3));
        assert!(!walls.touches(Vector::new(1.4, 0.0), 0.3));
        assert_eq!(Walls::default().clearance(Vector::ZERO), f64::INFINITY);
    }

    #[test]
    fn a_body_stops_at_the_wall_and_may_slide_along_it() {
        let walls = pillar();
        // Heading at the pillar from 3 m at 1 m/s for 4 s: it stops 0.3 m from the face.
        let end = walls.moved(Vector::new(3.0, 0.0), Vector::new(-1.0, 0.0), 0.3, 4.0);
        assert!((end.x - 1.3).abs() < 1e-5 && end.y.abs() < 1e-12, "{end:?}");
        // Then sliding along the face is free, and moving away is too.
        let slid = walls.moved(end, Vector::new(0.0, 1.0), 0.3, 0.25);
        assert!((slid.y - 0.25).abs() < 1e-12, "{slid:?}");
        assert_eq!(walls.sweep(end, Vector::new(1.0, 0.0), 0.3), 1.0);
        // A clear step is the open floor's arithmetic, bit for bit.
        let (p, v, dt) = (Vector::new(3.0, 2.0), Vector::new(0.3, 0.7), 0.25);
        assert_eq!(walls.moved(p, v, 0.3, dt), Vector::new(p.x + v.x * dt, p.y + v.y * dt));
    }

    #[test]
    fn a_two_point_wall_blocks_from_both_sides() {
        let wall = Walls::new(&[vec![[0.0, -2.0], [0.0, 2.0]]]);
        for x in [-1.0, 1.0] {
            let end = wall.moved(Vector::new(x, 0.0), Vector::new(-x, 0.0), 0.25, 2.0);
            assert!((end.x.abs() - 0.25).abs() < 1e-5 && end.x * x > 0.0, "from {x}: {end:?}");
        }
        assert!(wall.clearance_along(Vector::new(-1.0, 0.0), Vector::new(1.0, 0.0)) == 0.0);
        assert!((wall.clearance_along(Vector::new(-1.0, 3.0), Vector::new(1.0, 3.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rays_measure_the_distance_to_the_first_wall() {
        let walls = pillar();
        let mut out = Vec::new();
        walls.rays(Vector::new(3.0, 0.0), std::f64::consts::PI, 4, 4.0, &mut out);
        assert!((out[0] - 2.0).abs() < 1e-12, "towards the pillar: {out:?}");
        assert_eq!(&out[1..], &[4.0, 4.0, 4.0], "the other three see nothing within range");
        Walls::default().rays(Vector::ZERO, 0.0, 16, 4.0, &mut out);
        assert_eq!(out, vec![4.0; 16]);
    }
}
