//! Violin plot pieces: Gaussian KDE with Scott's rule (scipy's `gaussian_kde`) and numpy's
//! linear percentiles.

/// Scott's bandwidth h = std(x, ddof = 1) * n^(-1/5).
pub fn scott_bandwidth(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    var.sqrt() * n.powf(-0.2)
}

/// The KDE of `x` at each grid point.
pub fn gaussian_kde(x: &[f64], grid: &[f64]) -> Vec<f64> {
    let h = scott_bandwidth(x);
    let norm = 1.0 / (x.len() as f64 * h * (2.0 * std::f64::consts::PI).sqrt());
    grid.iter()
        .map(|g| {
            norm * x
                .iter()
                .map(|xi| {
                    let z = (g - xi) / h;
                    (-0.5 * z * z).exp()
                })
                .sum::<f64>()
        })
        .collect()
}

/// numpy's `linspace(lo, hi, n)`.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let step = (hi - lo) / (n - 1) as f64;
    let mut v: Vec<f64> = (0..n).map(|i| lo + i as f64 * step).collect();
    v[n - 1] = hi;
    v
}

/// numpy's `percentile(x, q)` with method 'linear'.
pub fn percentile(x: &[f64], q: f64) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = (s.len() - 1) as f64 * q / 100.0;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    let frac = pos - lo as f64;
    // numpy's lerp: a + (b - a) * t, written to be exact at t = 1 when it matters.
    let (a, b) = (s[lo], s[hi]);
    if frac >= 0.5 { b - (b - a) * (1.0 - frac) } else { a + (b - a) * frac }
}
