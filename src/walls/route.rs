//! The robot's way past the walls: the shortest way to its goal over the grid of [`super::reach`]
//! (a distance field, built once per episode), and, each step, the next waypoint on it, the
//! farthest point of the way ahead that the body reaches in a straight line. A learned robot
//! heads for the waypoint (its goal frame, its rays' heading) as RVO2's roadmap example steers its
//! agents round obstacles; where the straight way to the goal is clear the waypoint is the goal,
//! so the open floor is what it always was.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use parry2d_f64::math::Vector;

use super::Walls;
use super::reach::{Grid, neighbours};

/// How far ahead along the way (m) a waypoint may lie.
pub const LOOKAHEAD: f64 = 4.0;
/// The way keeps this much (m) clear of the walls beyond the body, where it can.
const CLEARANCE: f64 = 0.1;
/// Nearer a wall than this beyond the body (m), a square costs more to cross, up to
/// [`CROWDED`] times as much at the body's own width: the way keeps to the middle of a door or a
/// corridor instead of grazing its edge.
const ROOMY: f64 = 0.6;
const CROWDED: u32 = 4;
/// Unit costs of a side and a diagonal step (integers: the field is exact and deterministic).
const SIDE: u32 = 10;
const DIAGONAL: u32 = 14;

/// The distance field to one goal for one body radius.
pub struct Route {
    grid: Grid,
    goal: Vector,
    radius: f64,
    /// Per square: its cost to the goal (u32::MAX where the goal cannot be reached from it).
    cost: Vec<u32>,
    /// Per square: the length (m) of its way to the goal.
    length: Vec<f32>,
}

impl Route {
    /// The field to `goal` for a body of `radius` starting at `start` (the grid covers both):
    /// with the extra clearance where that still joins them, else with the body's radius alone.
    /// None on the open floor, or where no way joins them.
    pub fn new(walls: &Walls, start: Vector, goal: Vector, radius: f64) -> Option<Self> {
        if walls.is_empty() {
            return None;
        }
        [radius + CLEARANCE, radius].into_iter().find_map(|r| {
            let grid = walls.grid(&[start, goal], r, radius + ROOMY);
            let (cost, length) = field(&grid, grid.square(goal)?, radius);
            let route = Self { grid, goal, radius, cost, length };
            route.nearest_reached(start).is_some().then_some(route)
        })
    }

    /// The reached square nearest `p` (within a body's width: a body pushed close to a wall
    /// stands in a blocked square).
    fn nearest_reached(&self, p: Vector) -> Option<usize> {
        let g = &self.grid;
        let reached = |i: usize| self.cost[i] != u32::MAX;
        if let Some(i) = g.square(p).filter(|&i| reached(i)) {
            return Some(i);
        }
        let span = (2.0 * self.radius / g.cell).ceil() as i64 + 1;
        let c = ((p - g.lo) / g.cell).floor();
        let mut best: Option<(f64, usize)> = None;
        for dy in -span..=span {
            for dx in -span..=span {
                let (x, y) = (c.x as i64 + dx, c.y as i64 + dy);
                if x < 0 || y < 0 || x as usize >= g.w || y as usize >= g.h {
                    continue;
                }
                let i = y as usize * g.w + x as usize;
                let d = (g.centre(i) - p).length();
                if reached(i) && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, i));
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// The waypoint for a body at `from`: the goal where the straight way to it is clear, else the
    /// farthest point of the shortest way within [`LOOKAHEAD`] that the body reaches straight with
    /// room to spare ([`CLEARANCE`] beyond its radius, so a step a little off the line still
    /// clears a door's jamb), or failing that just clear, or at least the next square.
    pub fn waypoint(&self, walls: &Walls, from: Vector) -> Vector {
        let roomy = self.radius + CLEARANCE;
        if walls.clearance_along(from, self.goal) >= roomy {
            return self.goal;
        }
        let Some(mut i) = self.nearest_reached(from) else { return self.goal };
        let mut way = Vec::new();
        let mut length = 0.0;
        while self.cost[i] > 0 && length < LOOKAHEAD {
            let Some(next) = self.downhill(i) else { break };
            length += (self.grid.centre(next) - self.grid.centre(i)).length();
            way.push(next);
            i = next;
        }
        if self.cost[i] == 0 {
            // The way ends at the goal itself, not the centre of its square.
            way.pop();
        }
        let points: Vec<Vector> = way
            .iter()
            .map(|&j| self.grid.centre(j))
            .chain((self.cost[i] == 0).then_some(self.goal))
            .collect();
        let farthest =
            |room: f64| points.iter().rev().copied().find(|&p| walls.clearance_along(from, p) >= room);
        farthest(roomy).or_else(|| farthest(self.radius)).or(points.first().copied()).unwrap_or(self.goal)
    }

    /// Where a body at `from` heads: the goal where the straight way to it is clear, else a point
    /// toward the [`Route::waypoint`] as far off as the way to the goal is long, so a policy
    /// steers to the waypoint and sees how far it still has to go (the goal frame a robot learned
    /// on the open floor knows).
    pub fn heading(&self, walls: &Walls, from: Vector) -> Vector {
        let waypoint = self.waypoint(walls, from);
        if waypoint == self.goal {
            return waypoint;
        }
        let to = waypoint - from;
        let far = self.distance(walls, from).max(to.length());
        from + to.normalize_or_zero() * far
    }

    /// How far (m) a body at `p` is from the goal along its way: straight where that way is
    /// clear, else over the field (the way's length to within the grid's 8 directions).
    pub fn distance(&self, walls: &Walls, p: Vector) -> f64 {
        if walls.clearance_along(p, self.goal) >= self.radius {
            return (self.goal - p).length();
        }
        match self.nearest_reached(p) {
            Some(i) => f64::from(self.length[i]) + (self.grid.centre(i) - p).length(),
            None => (self.goal - p).length(),
        }
    }

    /// The neighbour of square `i` nearest the goal (none at a dead end, which a field has not).
    fn downhill(&self, i: usize) -> Option<usize> {
        steps(&self.grid, i).min_by_key(|&(j, _)| (self.cost[j], j)).map(|(j, _)| j)
    }
}

/// Square `i`'s free neighbours on `grid` and the cost of the step there: the four sides, and the
/// diagonals whose two sides are free (no corner is cut).
fn steps(grid: &Grid, i: usize) -> impl Iterator<Item = (usize, u32)> + '_ {
    let w = grid.w;
    let free = |j: usize| !grid.blocked[j];
    let [left, right, down, up] = neighbours(i, w, grid.h).map(|j| j.filter(|&j| free(j)));
    // Both sides free means the diagonal square exists.
    let corner = |a: Option<usize>, b: Option<usize>, j: fn(usize, usize) -> usize| {
        a.and(b).map(|_| j(i, w)).filter(|&j| free(j))
    };
    let diagonals = [
        corner(left, down, |i, w| i - w - 1),
        corner(right, down, |i, w| i - w + 1),
        corner(left, up, |i, w| i + w - 1),
        corner(right, up, |i, w| i + w + 1),
    ];
    let sides = [left, right, down, up].into_iter().flatten().map(|j| (j, SIDE));
    sides.chain(diagonals.into_iter().flatten().map(|j| (j, DIAGONAL)))
}

