//! Paired (blocked) tests: every policy runs the same seeds, so a seed is a block. Friedman's
//! chi-square with Kendall's W and its post hoc tests (Nemenyi, Conover), the Wilcoxon
//! signed-rank test with the matched-pairs rank-biserial correlation, a bootstrap interval of the
//! median paired difference, and Cliff's delta for unpaired groups. Matched to scipy 1.17 and
//! scikit-posthocs 0.17 (tests/data/stats).

use super::distributions::{chi2_sf, normal_sf, student_t_sf, studentized_range_sf};
use super::nonparametric::{Adjustment, adjusted, pairwise};
use super::ranks::average_ranks;
use super::shapiro::StatsError;
use crate::rng::NoiseRng;

/// Friedman's test over blocks (rows) x treatments (columns).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FriedmanResult {
    /// The tie-corrected chi-square (`scipy.stats.friedmanchisquare`).
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub statistic: f64,
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub p: f64,
    pub df: usize,
    /// Kendall's coefficient of concordance, statistic / (n (k - 1)): 0 = no agreement between
    /// blocks on the treatments' order, 1 = every block orders them the same.
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub kendall_w: f64,
}

/// Checks a block design: at least `min_k` treatments and one block, every row as long, all
/// values finite.
fn check_rows(rows: &[Vec<f64>], min_k: usize, what: &str) -> Result<usize, StatsError> {
    let k = rows.first().map_or(0, Vec::len);
    if k < min_k {
        return Err(StatsError::TooFew { what: format!("{what}: treatments (columns)"), n: k, min: min_k });
    }
    if rows.is_empty() {
        return Err(StatsError::TooFew { what: format!("{what}: blocks (rows)"), n: 0, min: 1 });
    }
    if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != k) {
        return Err(StatsError::Invalid(format!(
            "{what}: block {i} has {} values, the first has {k}: every block needs every treatment",
            row.len()
        )));
    }
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err(StatsError::Invalid(format!("{what}: a value is not a finite number")));
    }
    Ok(k)
}

/// Within-block ranks (ties averaged) and Σ(t³ - t) over every block's ties.
fn block_ranks(rows: &[Vec<f64>]) -> (Vec<Vec<f64>>, f64) {
    let mut ties = 0.0;
    let ranks = rows
        .iter()
        .map(|row| {
            let (r, t) = average_ranks(row);
            ties += t;
            r
        })
        .collect();
    (ranks, ties)
}

/// Each treatment's rank sum over the blocks.
fn rank_sums(ranks: &[Vec<f64>], k: usize) -> Vec<f64> {
    (0..k).map(|j| ranks.iter().map(|r| r[j]).sum()).collect()
}

/// `scipy.stats.friedmanchisquare(*columns)` and Kendall's W. Needs k >= 3 (as scipy).
pub fn friedman(rows: &[Vec<f64>]) -> Result<FriedmanResult, StatsError> {
    let k = check_rows(rows, 3, "Friedman")?;
    let n = rows.len() as f64;
    let kf = k as f64;
    let (ranks, ties) = block_ranks(rows);
    let ssbn: f64 = rank_sums(&ranks, k).iter().map(|r| r * r).sum();
    let c = 1.0 - ties / (kf * (kf * kf - 1.0) * n);
    if c <= 0.0 {
        return Err(StatsError::Invalid(
            "Friedman: every block ties all its treatments; the test is undefined".into(),
        ));
    }
    let statistic = (12.0 / (n * kf * (kf + 1.0)) * ssbn - 3.0 * n * (kf + 1.0)) / c;
    Ok(FriedmanResult {
        statistic,
        p: chi2_sf(statistic, kf - 1.0),
        df: k - 1,
        kendall_w: statistic / (n * (kf - 1.0)),
    })
}

