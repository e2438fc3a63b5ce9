//! Whether a body can get from its start to its goal past the walls: a breadth-first search over
//! a grid of [`CELL`] squares, a square free where a body of the radius fits at its centre (within
//! half a cell, so a doorway exactly as wide as the body still counts as open).

use std::collections::VecDeque;

use parry2d_f64::math::Vector;

use super::Walls;

/// The grid's cell (m).
pub const CELL: f64 = 0.1;
/// How far (m) past the start, the goal and the walls the search may go round them.
const MARGIN: f64 = 2.0;
/// The largest grid searched (cells); scene coordinates are bounded, so this is never reached
/// by a checked scene (200 m + margins at 0.1 m is ~2,040 cells a side).
const MAX_SIDE: usize = 4096;

impl Walls {
    /// Whether a body of `radius` can walk from `start` to `goal` without touching a wall.
    pub fn reachable(&self, start: Vector, goal: Vector, radius: f64) -> bool {
        if self.is_empty() {
            return true;
        }
        let (mut lo, mut hi) = (start.min(goal), start.max(goal));
        for (a, b) in self.edges() {
            lo = lo.min(a).min(b);
            hi = hi.max(a).max(b);
        }
        lo -= Vector::splat(MARGIN + radius);
        hi += Vector::splat(MARGIN + radius);
        let side = |extent: f64| ((extent / CELL).ceil() as usize + 1).min(MAX_SIDE);
        let (w, h) = (side(hi.x - lo.x), side(hi.y - lo.y));
        let cell_of = |p: Vector| {
            let c = ((p - lo) / CELL).floor();
            (c.x.clamp(0.0, (w - 1) as f64) as usize, c.y.clamp(0.0, (h - 1) as f64) as usize)
        };
        let (from, to) = (cell_of(start), cell_of(goal));
        // 0 unknown, 1 free, 2 blocked; free squares are tested on first visit only.
        let mut state = vec![0u8; w * h];
        let free = |(x, y): (usize, usize), state: &mut Vec<u8>| {
            let i = y * w + x;
            if state[i] == 0 {
                let centre = lo + Vector::new((x as f64 + 0.5) * CELL, (y as f64 + 0.5) * CELL);
                let fits = (x, y) == from || (x, y) == to || self.clearance(centre) >= radius - 0.5 * CELL;
                state[i] = if fits { 1 } else { 2 };
            }
            state[i] == 1
        };
        let mut queue = VecDeque::from([from]);
        free(from, &mut state);
        state[from.1 * w + from.0] = 3;
        while let Some((x, y)) = queue.pop_front() {
            if (x, y) == to {
                return true;
            }
            let neighbours = [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)];
            for n in neighbours {
                if n.0 >= w || n.1 >= h {
                    continue;
                }
                if free(n, &mut state) {
                    state[n.1 * w + n.0] = 3;
                    queue.push_back(n);
                }
            }
        }
        false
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
        assert!(Walls::default().reachable(outside, inside, 0.3));
    }
}
