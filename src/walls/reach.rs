//! Whether a body can get from its start to its goal past the walls. A straight way that keeps
//! clear is the quick answer; otherwise a grid over the scene, each square free where a body of
//! the radius fits at its centre (within half a square, so a doorway exactly as wide as the body
//! still counts as open) and blocked wherever a wall passes through it (so no step can jump a thin
//! wall), its free squares labelled by connected part once: every leg is then a lookup.
//!
//! The work is bounded for any checked scene: at most [`MAX_CELLS`] squares (coarser squares on a
//! larger scene), and each square's test looks only at the walls near it (edges bucketed by place).

use std::collections::VecDeque;

use parry2d_f64::math::Vector;
use parry2d_f64::query::PointQuery;

use super::Walls;

/// The finest square (m).
pub const CELL: f64 = 0.1;
/// At most this many squares: a scene 100 m across is searched in 0.1 m squares, one 200 m
/// across in 0.2 m ones.
pub const MAX_CELLS: usize = 1_000_000;
/// How far (m) past the points and the walls the search may go round them.
const MARGIN: f64 = 2.0;

/// The connected free parts of a scene's grid for one body radius.
pub struct ReachMap {
    grid: Grid,
    /// Per square: 0 blocked, else its part's number.
    part: Vec<u32>,
}

impl ReachMap {
    /// Whether `a` and `b` lie in one free part (points off the grid or in a blocked square, which
    /// the scene checks refuse before asking, connect to nothing).
    pub fn connects(&self, a: Vector, b: Vector) -> bool {
        match (self.grid.square(a), self.grid.square(b)) {
            (Some(i), Some(j)) => self.part[i] != 0 && self.part[i] == self.part[j],
            _ => false,
        }
    }
}

impl Walls {
    /// Whether a body of `radius` can walk from `start` to `goal` without touching a wall.
    pub fn reachable(&self, start: Vector, goal: Vector, radius: f64) -> bool {
        self.is_empty()
            || self.clearance_along(start, goal) >= radius
            || self.reach_map(&[start, goal], radius).connects(start, goal)
    }

    /// The grid's free parts for a body of `radius`, over the walls and `points` with a margin.
    pub fn reach_map(&self, points: &[Vector], radius: f64) -> ReachMap {
        let grid = self.grid(points, radius, 0.0);
        let (w, h, blocked) = (grid.w, grid.h, &grid.blocked);
        let mut part = vec![0u32; w * h];
        let mut next = 0u32;
        let mut queue = VecDeque::new();
        for start in 0..w * h {
            if blocked[start] || part[start] != 0 {
                continue;
            }
            next += 1;
            part[start] = next;
            queue.push_back(start);
            while let Some(i) = queue.pop_front() {
                for j in neighbours(i, w, h).into_iter().flatten() {
                    if !blocked[j] && part[j] == 0 {
                        part[j] = next;
                        queue.push_back(j);
                    }
                }
            }
        }
        ReachMap { grid, part }
    }

    /// The squares over the walls and `points` (with a margin), each blocked where a body of
    /// `radius` does not fit at its centre; with `near > 0`, each free square's distance to the
    /// nearest wall too, up to `near`.
    pub(super) fn grid(&self, points: &[Vector], radius: f64, near: f64) -> Grid {
        let (mut lo, mut hi) = (Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY));
        for p in points.iter().copied().chain(self.edges().flat_map(|(a, b)| [a, b])) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        lo -= Vector::splat(MARGIN + radius);
        hi += Vector::splat(MARGIN + radius);
        let area = (hi.x - lo.x) * (hi.y - lo.y);
        let cell = CELL.max((area / MAX_CELLS as f64).sqrt() * 1.001);
        let (w, h) = (((hi.x - lo.x) / cell).ceil() as usize + 1, ((hi.y - lo.y) / cell).ceil() as usize + 1);
        // A square is blocked where a wall comes nearer its centre than the body fits, or passes
        // through it at all (within half its diagonal).
        let reach = (radius - 0.5 * cell).max(0.71 * cell);
        let buckets = Buckets::new(self, lo, hi, reach.max(near));
        let mut blocked = vec![false; w * h];
        let mut clearance = vec![near as f32; if near > 0.0 { w * h } else { 0 }];
        for y in 0..h {
            for x in 0..w {
                let (i, centre) =
                    (y * w + x, lo + Vector::new((x as f64 + 0.5) * cell, (y as f64 + 0.5) * cell));
                blocked[i] = buckets.blocks(self, centre, reach);
                if near > 0.0 && !blocked[i] {
                    clearance[i] = buckets.distance(self, centre, near) as f32;
                }
            }
        }
        Grid { lo, cell, w, h, blocked, clearance }
    }
}

/// Squares over a scene, `w` x `h` of side `cell` from `lo`, each free or blocked for one radius.
pub(super) struct Grid {
    pub lo: Vector,
    pub cell: f64,
    pub w: usize,
    pub h: usize,
    pub blocked: Vec<bool>,
    /// Each free square's distance to the nearest wall, up to the grid's `near` (empty where it
    /// was not asked for).
    pub clearance: Vec<f32>,
}

impl Grid {
    /// The square `p` lies in, if on the grid.
    pub fn square(&self, p: Vector) -> Option<usize> {
        let c = ((p - self.lo) / self.cell).floor();
        let inside = c.x >= 0.0 && c.y >= 0.0 && (c.x as usize) < self.w && (c.y as usize) < self.h;
        inside.then(|| c.y as usize * self.w + c.x as usize)
    }

    /// Square `i`'s centre.
    pub fn centre(&self, i: usize) -> Vector {
        self.lo + Vector::new((i % self.w) as f64 + 0.5, (i / self.w) as f64 + 0.5) * self.cell
    }
}

