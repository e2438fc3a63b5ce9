//! The checks a scene's polygons pass before anything runs, each failure naming the polygon,
//! the vertex and what is allowed.

use super::Polygon;

/// At most this many polygons in a scene.
pub const MAX_POLYGONS: usize = 64;
/// At most this many vertices in all of a scene's polygons.
pub const MAX_VERTICES: usize = 1024;

/// A polygon that cannot be used, with the field it is (`obstacles[2]`, `obstacles[2][1]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value} is out of range: allowed {allowed}")]
pub struct WallError {
    pub field: String,
    pub value: String,
    pub allowed: String,
}

fn error(field: String, value: impl std::fmt::Display, allowed: impl Into<String>) -> WallError {
    WallError { field, value: value.to_string(), allowed: allowed.into() }
}

/// Checks every polygon: 2 or more vertices, each finite and within `max_coordinate` of the
/// origin, no edge of zero length, no two edges crossing or touching but at their shared vertex,
/// and polygons of three or more vertices counter-clockwise (RVO2's solid obstacle).
pub fn check_polygons(polygons: &[Polygon], max_coordinate: f64) -> Result<(), WallError> {
    if polygons.len() > MAX_POLYGONS {
        return Err(error(
            "obstacles".into(),
            format!("{} polygons", polygons.len()),
            format!("at most {MAX_POLYGONS}"),
        ));
    }
    let total: usize = polygons.iter().map(Vec::len).sum();
    if total > MAX_VERTICES {
        return Err(error(
            "obstacles".into(),
            format!("{total} vertices"),
            format!("at most {MAX_VERTICES} vertices in all"),
        ));
    }
    for (i, polygon) in polygons.iter().enumerate() {
        check_polygon(&format!("obstacles[{i}]"), polygon, max_coordinate)?;
    }
    Ok(())
}

fn check_polygon(field: &str, polygon: &Polygon, max_coordinate: f64) -> Result<(), WallError> {
    let n = polygon.len();
    if n < 2 {
        return Err(error(field.into(), format!("{n} vertices"), "2 or more vertices (2: a wall segment)"));
    }
    for (j, v) in polygon.iter().enumerate() {
        if !v.iter().all(|x| x.is_finite() && x.abs() <= max_coordinate) {
            return Err(error(
                format!("{field}[{j}]"),
                format!("{v:?}"),
                format!("two finite numbers within +-{max_coordinate} m"),
            ));
        }
    }
    let all: Vec<([f64; 2], [f64; 2])> = super::polygon_edges(polygon).collect();
    let edges = all.len();
    let edge = |e: usize| all[e];
    for e in 0..edges {
        let (a, b) = edge(e);
        if a == b {
            return Err(error(
                format!("{field}[{}]", (e + 1) % n),
                format!("{b:?}"),
                format!("a vertex apart from {field}[{e}] (an edge of zero length)"),
            ));
        }
    }
    for e in 0..edges {
        for f in e + 1..edges {
            let adjacent = f == e + 1 || (e == 0 && f == n - 1 && n >= 3);
            let (a, b) = edge(e);
            let (c, d) = edge(f);
            let crossing = if adjacent {
                // Adjacent edges share one vertex; they must not fold back along each other.
                let (shared, p, q) = if f == e + 1 { (b, a, d) } else { (a, b, c) };
                cross(shared, p, q) == 0.0 && dot(shared, p, q) > 0.0
            } else {
                segments_meet(a, b, c, d)
            };
            if crossing {
                return Err(error(
                    field.into(),
                    format!("edges {e} and {f} crossing"),
                    "a simple polygon (no edge crosses or touches another but at their shared vertex)",
                ));
            }
        }
    }
    if n >= 3 {
        let twice_area: f64 = (0..n)
            .map(|e| {
                let (a, b) = edge(e);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        if twice_area <= 0.0 {
            return Err(error(
                field.into(),
                "a clockwise polygon",
                "counter-clockwise vertices (RVO2's solid obstacle): list them the other way round",
            ));
        }
    }
    Ok(())
}

/// (p - o) x (q - o).
fn cross(o: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
}

/// (p - o) . (q - o).
fn dot(o: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - o[0]) * (q[0] - o[0]) + (p[1] - o[1]) * (q[1] - o[1])
}

/// Whether segments a-b and c-d share a point (crossing, touching or overlapping).
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2, d3, d4) = (cross(c, d, a), cross(c, d, b), cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        cross(o, p, q) == 0.0
            && q[0] >= o[0].min(p[0])
            && q[0] <= o[0].max(p[0])
            && q[1] >= o[1].min(p[1])
            && q[1] <= o[1].max(p[1])
    };
    on(c, d, a) || on(c, d, b) || on(a, b, c) || on(a, b, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_polygons_are_refused_naming_the_polygon() {
        let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(check_polygons(&[square.clone(), vec![[2.0, 0.0], [2.0, 3.0]]], 100.0), Ok(()));
        for (polygons, message) in [
            (vec![vec![[0.0, 0.0]]], "obstacles[0] = 1 vertices is out of range"),
            (vec![square.clone(), vec![[0.0, 0.0], [f64::NAN, 1.0]]], "obstacles[1][1] = [NaN, 1.0]"),
            (vec![vec![[0.0, 0.0], [500.0, 0.0]]], "within +-100 m"),
            (vec![vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]], "edges 0 and 2 crossing"),
            (vec![square.iter().rev().copied().collect()], "a clockwise polygon"),
            (vec![vec![[0.0, 0.0], [0.0, 0.0]]], "an edge of zero length"),
            (vec![vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]]], "crossing"),
        ] {
            let e = check_polygons(&polygons, 100.0).unwrap_err().to_string();
            assert!(e.contains(message), "{polygons:?}: {e}");
        }
        let many = vec![vec![[0.0, 0.0], [1.0, 0.0]]; MAX_POLYGONS + 1];
        assert!(check_polygons(&many, 100.0).unwrap_err().to_string().contains("at most 64"));
    }
}
