//! Polygon obstacles and RVO2's obstacle k-d tree (which may split edges while it is built).

use super::RVO_EPSILON;
use super::vector2::{Vector2, abs_sq, det, dist_sq_point_line_segment, left_of, normalize, sqr};

/// One obstacle vertex; the edge from it to `next` is what an agent avoids.
#[derive(Clone, Debug)]
pub struct ObstacleVertex {
    pub point: Vector2,
    pub unit_dir: Vector2,
    pub is_convex: bool,
    pub next: usize,
    pub prev: usize,
}

#[derive(Clone, Debug)]
struct ObstacleTreeNode {
    obstacle: usize,
    left: Option<usize>,
    right: Option<usize>,
}

/// Every obstacle edge of a scene, processed into RVO2's obstacle tree.
#[derive(Clone, Debug, Default)]
pub struct Obstacles {
    vertices: Vec<ObstacleVertex>,
    nodes: Vec<ObstacleTreeNode>,
    root: Option<usize>,
}

impl Obstacles {
    /// Builds the obstacle set from polygons (counter-clockwise = solid), like RVO2's `addObstacle`
    /// for each polygon followed by `processObstacles`. Polygons with fewer than 2 vertices are
    /// skipped, as RVO2 does.
    pub fn new(polygons: &[Vec<Vector2>]) -> Self {
        let mut vertices: Vec<ObstacleVertex> = Vec::new();
        for polygon in polygons {
            let n = polygon.len();
            if n < 2 {
                continue;
            }
            let first = vertices.len();
            for i in 0..n {
                let next_i = if i == n - 1 { 0 } else { i + 1 };
                let prev_i = if i == 0 { n - 1 } else { i - 1 };
                let is_convex =
                    if n == 2 { true } else { left_of(polygon[prev_i], polygon[i], polygon[next_i]) >= 0.0 };
                vertices.push(ObstacleVertex {
                    point: polygon[i],
                    unit_dir: normalize(polygon[next_i] - polygon[i]),
                    is_convex,
                    next: first + next_i,
                    prev: first + prev_i,
                });
            }
        }
        let mut obstacles = Self { vertices, nodes: Vec::new(), root: None };
        let all: Vec<usize> = (0..obstacles.vertices.len()).collect();
        obstacles.root = obstacles.build_recursive(&all);
        obstacles
    }

    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    pub fn vertex(&self, i: usize) -> &ObstacleVertex {
        &self.vertices[i]
    }

