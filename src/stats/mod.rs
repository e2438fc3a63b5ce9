//! Statistics for comparing policies: Shapiro-Wilk, Kruskal-Wallis, Dunn (Bonferroni, Holm),
//! Mann-Whitney U, the paired tests (Friedman, Nemenyi, Conover, Wilcoxon signed-rank, effect
//! sizes), and the KDE and quartiles of violin plots. Matched to scipy and
//! scikit-posthocs on shared/reference/stats. No bevy.

pub mod correlation;
pub mod distributions;
pub mod intervals;
pub mod json;
pub mod kde;
pub mod nonparametric;
pub mod paired;
pub mod ranks;
pub mod report;
pub mod shapiro;

pub use correlation::{bootstrap_spearman_ci, spearman};
pub use intervals::{mean_interval, wilson};
pub use kde::{gaussian_kde, linspace, percentile, scott_bandwidth};
pub use nonparametric::{Adjustment, KruskalResult, MannWhitneyResult, dunn, kruskal, mann_whitney};
pub use paired::{
    FriedmanResult, WilcoxonMethod, WilcoxonResult, ZeroMethod, bootstrap_median_ci, cliffs_delta,
    conover_friedman, friedman, nemenyi_friedman, wilcoxon,
};
pub use shapiro::{ShapiroResult, StatsError, shapiro};
