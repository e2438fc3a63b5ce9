//! Statistics for comparing policies: Shapiro-Wilk, Kruskal-Wallis, Dunn (Bonferroni, Holm),
//! Mann-Whitney U, and the KDE and quartiles of violin plots. Matched to scipy and
//! scikit-posthocs on shared/reference/stats. No bevy.

pub mod distributions;
pub mod kde;
pub mod nonparametric;
pub mod ranks;
pub mod report;
pub mod shapiro;

pub use kde::{gaussian_kde, linspace, percentile, scott_bandwidth};
pub use nonparametric::{Adjustment, KruskalResult, MannWhitneyResult, dunn, kruskal, mann_whitney};
pub use shapiro::{ShapiroResult, StatsError, shapiro};