/// `scikit_posthocs.posthoc_nemenyi_friedman(rows)`: k x k p-values, diagonal 1.
pub fn nemenyi_friedman(rows: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, StatsError> {
    let k = check_rows(rows, 2, "Nemenyi")?;
    let n = rows.len() as f64;
    let kf = k as f64;
    let (ranks, _) = block_ranks(rows);
    let mean: Vec<f64> = rank_sums(&ranks, k).iter().map(|s| s / n).collect();
    let scale = (kf * (kf + 1.0) / (6.0 * n)).sqrt();
    Ok(pairwise(k, |i, j| studentized_range_sf((mean[i] - mean[j]).abs() / scale * 2f64.sqrt(), k)))
}

/// `scikit_posthocs.posthoc_conover_friedman(rows, p_adjust)`: k x k p-values, diagonal 1.
pub fn conover_friedman(rows: &[Vec<f64>], adjustment: Adjustment) -> Result<Vec<Vec<f64>>, StatsError> {
    let k = check_rows(rows, 2, "Conover")?;
    let n = rows.len() as f64;
    let kf = k as f64;
    let (ranks, _) = block_ranks(rows);
    let sums = rank_sums(&ranks, k);
    let a1: f64 = ranks.iter().flatten().map(|r| r * r).sum();
    let s2 = 1.0 / (kf - 1.0) * (a1 - kf * n * (kf + 1.0).powi(2) / 4.0);
    let t2 = 1.0 / s2 * sums.iter().map(|r| (r - n * (kf + 1.0) / 2.0).powi(2)).sum::<f64>();
    let df = n * kf - kf - n + 1.0;
    let a = s2 * (2.0 * n * (kf - 1.0)) / df;
    let b = 1.0 - t2 / (n * (kf - 1.0));
    if !(a > 0.0 && b > 0.0 && df > 0.0) {
        return Err(StatsError::Invalid(
            "Conover: the blocks' ranks leave no variance (all tied, or too few blocks)".into(),
        ));
    }
    let raw = pairwise(k, |i, j| 2.0 * student_t_sf((sums[i] - sums[j]).abs() / a.sqrt() / b.sqrt(), df));
    Ok(adjusted(&raw, adjustment))
}

/// How the Wilcoxon test treats zero differences (scipy's `zero_method`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ZeroMethod {
    /// Drop them (Wilcoxon's).
    #[default]
    Wilcox,
    /// Rank them, then leave their ranks out of both sums (Pratt's).
    Pratt,
    /// Rank them and split their ranks between the two sums.
    Zsplit,
}

impl ZeroMethod {
    pub const NAMES: [&'static str; 3] = ["wilcox", "pratt", "zsplit"];

    pub fn parse(s: &str) -> Option<Self> {
        Self::NAMES.iter().position(|&n| n == s).map(|i| [Self::Wilcox, Self::Pratt, Self::Zsplit][i])
    }

    /// As `--zero-method` and the JSON spell it.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// How the p-value is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WilcoxonMethod {
    /// scipy's `method="auto"`: exact for n <= 50 without ties or zeros; with them, every sign
    /// assignment for n <= 13 (scipy's permutation test, exhaustive there); else the normal
    /// approximation.
    #[default]
    Auto,
    /// The normal approximation (scipy's `"approx"` / `"asymptotic"`), no continuity correction.
    Approx,
}

/// A two-sided Wilcoxon signed-rank test of x - y.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WilcoxonResult {
    /// min(T+, T-).
    pub statistic: f64,
    pub p: f64,
    /// The matched-pairs rank-biserial correlation (T+ - T-) / (T+ + T-), zeros' ranks left out:
    /// +1 = every x above its y, -1 = every x below.
    pub rank_biserial: f64,
    /// Pairs whose difference is zero.
    pub zeros: usize,
}

/// T+ and T- (without the zeros' ranks), the zeros' rank sum, and the tie term of the normal
/// approximation's variance, for differences `d`.
struct SignedRanks {
    plus: f64,
    minus: f64,
    zero_ranks: f64,
    count: f64,
    zeros: f64,
    ties: f64,
    has_ties: bool,
}

fn signed_ranks(d: &[f64], zero_method: ZeroMethod) -> SignedRanks {
    let kept: Vec<f64> = if zero_method == ZeroMethod::Wilcox {
        d.iter().copied().filter(|&v| v != 0.0).collect()
    } else {
        d.to_vec()
    };
    let magnitudes: Vec<f64> = kept.iter().map(|v| v.abs()).collect();
    let (ranks, _) = average_ranks(&magnitudes);
    let (mut plus, mut minus, mut zero_ranks) = (0.0, 0.0, 0.0);
    for (v, r) in kept.iter().zip(&ranks) {
        if *v > 0.0 {
            plus += r;
        } else if *v < 0.0 {
            minus += r;
        } else {
            zero_ranks += r;
        }
    }
    // Tie groups among the magnitudes; Pratt leaves the zeros' group out of the correction.
    let mut sorted = magnitudes.clone();
    sorted.sort_by(f64::total_cmp);
    let (mut ties, mut has_ties, mut i) = (0.0, false, 0);
    while i < sorted.len() {
        let mut j = i + 1;
        while j < sorted.len() && sorted[j] == sorted[i] {
            j += 1;
        }
        let t = (j - i) as f64;
        has_ties |= j - i > 1;
        if !(zero_method == ZeroMethod::Pratt && sorted[i] == 0.0) {
            ties += t * t * t - t;
        }
        i = j;
    }
    let zeros = kept.iter().filter(|&&v| v == 0.0).count() as f64;
    SignedRanks { plus, minus, zero_ranks, count: kept.len() as f64, zeros, ties, has_ties }
}

