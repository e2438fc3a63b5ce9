//! One ORCA agent: its neighbours and its new velocity (RVO2's `Agent`).

use super::RVO_EPSILON;
use super::linear_program::{Line, linear_program_2, linear_program_3};
use super::obstacle::Obstacles;
use super::vector2::{Vector2, abs, abs_sq, det, normalize, sqr};

/// An agent as RVO2 stores it (all `f32`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OrcaAgent {
    pub position: Vector2,
    pub velocity: Vector2,
    pub pref_velocity: Vector2,
    pub radius: f32,
    pub max_speed: f32,
    /// Agents farther than this are ignored. Raising it costs time; lowering it risks late reactions.
    pub neighbor_dist: f32,
    /// At most this many nearest agents are avoided.
    pub max_neighbors: usize,
    /// How far ahead (s) collisions with agents are avoided. Larger is safer but more timid.
    pub time_horizon: f32,
    /// How far ahead (s) collisions with obstacles are avoided.
    pub time_horizon_obst: f32,
}

/// Reusable buffers for one agent's computation, so the step allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct OrcaScratch {
    pub agent_neighbors: Vec<(f32, usize)>,
    pub obstacle_neighbors: Vec<(f32, usize)>,
    pub orca_lines: Vec<Line>,
    proj_lines: Vec<Line>,
}

/// RVO2's `insertAgentNeighbor` over all agents in id order: the `max_neighbors` nearest within
/// `neighbor_dist`, sorted by squared distance (equal distances keep id order).
pub fn compute_agent_neighbors(agents: &[OrcaAgent], me: usize, out: &mut Vec<(f32, usize)>) {
    out.clear();
    let agent = &agents[me];
    if agent.max_neighbors == 0 {
        return;
    }
    let mut range_sq = sqr(agent.neighbor_dist);
    for (id, other) in agents.iter().enumerate() {
        if id == me {
            continue;
        }
        let dist_sq = abs_sq(agent.position - other.position);
        if dist_sq < range_sq {
            if out.len() < agent.max_neighbors {
                out.push((dist_sq, id));
            }
            let mut i = out.len() - 1;
            while i != 0 && dist_sq < out[i - 1].0 {
                out[i] = out[i - 1];
                i -= 1;
            }
            out[i] = (dist_sq, id);
            if out.len() == agent.max_neighbors {
                range_sq = out[out.len() - 1].0;
            }
        }
    }
}

/// RVO2's `computeNeighbors` + `computeNewVelocity` for agent `me`: the velocity it takes next.
pub fn compute_new_velocity(
    agents: &[OrcaAgent],
    me: usize,
    obstacles: &Obstacles,
    time_step: f32,
    scratch: &mut OrcaScratch,
) -> Vector2 {
    let agent = &agents[me];
    let OrcaScratch { agent_neighbors, obstacle_neighbors, orca_lines, proj_lines } = scratch;

    obstacle_neighbors.clear();
    if !obstacles.is_empty() {
        let range_sq = sqr(agent.time_horizon_obst * agent.max_speed + agent.radius);
        obstacles.neighbors(agent.position, range_sq, obstacle_neighbors);
    }
    compute_agent_neighbors(agents, me, agent_neighbors);

    orca_lines.clear();
    add_obstacle_lines(agent, obstacles, obstacle_neighbors, orca_lines);
    let num_obst_lines = orca_lines.len();
    add_agent_lines(me, agents, agent_neighbors, time_step, orca_lines);

    let mut new_velocity = Vector2::ZERO;
    let line_fail =
        linear_program_2(orca_lines, agent.max_speed, agent.pref_velocity, false, &mut new_velocity);
    if line_fail < orca_lines.len() {
        linear_program_3(
            orca_lines,
            num_obst_lines,
            line_fail,
            agent.max_speed,
            &mut new_velocity,
            proj_lines,
        );
    }
    new_velocity
}

