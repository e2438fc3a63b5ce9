//! How a number is written into a results CSV cell (every results file is written through
//! `store::write_atomic`).

/// Formats an optional number for CSV (empty when absent).
pub fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// Formats a number for CSV: empty when it is not finite (no NaN or inf in a results file; e.g.
/// the minimum gap of an episode without humans).
pub fn num(x: f64) -> String {
    if x.is_finite() { x.to_string() } else { String::new() }
}