    /// RVO2's `buildObstacleTreeRecursive`, edge splits included.
    fn build_recursive(&mut self, obstacles: &[usize]) -> Option<usize> {
        if obstacles.is_empty() {
            return None;
        }
        let balance = |l: usize, r: usize| (l.max(r), l.min(r));
        let mut optimal_split = 0;
        let mut min_left = obstacles.len();
        let mut min_right = obstacles.len();

        for (i, &oi) in obstacles.iter().enumerate() {
            let mut left_size = 0;
            let mut right_size = 0;
            let i1 = self.vertices[oi].point;
            let i2 = self.vertices[self.vertices[oi].next].point;
            // Compute optimal split node.
            for (j, &oj) in obstacles.iter().enumerate() {
                if i == j {
                    continue;
                }
                let j1 = self.vertices[oj].point;
                let j2 = self.vertices[self.vertices[oj].next].point;
                let j1_left_of_i = left_of(i1, i2, j1);
                let j2_left_of_i = left_of(i1, i2, j2);
                if j1_left_of_i >= -RVO_EPSILON && j2_left_of_i >= -RVO_EPSILON {
                    left_size += 1;
                } else if j1_left_of_i <= RVO_EPSILON && j2_left_of_i <= RVO_EPSILON {
                    right_size += 1;
                } else {
                    left_size += 1;
                    right_size += 1;
                }
                if balance(left_size, right_size) >= balance(min_left, min_right) {
                    break;
                }
            }
            if balance(left_size, right_size) < balance(min_left, min_right) {
                min_left = left_size;
                min_right = right_size;
                optimal_split = i;
            }
        }

        // Build split node.
        let mut left_obstacles = Vec::with_capacity(min_left);
        let mut right_obstacles = Vec::with_capacity(min_right);
        let oi = obstacles[optimal_split];
        let i1 = self.vertices[oi].point;
        let i2 = self.vertices[self.vertices[oi].next].point;
        for (j, &oj) in obstacles.iter().enumerate() {
            if j == optimal_split {
                continue;
            }
            let oj2 = self.vertices[oj].next;
            let j1 = self.vertices[oj].point;
            let j2 = self.vertices[oj2].point;
            let j1_left_of_i = left_of(i1, i2, j1);
            let j2_left_of_i = left_of(i1, i2, j2);
            if j1_left_of_i >= -RVO_EPSILON && j2_left_of_i >= -RVO_EPSILON {
                left_obstacles.push(oj);
            } else if j1_left_of_i <= RVO_EPSILON && j2_left_of_i <= RVO_EPSILON {
                right_obstacles.push(oj);
            } else {
                // Split obstacle j.
                let t = det(i2 - i1, j1 - i1) / det(i2 - i1, j1 - j2);
                let split_point = j1 + t * (j2 - j1);
                let new_index = self.vertices.len();
                let unit_dir = self.vertices[oj].unit_dir;
                self.vertices.push(ObstacleVertex {
                    point: split_point,
                    unit_dir,
                    is_convex: true,
                    next: oj2,
                    prev: oj,
                });
                self.vertices[oj].next = new_index;
                self.vertices[oj2].prev = new_index;
                if j1_left_of_i > 0.0 {
                    left_obstacles.push(oj);
                    right_obstacles.push(new_index);
                } else {
                    right_obstacles.push(oj);
                    left_obstacles.push(new_index);
                }
            }
        }

        let node = self.nodes.len();
        self.nodes.push(ObstacleTreeNode { obstacle: oi, left: None, right: None });
        let left = self.build_recursive(&left_obstacles);
        let right = self.build_recursive(&right_obstacles);
        self.nodes[node].left = left;
        self.nodes[node].right = right;
        Some(node)
    }

    /// RVO2's `computeObstacleNeighbors`: the edges within `range_sq` that face `position`, sorted
    /// by squared distance (ties in the tree's visiting order).
    pub fn neighbors(&self, position: Vector2, range_sq: f32, out: &mut Vec<(f32, usize)>) {
        out.clear();
        self.query_recursive(position, range_sq, self.root, out);
    }

    fn query_recursive(
        &self,
        position: Vector2,
        range_sq: f32,
        node: Option<usize>,
        out: &mut Vec<(f32, usize)>,
    ) {
        let Some(node) = node else { return };
        let node = &self.nodes[node];
        let o1 = &self.vertices[node.obstacle];
        let o2 = &self.vertices[o1.next];
        let agent_left_of_line = left_of(o1.point, o2.point, position);
        let (near, far) =
            if agent_left_of_line >= 0.0 { (node.left, node.right) } else { (node.right, node.left) };
        self.query_recursive(position, range_sq, near, out);
        let dist_sq_line = sqr(agent_left_of_line) / abs_sq(o2.point - o1.point);
        if dist_sq_line < range_sq {
            if agent_left_of_line < 0.0 {
                // Try the obstacle at this node only if the agent is on its right side (can see it).
                insert_obstacle_neighbor(self, node.obstacle, position, range_sq, out);
            }
            // Try the other side of the line.
            self.query_recursive(position, range_sq, far, out);
        }
    }
}

/// RVO2's `insertObstacleNeighbor`: insertion sort by squared distance.
fn insert_obstacle_neighbor(
    obstacles: &Obstacles,
    obstacle: usize,
    position: Vector2,
    range_sq: f32,
    out: &mut Vec<(f32, usize)>,
) {
    let o1 = &obstacles.vertices[obstacle];
    let o2 = &obstacles.vertices[o1.next];
    let dist_sq = dist_sq_point_line_segment(o1.point, o2.point, position);
    if dist_sq < range_sq {
        out.push((dist_sq, obstacle));
        let mut i = out.len() - 1;
        while i != 0 && dist_sq < out[i - 1].0 {
            out[i] = out[i - 1];
            i -= 1;
        }
        out[i] = (dist_sq, obstacle);
    }
}
