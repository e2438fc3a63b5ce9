//! Spearman's rank correlation and its percentile bootstrap interval (pairs resampled), as the
//! validity report compares a learned estimator with the exact references.

use super::ranks::average_ranks;
use crate::rng::NoiseRng;

/// Spearman's rho: Pearson's correlation of the average ranks (scipy's `spearmanr`). None with
/// fewer than 2 pairs, unequal lengths, a non-finite value, or a constant side.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 || x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    pearson(&average_ranks(x).0, &average_ranks(y).0)
}

fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// A percentile bootstrap interval of Spearman's rho: `resamples` resamples of the pairs with
/// replacement drawn from `seed`, central `level`. Resamples whose rho is undefined (a constant
/// side) are left out; None when most are.
pub fn bootstrap_spearman_ci(
    x: &[f64],
    y: &[f64],
    resamples: usize,
    seed: u64,
    level: f64,
) -> Option<(f64, f64)> {
    spearman(x, y)?;
    if resamples == 0 || !(0.0..1.0).contains(&level) {
        return None;
    }
    let mut rng = NoiseRng::new(seed);
    let (mut xs, mut ys) = (vec![0.0; x.len()], vec![0.0; y.len()]);
    let mut rhos: Vec<f64> = (0..resamples)
        .filter_map(|_| {
            for i in 0..x.len() {
                let j = rng.below(x.len());
                xs[i] = x[j];
                ys[i] = y[j];
            }
            spearman(&xs, &ys)
        })
        .collect();
    if rhos.len() * 2 < resamples {
        return None;
    }
    rhos.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    Some((super::percentile(&rhos, 100.0 * tail), super::percentile(&rhos, 100.0 * (1.0 - tail))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_matches_scipy() {
        // scipy.stats.spearmanr([1, 2, 3, 4, 5], [5, 6, 7, 8, 7]) = 0.8207826816681233
        let rho = spearman(&[1.0, 2.0, 3.0, 4.0, 5.0], &[5.0, 6.0, 7.0, 8.0, 7.0]).unwrap();
        assert!((rho - 0.8207826816681233).abs() < 1e-12, "{rho}");
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]), Some(-1.0));
        assert_eq!(spearman(&[1.0, 1.0, 1.0], &[3.0, 2.0, 1.0]), None);
        assert_eq!(spearman(&[1.0], &[3.0]), None);
    }

    #[test]
    fn the_interval_holds_rho_and_is_reproducible() {
        let x: Vec<f64> = (0..60).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v + 20.0 * ((v * 1.7).sin())).collect();
        let rho = spearman(&x, &y).unwrap();
        let (lo, hi) = bootstrap_spearman_ci(&x, &y, 500, 7, 0.95).unwrap();
        assert!(lo <= rho && rho <= hi && lo < hi, "{lo} {rho} {hi}");
        assert_eq!(bootstrap_spearman_ci(&x, &y, 500, 7, 0.95), Some((lo, hi)));
    }
}
