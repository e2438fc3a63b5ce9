//! RVO2's linear programs: find the velocity closest to the preferred one that satisfies every
//! ORCA half-plane, or, when they are infeasible, the one that violates them least.

use super::RVO_EPSILON;
use super::vector2::{Vector2, abs_sq, det, normalize, sqr};

/// A directed line; the permitted half-plane lies to its left.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Line {
    pub point: Vector2,
    pub direction: Vector2,
}

/// Solves a 1-d linear program on line `line_no` subject to the lines before it and the
/// max-speed circle. Returns `false` when infeasible (`result` is then left as it was).
pub fn linear_program_1(
    lines: &[Line],
    line_no: usize,
    radius: f32,
    opt_velocity: Vector2,
    direction_opt: bool,
    result: &mut Vector2,
) -> bool {
    let line = lines[line_no];
    let dot_product = line.point.dot(line.direction);
    let discriminant = sqr(dot_product) + sqr(radius) - abs_sq(line.point);

    if discriminant < 0.0 {
        // Max speed circle fully invalidates line line_no.
        return false;
    }

    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot_product - sqrt_discriminant;
    let mut t_right = -dot_product + sqrt_discriminant;

    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);

        if denominator.abs() <= RVO_EPSILON {
            // Lines line_no and i are (almost) parallel.
            if numerator < 0.0 {
                return false;
            }
            continue;
        }

        let t = numerator / denominator;
        if denominator >= 0.0 {
            // Line i bounds line line_no on the right.
            t_right = if t < t_right { t } else { t_right }; // std::min
        } else {
            // Line i bounds line line_no on the left.
            t_left = if t_left < t { t } else { t_left }; // std::max
        }

        if t_left > t_right {
            return false;
        }
    }

    if direction_opt {
        // Optimize direction.
        if opt_velocity.dot(line.direction) > 0.0 {
            // Take right extreme.
            *result = line.point + t_right * line.direction;
        } else {
            // Take left extreme.
            *result = line.point + t_left * line.direction;
        }
    } else {
        // Optimize closest point.
        let t = line.direction.dot(opt_velocity - line.point);
        if t < t_left {
            *result = line.point + t_left * line.direction;
        } else if t > t_right {
            *result = line.point + t_right * line.direction;
        } else {
            *result = line.point + t * line.direction;
        }
    }
    true
}

/// Solves the 2-d linear program; returns the index of the first line it failed on, or
/// `lines.len()` on success.
pub fn linear_program_2(
    lines: &[Line],
    radius: f32,
    opt_velocity: Vector2,
    direction_opt: bool,
    result: &mut Vector2,
) -> usize {
    if direction_opt {
        // Optimize direction; the optimization velocity is of unit length here.
        *result = opt_velocity * radius;
    } else if abs_sq(opt_velocity) > sqr(radius) {
        // Optimize closest point and outside circle.
        *result = normalize(opt_velocity) * radius;
    } else {
        // Optimize closest point and inside circle.
        *result = opt_velocity;
    }

    for i in 0..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > 0.0 {
            // Result does not satisfy constraint i. Compute new optimal result.
            let temp_result = *result;
            if !linear_program_1(lines, i, radius, opt_velocity, direction_opt, result) {
                *result = temp_result;
                return i;
            }
        }
    }
    lines.len()
}

/// Solves the 3-d linear program that minimises the largest violation of the agent lines,
/// keeping the obstacle lines (the first `num_obst_lines`) hard. `proj_lines` is scratch space.
pub fn linear_program_3(
    lines: &[Line],
    num_obst_lines: usize,
    begin_line: usize,
    radius: f32,
    result: &mut Vector2,
    proj_lines: &mut Vec<Line>,
) {
    let mut distance = 0.0f32;

    for i in begin_line..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > distance {
            // Result does not satisfy constraint of line i.
            proj_lines.clear();
            proj_lines.extend_from_slice(&lines[..num_obst_lines]);

            for j in num_obst_lines..i {
                let determinant = det(lines[i].direction, lines[j].direction);
                let point = if determinant.abs() <= RVO_EPSILON {
                    // Line i and line j are parallel.
                    if lines[i].direction.dot(lines[j].direction) > 0.0 {
                        // Line i and line j point in the same direction.
                        continue;
                    }
                    // Line i and line j point in opposite direction.
                    0.5 * (lines[i].point + lines[j].point)
                } else {
                    lines[i].point
                        + (det(lines[j].direction, lines[i].point - lines[j].point) / determinant)
                            * lines[i].direction
                };
                let direction = normalize(lines[j].direction - lines[i].direction);
                proj_lines.push(Line { point, direction });
            }

            let temp_result = *result;
            let opt = Vector2::new(-lines[i].direction.y, lines[i].direction.x);
            if linear_program_2(proj_lines, radius, opt, true, result) < proj_lines.len() {
                // In principle this does not happen: the result is already in the feasible region
                // of this program. A failure is floating-point error; keep the current result.
                *result = temp_result;
            }

            distance = det(lines[i].direction, lines[i].point - *result);
        }
    }
}