/// `scipy.stats.wilcoxon(x, y, zero_method, correction=False, alternative="two-sided", method)`.
pub fn wilcoxon(
    x: &[f64],
    y: &[f64],
    zero_method: ZeroMethod,
    method: WilcoxonMethod,
) -> Result<WilcoxonResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::Invalid(format!(
            "Wilcoxon: x has {} values and y {}: the test needs pairs",
            x.len(),
            y.len()
        )));
    }
    if x.is_empty() {
        return Err(StatsError::TooFew { what: "Wilcoxon: pairs".into(), n: 0, min: 1 });
    }
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    if d.iter().any(|v| !v.is_finite()) {
        return Err(StatsError::Invalid("Wilcoxon: a value is not a finite number".into()));
    }
    let s = signed_ranks(&d, zero_method);
    let zeros = d.iter().filter(|&&v| v == 0.0).count();
    // Identical samples: no evidence of a difference. scipy gives W = 0 and p = 1; the
    // rank-biserial correlation of no signed ranks is 0.
    if s.plus + s.minus == 0.0 {
        return Ok(WilcoxonResult { statistic: 0.0, p: 1.0, rank_biserial: 0.0, zeros });
    }
    let (mut t_plus, mut t_minus) = (s.plus, s.minus);
    if zero_method == ZeroMethod::Zsplit {
        t_plus += s.zero_ranks / 2.0;
        t_minus += s.zero_ranks / 2.0;
    }
    let statistic = t_plus.min(t_minus);
    let rank_biserial = (s.plus - s.minus) / (s.plus + s.minus);
    let approx = || {
        let n = s.count;
        let (mut mean, mut var) = (n * (n + 1.0) * 0.25, n * (n + 1.0) * (2.0 * n + 1.0));
        if zero_method == ZeroMethod::Pratt {
            let z0 = s.zeros;
            mean -= z0 * (z0 + 1.0) * 0.25;
            var -= z0 * (z0 + 1.0) * (2.0 * z0 + 1.0);
        }
        let se = ((var - s.ties / 2.0) / 24.0).sqrt();
        let z = (t_plus - mean) / se;
        (2.0 * normal_sf(z.abs())).min(1.0)
    };
    let p = match method {
        WilcoxonMethod::Approx => approx(),
        WilcoxonMethod::Auto if d.len() > 50 => approx(),
        WilcoxonMethod::Auto if !s.has_ties && zeros == 0 => exact_p(s.count as usize, t_plus),
        WilcoxonMethod::Auto if d.len() <= 13 => sign_flip_p(&d, zero_method, t_plus),
        WilcoxonMethod::Auto => approx(),
    };
    Ok(WilcoxonResult { statistic, p, rank_biserial, zeros })
}

/// The exact two-sided p of T+ = `t` among n untied ranks: 2 min(P(T <= t), P(T >= t)), capped.
fn exact_p(n: usize, t: f64) -> f64 {
    // counts[s] = the number of subsets of {1..n} whose ranks sum to s.
    let max = n * (n + 1) / 2;
    let mut counts = vec![0f64; max + 1];
    counts[0] = 1.0;
    for r in 1..=n {
        for s in (r..=max).rev() {
            counts[s] += counts[s - r];
        }
    }
    let total = 2f64.powi(n as i32);
    let pmf: Vec<f64> = counts.iter().map(|c| c / total).collect();
    let mean = n as f64 * (n as f64 + 1.0) / 4.0;
    // scipy sums the shorter tail and takes the complement for the other, as here.
    let cdf = |k: i64| -> f64 {
        if k < 0 {
            return 0.0;
        }
        if (k as f64) <= mean {
            pmf[..=(k as usize).min(max)].iter().sum()
        } else {
            1.0 - sf_raw(&pmf, k + 1)
        }
    };
    let sf = |k: i64| -> f64 { if (k as f64) <= mean { sf_raw(&pmf, k) } else { 1.0 - cdf(k - 1) } };
    let p = 2.0 * sf(t.floor() as i64).min(cdf(t.ceil() as i64));
    p.clamp(0.0, 1.0)
}

