//! Confidence intervals of a rate and of a mean (the trade-off curve's error bars).

use super::distributions::normal_quantile;

/// The Wilson score interval of `successes` out of `n` at `level` (e.g. 0.95); none for n = 0.
/// Unlike the normal approximation, it stays inside [0, 1] at rates of 0 or 1.
pub fn wilson(successes: usize, n: usize, level: f64) -> Option<(f64, f64)> {
    if n == 0 || successes > n {
        return None;
    }
    let z = normal_quantile(0.5 + level / 2.0);
    let (n, p) = (n as f64, successes as f64 / n as f64);
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    // At a rate of 0 or 1 the end is the rate itself (the formula's rounding leaves 1e-17).
    let low = if successes == 0 { 0.0 } else { (centre - half).max(0.0) };
    let high = if successes as f64 == n { 1.0 } else { (centre + half).min(1.0) };
    Some((low, high))
}

/// The mean of `x` and its normal-approximation interval at `level` (mean +- z s / sqrt(n), s
/// the sample standard deviation); none for an empty or non-finite sample, the interval the
/// point itself for one value.
pub fn mean_interval(x: &[f64], level: f64) -> Option<(f64, f64, f64)> {
    if x.is_empty() || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    if x.len() == 1 {
        return Some((mean, mean, mean));
    }
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let half = normal_quantile(0.5 + level / 2.0) * (var / n).sqrt();
    Some((mean, mean - half, mean + half))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_its_textbook_values() {
        // statsmodels.stats.proportion.proportion_confint(95, 100, method="wilson")
        let (lo, hi) = wilson(95, 100, 0.95).unwrap();
        assert!((lo - 0.888_250).abs() < 1e-5 && (hi - 0.978_456).abs() < 1e-5, "{lo} {hi}");
        let (lo, hi) = wilson(0, 20, 0.95).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - 0.161_125).abs() < 1e-5, "{hi}");
        assert_eq!(wilson(1, 0, 0.95), None);
    }

    #[test]
    fn the_mean_interval_is_z_standard_errors_wide() {
        let (m, lo, hi) = mean_interval(&[1.0, 2.0, 3.0, 4.0], 0.95).unwrap();
        assert_eq!(m, 2.5);
        let half = 1.959_964 * (1.666_666_7f64 / 4.0).sqrt();
        assert!((hi - m - half).abs() < 1e-5 && (m - lo - half).abs() < 1e-5);
        assert_eq!(mean_interval(&[], 0.95), None);
        assert_eq!(mean_interval(&[f64::NAN], 0.95), None);
    }
}