/// Square `i`'s four side neighbours on a `w` x `h` grid.
pub(super) fn neighbours(i: usize, w: usize, h: usize) -> [Option<usize>; 4] {
    let (x, y) = (i % w, i / w);
    [(x > 0).then(|| i - 1), (x + 1 < w).then(|| i + 1), (y > 0).then(|| i - w), (y + 1 < h).then(|| i + w)]
}

/// The walls' edges and solids bucketed by place, so a point's test looks at the few near it.
struct Buckets {
    lo: Vector,
    size: f64,
    w: usize,
    h: usize,
    /// Per bucket: the edges (index into `Walls::edges`) and solids (index into `solids`) that
    /// come within the reach of it.
    edges: Vec<Vec<u32>>,
    solids: Vec<Vec<u32>>,
}

/// Buckets per side at most (a scene's walls are at most 1024 edges).
const BUCKETS: usize = 256;

impl Buckets {
    fn new(walls: &Walls, lo: Vector, hi: Vector, reach: f64) -> Self {
        let size = ((hi.x - lo.x).max(hi.y - lo.y) / BUCKETS as f64).max(1.0);
        let (w, h) = (((hi.x - lo.x) / size) as usize + 1, ((hi.y - lo.y) / size) as usize + 1);
        let mut b = Self { lo, size, w, h, edges: vec![Vec::new(); w * h], solids: vec![Vec::new(); w * h] };
        for (i, e) in walls.edges.iter().enumerate() {
            b.insert(e.a.min(e.b) - Vector::splat(reach), e.a.max(e.b) + Vector::splat(reach), i, true);
        }
        for (i, s) in walls.solids.iter().enumerate() {
            let (slo, shi) = s.iter().fold((s[0], s[0]), |(l, u), &p| (l.min(p), u.max(p)));
            b.insert(slo, shi, i, false);
        }
        b
    }

    fn index(&self, p: Vector) -> (usize, usize) {
        let c = ((p - self.lo) / self.size).floor().max(Vector::ZERO);
        ((c.x as usize).min(self.w - 1), (c.y as usize).min(self.h - 1))
    }

    fn insert(&mut self, lo: Vector, hi: Vector, item: usize, edge: bool) {
        let ((x0, y0), (x1, y1)) = (self.index(lo), self.index(hi));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let list = if edge { &mut self.edges } else { &mut self.solids };
                list[y * self.w + x].push(item as u32);
            }
        }
    }

    /// The distance from `p` to the nearest wall, up to `cap` (no farther than the buckets' reach).
    fn distance(&self, walls: &Walls, p: Vector, cap: f64) -> f64 {
        let (x, y) = self.index(p);
        let edges = self.edges[y * self.w + x].iter();
        edges.map(|&e| walls.edges[e as usize].distance_to_local_point(p, true)).fold(cap, f64::min)
    }

    /// Whether a wall comes within `reach` of `p`, or `p` is inside a solid.
    fn blocks(&self, walls: &Walls, p: Vector, reach: f64) -> bool {
        let (x, y) = self.index(p);
        let i = y * self.w + x;
        self.edges[i].iter().any(|&e| walls.edges[e as usize].distance_to_local_point(p, true) < reach)
            || self.solids[i]
                .iter()
                .any(|&s| parry2d_f64::utils::point_in_poly2d(p, &walls.solids[s as usize]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed 4 x 4 m room of four wall segments, with an optional 1 m doorway in its south wall.
    fn room(door: bool) -> Walls {
        let mut walls = vec![
            vec![[2.0, -2.0], [2.0, 2.0]],
            vec![[2.0, 2.0], [-2.0, 2.0]],
            vec![[-2.0, 2.0], [-2.0, -2.0]],
        ];
        if door {
            walls.push(vec![[-2.0, -2.0], [-0.5, -2.0]]);
            walls.push(vec![[0.5, -2.0], [2.0, -2.0]]);
        } else {
            walls.push(vec![[-2.0, -2.0], [2.0, -2.0]]);
        }
        Walls::new(&walls)
    }

    #[test]
    fn a_closed_room_cannot_be_entered_and_a_doorway_can() {
        let (outside, inside) = (Vector::new(0.0, -5.0), Vector::new(0.0, 0.0));
        assert!(!room(false).reachable(outside, inside, 0.3));
        assert!(room(true).reachable(outside, inside, 0.3));
        assert!(!room(true).reachable(outside, inside, 0.6), "a 1 m door is too narrow for a 1.2 m body");
        assert!(!room(false).reachable(outside, inside, 0.05), "a thin body does not slip through a wall");
        assert!(Walls::default().reachable(outside, inside, 0.3));
        // Round a wall's end is a way too.
        let wall = Walls::new(&[vec![[-3.0, 0.0], [3.0, 0.0]]]);
        assert!(wall.reachable(Vector::new(0.0, -2.0), Vector::new(0.0, 2.0), 0.3));
    }

    #[test]
    fn a_scene_as_large_as_allowed_stays_within_the_cells_bound_and_still_sees_its_walls() {
        // The room in a corner of a 200 m scene: the grid coarsens, the room stays shut.
        let map = room(false).reach_map(&[Vector::new(-100.0, -100.0), Vector::new(100.0, 100.0)], 0.3);
        assert!(map.part.len() <= MAX_CELLS + 2 * 2100, "{} squares", map.part.len());
        assert!(!map.connects(Vector::new(0.0, -5.0), Vector::new(0.0, 0.0)));
        assert!(map.connects(Vector::new(0.0, -5.0), Vector::new(90.0, 90.0)));
    }
}