fn sf_raw(pmf: &[f64], k: i64) -> f64 {
    if k <= 0 {
        return 1.0;
    }
    pmf.get(k as usize..).map_or(0.0, |tail| tail.iter().sum())
}

/// scipy's permutation test of T+ over every sign assignment of `d` (exhaustive for n <= 13):
/// 2 min(share <= observed, share >= observed), with its relative tolerance of 1e-14.
fn sign_flip_p(d: &[f64], zero_method: ZeroMethod, observed: f64) -> f64 {
    let n = d.len();
    let gamma = (1e-14 * observed).abs();
    let (mut less, mut greater) = (0usize, 0usize);
    let total = 1usize << n;
    let mut flipped = d.to_vec();
    for mask in 0..total {
        for (i, v) in flipped.iter_mut().enumerate() {
            *v = if mask >> i & 1 == 1 { -d[i] } else { d[i] };
        }
        let s = signed_ranks(&flipped, zero_method);
        let t = if zero_method == ZeroMethod::Zsplit { s.plus + s.zero_ranks / 2.0 } else { s.plus };
        less += usize::from(t <= observed + gamma);
        greater += usize::from(t >= observed - gamma);
    }
    (2.0 * (less.min(greater) as f64) / total as f64).min(1.0)
}

/// A percentile bootstrap confidence interval of the median of `d` (the paired differences):
/// `resamples` resamples with replacement drawn from `seed`, central `level` (e.g. 0.95).
pub fn bootstrap_median_ci(d: &[f64], resamples: usize, seed: u64, level: f64) -> Option<(f64, f64)> {
    if d.is_empty() || resamples == 0 || !(0.0..1.0).contains(&level) || d.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // Each resample draws n indices into `d` and takes the median of those values. The values are
    // drawn as their places in sorted order (u32s, which select faster than f64s): the median place
    // names the same value, bit for bit. `bench --only stats` measures 10^6 rows.
    let n = d.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| d[a].total_cmp(&d[b]));
    let mut place = vec![0u32; n];
    for (p, &i) in order.iter().enumerate() {
        place[i] = p as u32;
    }
    let mut rng = NoiseRng::new(seed);
    let mut sample = vec![0u32; n];
    let mut medians: Vec<f64> = (0..resamples)
        .map(|_| {
            for v in sample.iter_mut() {
                *v = place[rng.below(n)];
            }
            let (below, &mut upper, _) = sample.select_nth_unstable(n / 2);
            let upper = d[order[upper as usize]];
            if n % 2 == 1 {
                upper
            } else {
                let lower = d[order[*below.iter().max().expect("n >= 2") as usize]];
                (lower + upper) / 2.0
            }
        })
        .collect();
    medians.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    Some((super::percentile(&medians, 100.0 * tail), super::percentile(&medians, 100.0 * (1.0 - tail))))
}

/// The median (sorts `x`).
pub fn median(x: &mut [f64]) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 { x[n / 2] } else { (x[n / 2 - 1] + x[n / 2]) / 2.0 }
}