/// In nearly parallel, infeasible cases (overlapping agents) RVO2's linear program 3 can land off
/// the max-speed circle through f32 cancellation in the discriminant of far-away projected lines,
/// by up to a few tenths of a percent (RVO2's own 20-agent circle does). This projects such a
/// result back onto the circle and leaves results within 1e-6 of it exactly as RVO2 computes them.
/// Used where `strict_max_speed` is set; RVO2 and CrowdNav do not do it.
pub fn clamp_to_max_speed(v: Vector2, max_speed: f32) -> Vector2 {
    let speed = abs(v);
    if speed > max_speed + 1e-6 { v * (max_speed / speed) } else { v }
}

/// The ORCA half-planes induced by the other agents (reciprocal: each takes half of the change).
fn add_agent_lines(
    me: usize,
    agents: &[OrcaAgent],
    neighbors: &[(f32, usize)],
    time_step: f32,
    orca_lines: &mut Vec<Line>,
) {
    let agent = &agents[me];
    let inv_time_horizon = 1.0 / agent.time_horizon;
    for &(_, id) in neighbors {
        let other = &agents[id];
        let relative_position = other.position - agent.position;
        let relative_velocity = agent.velocity - other.velocity;
        let dist_sq = abs_sq(relative_position);
        let combined_radius = agent.radius + other.radius;
        let combined_radius_sq = sqr(combined_radius);

        let direction;
        let u;
        if dist_sq > combined_radius_sq {
            // No collision. w: vector from cutoff centre to relative velocity.
            let w = relative_velocity - inv_time_horizon * relative_position;
            let w_length_sq = abs_sq(w);
            let dot_product_1 = w.dot(relative_position);

            if dot_product_1 < 0.0 && sqr(dot_product_1) > combined_radius_sq * w_length_sq {
                // Project on cut-off circle.
                let w_length = w_length_sq.sqrt();
                let unit_w = w / w_length;
                direction = Vector2::new(unit_w.y, -unit_w.x);
                u = (combined_radius * inv_time_horizon - w_length) * unit_w;
            } else {
                // Project on legs.
                let leg = (dist_sq - combined_radius_sq).sqrt();
                if det(relative_position, w) > 0.0 {
                    // Project on left leg.
                    direction = Vector2::new(
                        relative_position.x * leg - relative_position.y * combined_radius,
                        relative_position.x * combined_radius + relative_position.y * leg,
                    ) / dist_sq;
                } else {
                    // Project on right leg.
                    direction = -Vector2::new(
                        relative_position.x * leg + relative_position.y * combined_radius,
                        -relative_position.x * combined_radius + relative_position.y * leg,
                    ) / dist_sq;
                }
                let dot_product_2 = relative_velocity.dot(direction);
                u = dot_product_2 * direction - relative_velocity;
            }
        } else {
            // Collision. Project on cut-off circle of time time_step.
            let inv_time_step = 1.0 / time_step;
            let w = relative_velocity - inv_time_step * relative_position;
            let w_length = abs(w);
            let unit_w = if w_length > 0.0 {
                w / w_length
            } else {
                // Coincident agents with equal velocities: RVO2 divides by zero here and returns
                // NaN. Push the lower id along +x and the higher along -x instead.
                Vector2::new(if me < id { 1.0 } else { -1.0 }, 0.0)
            };
            direction = Vector2::new(unit_w.y, -unit_w.x);
            u = (combined_radius * inv_time_step - w_length) * unit_w;
        }

        orca_lines.push(Line { point: agent.velocity + 0.5 * u, direction });
    }
}

