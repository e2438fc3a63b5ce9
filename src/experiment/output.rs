//! Formatting of results files (written through `store::write_atomic`).

/// Formats an optional number for CSV (empty when absent).
pub fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}