/// Cliff's delta of two unpaired groups: P(x > y) - P(x < y) over all pairs, in [-1, 1].
pub fn cliffs_delta(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let mut sorted = y.to_vec();
    sorted.sort_by(f64::total_cmp);
    // For each x: how many y are below and above it (binary search, O((n + m) log m)).
    let mut score = 0i64;
    for &v in x {
        let below = sorted.partition_point(|&w| w < v) as i64;
        let above = (sorted.len() - sorted.partition_point(|&w| w <= v)) as i64;
        score += below - above;
    }
    Some(score as f64 / (x.len() * y.len()) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bootstrap_by_sorted_places_gives_a_sorted_resample_s_medians_bit_for_bit() {
        // The plain bootstrap: copy each resample, sort it, take its median.
        let plain = |d: &[f64], resamples: usize, seed: u64, level: f64| {
            let mut rng = NoiseRng::new(seed);
            let mut medians: Vec<f64> = (0..resamples)
                .map(|_| median(&mut (0..d.len()).map(|_| d[rng.below(d.len())]).collect::<Vec<_>>()))
                .collect();
            medians.sort_by(f64::total_cmp);
            let tail = (1.0 - level) / 2.0;
            (
                crate::stats::percentile(&medians, 100.0 * tail),
                crate::stats::percentile(&medians, 100.0 * (1.0 - tail)),
            )
        };
        let mut rng = NoiseRng::new(11);
        for n in [1usize, 2, 3, 10, 101, 400] {
            // Ties too: values on a coarse grid.
            let d: Vec<f64> = (0..n).map(|_| (rng.normal() * 4.0).round() / 4.0).collect();
            assert_eq!(bootstrap_median_ci(&d, 300, 5, 0.95), Some(plain(&d, 300, 5, 0.95)), "n = {n}");
        }
    }

    #[test]
    fn cliffs_delta_counts_dominance() {
        assert_eq!(cliffs_delta(&[3.0, 4.0], &[1.0, 2.0]), Some(1.0));
        assert_eq!(cliffs_delta(&[1.0, 2.0], &[3.0, 4.0]), Some(-1.0));
        assert_eq!(cliffs_delta(&[1.0, 2.0], &[1.0, 2.0]), Some(0.0));
        assert_eq!(cliffs_delta(&[2.0], &[1.0, 2.0, 3.0]), Some(0.0));
        assert_eq!(cliffs_delta(&[], &[1.0]), None);
    }

    #[test]
    fn the_bootstrap_interval_brackets_the_median_and_is_seeded() {
        let d: Vec<f64> = (0..200).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
        let (lo, hi) = bootstrap_median_ci(&d, 2000, 7, 0.95).unwrap();
        let m = median(&mut d.clone());
        assert!(lo <= m && m <= hi && lo < hi, "{lo} {m} {hi}");
        assert_eq!(bootstrap_median_ci(&d, 2000, 7, 0.95), Some((lo, hi)));
        assert_eq!(bootstrap_median_ci(&[], 10, 1, 0.95), None);
        assert_eq!(bootstrap_median_ci(&[1.0, f64::NAN], 10, 1, 0.95), None);
    }

    #[test]
    fn bad_designs_are_refused() {
        assert!(friedman(&[vec![1.0, 2.0]]).is_err(), "k = 2");
        assert!(friedman(&[]).is_err());
        assert!(friedman(&[vec![1.0, 2.0, 3.0], vec![1.0, 2.0]]).is_err(), "a block missing a treatment");
        assert!(friedman(&[vec![1.0, 1.0, 1.0], vec![2.0, 2.0, 2.0]]).is_err(), "all tied");
        assert!(friedman(&[vec![1.0, f64::NAN, 3.0]]).is_err());
        assert!(wilcoxon(&[1.0], &[1.0, 2.0], ZeroMethod::Wilcox, WilcoxonMethod::Auto).is_err());
        assert!(wilcoxon(&[], &[], ZeroMethod::Wilcox, WilcoxonMethod::Auto).is_err());
        // Identical samples are no design error: no evidence of a difference (W = 0, p = 1, r = 0).
        let same = wilcoxon(&[1.0, 2.0], &[1.0, 2.0], ZeroMethod::Wilcox, WilcoxonMethod::Auto).unwrap();
        assert_eq!((same.statistic, same.p, same.rank_biserial, same.zeros), (0.0, 1.0, 0.0, 2));
    }

    #[test]
    fn small_tied_samples_use_every_sign_assignment() {
        // scipy 1.17: wilcoxon([1, 2, 2, 3, -1], [0] * 5) = (1.5, 0.1875); with a sixth pair of
        // difference 0: zsplit (3.0, 0.1875), pratt (2.5, 0.1875), wilcox (1.5, 0.1875).
        let x = [1.0, 2.0, 2.0, 3.0, -1.0, 0.0];
        let cases = [
            (&x[..5], ZeroMethod::Wilcox, 1.5),
            (&x[..], ZeroMethod::Zsplit, 3.0),
            (&x[..], ZeroMethod::Pratt, 2.5),
            (&x[..], ZeroMethod::Wilcox, 1.5),
        ];
        for (x, zero_method, statistic) in cases {
            let r = wilcoxon(x, &vec![0.0; x.len()], zero_method, WilcoxonMethod::Auto).unwrap();
            assert_eq!(r.statistic, statistic, "{zero_method:?}");
            assert!((r.p - 0.1875).abs() < 1e-12, "{zero_method:?}: {}", r.p);
        }
    }
}