/// The ORCA half-planes induced by obstacle edges (not reciprocal: the agent takes all of it).
fn add_obstacle_lines(
    agent: &OrcaAgent,
    obstacles: &Obstacles,
    neighbors: &[(f32, usize)],
    orca_lines: &mut Vec<Line>,
) {
    let inv_time_horizon_obst = 1.0 / agent.time_horizon_obst;
    let radius = agent.radius;
    let position = agent.position;
    let velocity = agent.velocity;

    for &(_, first) in neighbors {
        let mut obstacle1 = obstacles.vertex(first);
        let mut obstacle2 = obstacles.vertex(obstacle1.next);
        let mut same_vertex = false;

        let relative_position_1 = obstacle1.point - position;
        let relative_position_2 = obstacle2.point - position;

        // Is this obstacle's velocity obstacle already covered by earlier obstacle lines?
        let already_covered = orca_lines.iter().any(|line| {
            det(inv_time_horizon_obst * relative_position_1 - line.point, line.direction)
                - inv_time_horizon_obst * radius
                >= -RVO_EPSILON
                && det(inv_time_horizon_obst * relative_position_2 - line.point, line.direction)
                    - inv_time_horizon_obst * radius
                    >= -RVO_EPSILON
        });
        if already_covered {
            continue;
        }

        // Not yet covered. Check for collisions.
        let dist_sq_1 = abs_sq(relative_position_1);
        let dist_sq_2 = abs_sq(relative_position_2);
        let radius_sq = sqr(radius);
        let obstacle_vector = obstacle2.point - obstacle1.point;
        let s = (-relative_position_1).dot(obstacle_vector) / abs_sq(obstacle_vector);
        let dist_sq_line = abs_sq(-relative_position_1 - s * obstacle_vector);

        if s < 0.0 && dist_sq_1 <= radius_sq {
            // Collision with left vertex. Ignore if non-convex.
            if obstacle1.is_convex {
                orca_lines.push(Line {
                    point: Vector2::ZERO,
                    direction: normalize(Vector2::new(-relative_position_1.y, relative_position_1.x)),
                });
            }
            continue;
        } else if s > 1.0 && dist_sq_2 <= radius_sq {
            // Collision with right vertex. Ignore if non-convex or if the neighbouring edge takes
            // care of it.
            if obstacle2.is_convex && det(relative_position_2, obstacle2.unit_dir) >= 0.0 {
                orca_lines.push(Line {
                    point: Vector2::ZERO,
                    direction: normalize(Vector2::new(-relative_position_2.y, relative_position_2.x)),
                });
            }
            continue;
        } else if s >= 0.0 && s < 1.0 && dist_sq_line <= radius_sq {
            // Collision with obstacle segment.
            orca_lines.push(Line { point: Vector2::ZERO, direction: -obstacle1.unit_dir });
            continue;
        }

        // No collision. Compute legs. When obliquely viewed, both legs can come from a single
        // vertex. Legs extend the cut-off line when the vertex is non-convex.
        let mut left_leg_direction;
        let mut right_leg_direction;

        if s < 0.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the left vertex defines the velocity obstacle.
            if !obstacle1.is_convex {
                continue;
            }
            obstacle2 = obstacle1;
            same_vertex = true;
            let leg1 = (dist_sq_1 - radius_sq).sqrt();
            left_leg_direction = Vector2::new(
                relative_position_1.x * leg1 - relative_position_1.y * radius,
                relative_position_1.x * radius + relative_position_1.y * leg1,
            ) / dist_sq_1;
            right_leg_direction = Vector2::new(
                relative_position_1.x * leg1 + relative_position_1.y * radius,
                -relative_position_1.x * radius + relative_position_1.y * leg1,
            ) / dist_sq_1;
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the right vertex defines the velocity obstacle.
            if !obstacle2.is_convex {
                continue;
            }
            obstacle1 = obstacle2;
            same_vertex = true;
            let leg2 = (dist_sq_2 - radius_sq).sqrt();
            left_leg_direction = Vector2::new(
                relative_position_2.x * leg2 - relative_position_2.y * radius,
                relative_position_2.x * radius + relative_position_2.y * leg2,
            ) / dist_sq_2;
            right_leg_direction = Vector2::new(
                relative_position_2.x * leg2 + relative_position_2.y * radius,
                -relative_position_2.x * radius + relative_position_2.y * leg2,
            ) / dist_sq_2;
        } else {
            // Usual situation.
            if obstacle1.is_convex {
                let leg1 = (dist_sq_1 - radius_sq).sqrt();
                left_leg_direction = Vector2::new(
                    relative_position_1.x * leg1 - relative_position_1.y * radius,
                    relative_position_1.x * radius + relative_position_1.y * leg1,
                ) / dist_sq_1;
            } else {
                // Left vertex non-convex; left leg extends cut-off line.
                left_leg_direction = -obstacle1.unit_dir;
            }
            if obstacle2.is_convex {
                let leg2 = (dist_sq_2 - radius_sq).sqrt();
                right_leg_direction = Vector2::new(
                    relative_position_2.x * leg2 + relative_position_2.y * radius,
                    -relative_position_2.x * radius + relative_position_2.y * leg2,
                ) / dist_sq_2;
            } else {
                // Right vertex non-convex; right leg extends cut-off line.
                right_leg_direction = obstacle1.unit_dir;
            }
        }

        // Legs never point into the neighbouring edge at a convex vertex: take that edge's
        // cut-off line instead. A velocity projected on such a "foreign" leg adds no constraint.
        let left_neighbor = obstacles.vertex(obstacle1.prev);
        let mut is_left_leg_foreign = false;
        let mut is_right_leg_foreign = false;

        if obstacle1.is_convex && det(left_leg_direction, -left_neighbor.unit_dir) >= 0.0 {
            // Left leg points into obstacle.
            left_leg_direction = -left_neighbor.unit_dir;
            is_left_leg_foreign = true;
        }
        if obstacle2.is_convex && det(right_leg_direction, obstacle2.unit_dir) <= 0.0 {
            // Right leg points into obstacle.
            right_leg_direction = obstacle2.unit_dir;
            is_right_leg_foreign = true;
        }

        // Compute cut-off centres.
        let left_cutoff = inv_time_horizon_obst * (obstacle1.point - position);
        let right_cutoff = inv_time_horizon_obst * (obstacle2.point - position);
        let cutoff_vec = right_cutoff - left_cutoff;

        // Project current velocity on velocity obstacle; is it projected on the cut-off circles?
        let t = if same_vertex { 0.5 } else { (velocity - left_cutoff).dot(cutoff_vec) / abs_sq(cutoff_vec) };
        let t_left = (velocity - left_cutoff).dot(left_leg_direction);
        let t_right = (velocity - right_cutoff).dot(right_leg_direction);

        if (t < 0.0 && t_left < 0.0) || (same_vertex && t_left < 0.0 && t_right < 0.0) {
            // Project on left cut-off circle.
            let unit_w = normalize(velocity - left_cutoff);
            orca_lines.push(Line {
                direction: Vector2::new(unit_w.y, -unit_w.x),
                point: left_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
        } else if t > 1.0 && t_right < 0.0 {
            // Project on right cut-off circle.
            let unit_w = normalize(velocity - right_cutoff);
            orca_lines.push(Line {
                direction: Vector2::new(unit_w.y, -unit_w.x),
                point: right_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
        }

        // Project on left leg, right leg, or cut-off line, whichever is closest to velocity.
        let dist_sq_cutoff = if t < 0.0 || t > 1.0 || same_vertex {
            f32::INFINITY
        } else {
            abs_sq(velocity - (left_cutoff + t * cutoff_vec))
        };
        let dist_sq_left = if t_left < 0.0 {
            f32::INFINITY
        } else {
            abs_sq(velocity - (left_cutoff + t_left * left_leg_direction))
        };
        let dist_sq_right = if t_right < 0.0 {
            f32::INFINITY
        } else {
            abs_sq(velocity - (right_cutoff + t_right * right_leg_direction))
        };

        if dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right {
            // Project on cut-off line.
            let direction = -obstacle1.unit_dir;
            orca_lines.push(Line {
                direction,
                point: left_cutoff + radius * inv_time_horizon_obst * Vector2::new(-direction.y, direction.x),
            });
        } else if dist_sq_left <= dist_sq_right {
            // Project on left leg.
            if is_left_leg_foreign {
                continue;
            }
            let direction = left_leg_direction;
            orca_lines.push(Line {
                direction,
                point: left_cutoff + radius * inv_time_horizon_obst * Vector2::new(-direction.y, direction.x),
            });
        } else {
            // Project on right leg.
            if is_right_leg_foreign {
                continue;
            }
            let direction = -right_leg_direction;
            orca_lines.push(Line {
                direction,
                point: right_cutoff
                    + radius * inv_time_horizon_obst * Vector2::new(-direction.y, direction.x),
            });
        }
    }
}