/// Every free square's cost to square `goal` (Dijkstra over [`steps`], each step dearer into a
/// square near a wall for a body of `radius`; the goal's own square is taken as free, a goal the
/// scene checks has passed being clear of the walls).
fn field(grid: &Grid, goal: usize, radius: f64) -> (Vec<u32>, Vec<f32>) {
    // A step into square j costs (1 + (CROWDED - 1) * closeness) times its length, closeness
    // going from 0 at ROOMY beyond the body to 1 at the body's own width.
    let dearer = |j: usize, step: u32| {
        let spare = (f64::from(grid.clearance[j]) - radius).clamp(0.0, ROOMY);
        let closeness = 1.0 - spare / ROOMY;
        step + (f64::from(step * (CROWDED - 1)) * closeness).round() as u32
    };
    let mut cost = vec![u32::MAX; grid.w * grid.h];
    let mut length = vec![f32::INFINITY; grid.w * grid.h];
    let mut queue = BinaryHeap::new();
    cost[goal] = 0;
    length[goal] = 0.0;
    queue.push(Reverse((0u32, goal)));
    while let Some(Reverse((c, i))) = queue.pop() {
        if c > cost[i] {
            continue;
        }
        for (j, step) in steps(grid, i) {
            let next = c + dearer(j, step);
            if next < cost[j] {
                cost[j] = next;
                length[j] = length[i] + (f64::from(step) / f64::from(SIDE) * grid.cell) as f32;
                queue.push(Reverse((next, j)));
            }
        }
    }
    (cost, length)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall across y = 0 from x = -10 to 5 with a 1 m doorway at x in [2, 3] (round its ends
    /// is the longer way).
    fn wall_with_door() -> Walls {
        Walls::new(&[vec![[-10.0, 0.0], [2.0, 0.0]], vec![[3.0, 0.0], [5.0, 0.0]]])
    }

    #[test]
    fn the_waypoint_is_the_goal_where_the_way_is_straight_and_the_door_where_it_is_not() {
        let walls = wall_with_door();
        let (start, goal) = (Vector::new(-2.0, -3.0), Vector::new(-2.0, 3.0));
        let route = Route::new(&walls, start, goal, 0.3).expect("the door joins them");
        let w = route.waypoint(&walls, start);
        // Through the door: the waypoint lies toward it, reachable in a straight line.
        assert!(w.x > -1.0 && w.y < 0.5, "heads for the door first: {w:?}");
        assert!(walls.clearance_along(start, w) >= 0.3);
        // In the doorway, the goal is in sight.
        let at_door = Vector::new(2.5, 0.6);
        assert_eq!(route.waypoint(&walls, at_door), goal);
        // Following the waypoints from the start gets through the door to the goal.
        let mut p = start;
        for _ in 0..200 {
            let to = route.waypoint(&walls, p) - p;
            let step = to.clamp_length_max(0.25);
            assert!(walls.clearance_along(p, p + step) >= 0.3 - 1e-9, "the way keeps clear at {p:?}");
            p += step;
        }
        assert!((p - goal).length() < 1e-6, "arrives: {p:?}");
        assert!(Route::new(&Walls::default(), start, goal, 0.3).is_none(), "no route on open floor");
    }

    #[test]
    fn no_route_where_no_way_joins_start_and_goal() {
        let closed = Walls::new(&[vec![[-5.0, 0.0], [5.0, 0.0]]]);
        let open_round = Route::new(&closed, Vector::new(0.0, -1.0), Vector::new(0.0, 1.0), 0.3);
        assert!(open_round.is_some(), "round the wall's ends");
        let boxed = Walls::new(&[vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]]);
        let inside = Route::new(&boxed, Vector::new(0.0, -3.0), Vector::new(3.0, 3.0), 0.3);
        assert!(inside.is_some());
        let sealed = Walls::new(&[
            vec![[-2.0, -2.0], [2.0, -2.0]],
            vec![[2.0, -2.0], [2.0, 2.0]],
            vec![[2.0, 2.0], [-2.0, 2.0]],
            vec![[-2.0, 2.0], [-2.0, -2.0]],
        ]);
        assert!(Route::new(&sealed, Vector::new(0.0, 0.0), Vector::new(0.0, 5.0), 0.3).is_none());
    }
}
