//! Kruskal-Wallis (scipy), Dunn's post-hoc test (scikit-posthocs) and Mann-Whitney U (scipy).

use serde::Serialize;

use super::distributions::{chi2_sf, normal_sf};
use super::ranks::average_ranks;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct KruskalResult {
    /// Tie-corrected H (NaN when every value is the same, as scipy).
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub h: f64,
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub p: f64,
    pub df: usize,
}

fn pooled(groups: &[Vec<f64>]) -> Vec<f64> {
    groups.iter().flatten().copied().collect()
}

/// `scipy.stats.kruskal(*groups)`.
pub fn kruskal(groups: &[Vec<f64>]) -> KruskalResult {
    let all = pooled(groups);
    let n = all.len() as f64;
    let (ranks, tie_sum) = average_ranks(&all);
    let mut offset = 0;
    let mut sum = 0.0;
    for g in groups {
        let r: f64 = ranks[offset..offset + g.len()].iter().sum();
        sum += r * r / g.len() as f64;
        offset += g.len();
    }
    let h0 = 12.0 / (n * (n + 1.0)) * sum - 3.0 * (n + 1.0);
    let c = 1.0 - tie_sum / (n * n * n - n);
    let df = groups.len().saturating_sub(1);
    if c == 0.0 {
        return KruskalResult { h: f64::NAN, p: f64::NAN, df };
    }
    let h = h0 / c;
    KruskalResult { h, p: chi2_sf(h, df as f64), df }
}

/// How Dunn's p-values are adjusted for the m = k(k-1)/2 comparisons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Adjustment {
    None,
    Bonferroni,
    Holm,
}

/// Dunn's test: the k x k matrix of two-sided p-values (diagonal 1), adjusted.
pub fn dunn(groups: &[Vec<f64>], adjustment: Adjustment) -> Vec<Vec<f64>> {
    let k = groups.len();
    let all = pooled(groups);
    let n = all.len() as f64;
    let (ranks, tie_sum) = average_ranks(&all);
    let mut mean_ranks = Vec::with_capacity(k);
    let mut offset = 0;
    for g in groups {
        mean_ranks.push(ranks[offset..offset + g.len()].iter().sum::<f64>() / g.len() as f64);
        offset += g.len();
    }
    let tie_term = tie_sum / (12.0 * (n - 1.0));
    let raw = pairwise(k, |i, j| {
        let (ni, nj) = (groups[i].len() as f64, groups[j].len() as f64);
        let z = (mean_ranks[i] - mean_ranks[j]).abs()
            / ((n * (n + 1.0) / 12.0 - tie_term) * (1.0 / ni + 1.0 / nj)).sqrt();
        2.0 * normal_sf(z)
    });
    adjusted(&raw, adjustment)
}

/// A k x k matrix, diagonal 1, with `p(i, j)` above and mirrored below.
pub(crate) fn pairwise(k: usize, p: impl Fn(usize, usize) -> f64) -> Vec<Vec<f64>> {
    let upper: Vec<Vec<f64>> =
        (0..k).map(|i| (0..k).map(|j| if j > i { p(i, j) } else { 1.0 }).collect()).collect();
    (0..k).map(|i| (0..k).map(|j| if j < i { upper[j][i] } else { upper[i][j] }).collect()).collect()
}

/// The upper triangle adjusted as statsmodels' `multipletests` (row-major order), mirrored.
pub(crate) fn adjusted(m: &[Vec<f64>], adjustment: Adjustment) -> Vec<Vec<f64>> {
    let k = m.len();
    let pairs: Vec<(usize, usize)> = (0..k).flat_map(|i| (i + 1..k).map(move |j| (i, j))).collect();
    let upper: Vec<f64> = pairs.iter().map(|&(i, j)| m[i][j]).collect();
    let mut out = m.to_vec();
    for (&(i, j), p) in pairs.iter().zip(adjust(&upper, adjustment)) {
        out[i][j] = p;
        out[j][i] = p;
    }
    out
}

/// statsmodels' `multipletests` for Bonferroni and Holm.
pub fn adjust(p: &[f64], adjustment: Adjustment) -> Vec<f64> {
    let m = p.len() as f64;
    match adjustment {
        Adjustment::None => p.to_vec(),
        Adjustment::Bonferroni => p.iter().map(|&x| (x * m).min(1.0)).collect(),
        Adjustment::Holm => {
            let mut order: Vec<usize> = (0..p.len()).collect();
            order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
            let mut out = vec![0.0; p.len()];
            let mut running = 0.0f64;
            for (l, &i) in order.iter().enumerate() {
                running = running.max((m - l as f64) * p[i]);
                out[i] = running.min(1.0);
            }
            out
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MannWhitneyResult {
    /// U of the first sample.
    pub u1: f64,
    pub p: f64,
    pub exact: bool,
}

/// `scipy.stats.mannwhitneyu(x, y)` (two-sided, method 'auto', continuity correction).
pub fn mann_whitney(x: &[f64], y: &[f64]) -> MannWhitneyResult {
    let (n1, n2) = (x.len(), y.len());
    let all: Vec<f64> = x.iter().chain(y).copied().collect();
    let (ranks, tie_sum) = average_ranks(&all);
    let r1: f64 = ranks[..n1].iter().sum();
    let (f1, f2) = (n1 as f64, n2 as f64);
    let u1 = r1 - f1 * (f1 + 1.0) / 2.0;
    let u2 = f1 * f2 - u1;
    let u = u1.max(u2);
    // scipy 1.17: asymptotic when both samples exceed 8 or there are ties; otherwise exact.
    let exact = !(n1 > 8 && n2 > 8) && tie_sum == 0.0;
    let p = if exact {
        2.0 * exact_sf(u.round() as usize, n1.min(n2), n1.max(n2))
    } else {
        let n = f1 + f2;
        let sigma = (f1 * f2 / 12.0 * ((n + 1.0) - tie_sum / (n * (n - 1.0)))).sqrt();
        let z = (u - f1 * f2 / 2.0 - 0.5) / sigma;
        2.0 * normal_sf(z)
    };
    MannWhitneyResult { u1, p: p.clamp(0.0, 1.0), exact }
}

/// P(U >= u) under the null for samples of sizes m <= n without ties: the number of ways to
/// reach each U, by dynamic programming over the m-subsets of m + n ranks.
fn exact_sf(u: usize, m: usize, n: usize) -> f64 {
    let max_u = m * n;
    // counts[j][s]: subsets of size j of the items seen so far with U-contribution s.
    let mut counts = vec![vec![0f64; max_u + 1]; m + 1];
    counts[0][0] = 1.0;
    for item in 0..m + n {
        // Placing the j-th chosen element at position `item` adds (item - j) to U.
        for j in (1..=m.min(item + 1)).rev() {
            let add = item + 1 - j;
            if add > n {
                continue;
            }
            for s in (add..=max_u).rev() {
                counts[j][s] += counts[j - 1][s - add];
            }
        }
    }
    let total: f64 = counts[m].iter().sum();
    counts[m][u.min(max_u)..].iter().sum::<f64>() / total
}
