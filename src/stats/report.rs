//! `empowernav stats`: the three tests on any CSV, grouped by one column.

use std::collections::HashMap;

use serde::Serialize;

use crate::input::csv::{Csv, CsvError};

use super::{Adjustment, KruskalResult, ShapiroResult, dunn, kruskal, shapiro};

/// A column's values split by group, groups in order of first appearance.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupedData {
    pub names: Vec<String>,
    pub groups: Vec<Vec<f64>>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StatsInputError {
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error("line {line}: column `{column}` holds `{value}`, which is not a number")]
    NotANumber { line: u64, column: String, value: String },
    #[error(
        "line {line}: column `{column}` holds {value}; allowed values within ±{MAX_MAGNITUDE:e} (their differences must not overflow)"
    )]
    TooLarge { line: u64, column: String, value: String },
    #[error("group `{group}` has {n} values; each group needs at least 3")]
    TooFew { group: String, n: usize },
    #[error("fewer than 2 groups in column `{0}`; the tests compare groups")]
    OneGroup(String),
    #[error("no row has {0}: check the --where column and value (cells must match exactly)")]
    NoRowsWhere(String),
    #[error(
        "every value of `{column}` is {value}: rank tests cannot compare groups without differences (scipy refuses this too)"
    )]
    AllEqual { column: String, value: f64 },
}

/// The largest magnitude a value may have: differences and sums of squares of values up to this
/// stay finite in f64 (1e150² = 1e300).
pub const MAX_MAGNITUDE: f64 = 1e150;

/// Rows kept by `column = value` conditions (all must hold), as `stats --where` names them.
pub type RowFilter = [(String, String)];

/// `a = x and b = y`, for messages.
fn describe(filter: &RowFilter) -> String {
    filter.iter().map(|(c, v)| format!("{c} = {v}")).collect::<Vec<_>>().join(" and ")
}

/// Calls `f(line, cells of the named columns)` for each row of `text` that passes `filter`.
fn each_row(
    text: &str,
    names: &[&str],
    filter: &RowFilter,
    mut f: impl FnMut(u64, Vec<&str>) -> Result<(), StatsInputError>,
) -> Result<(), StatsInputError> {
    let mut csv = Csv::new(text)?;
    let found = names.iter().map(|&name| csv.column(name)).collect::<Result<Vec<_>, _>>()?;
    let conditions: Vec<(usize, &str)> =
        filter.iter().map(|(c, v)| csv.column(c).map(|i| (i, v.as_str()))).collect::<Result<_, _>>()?;
    csv.rows(|line, row| {
        if conditions.iter().all(|&(i, v)| row.get(i) == Some(v)) {
            f(line, found.iter().map(|&i| row.get(i).unwrap_or("")).collect())
        } else {
            Ok(())
        }
    })
}

/// A cell as a value: a finite number within ±[`MAX_MAGNITUDE`], or an error naming the line.
fn value_of(line: u64, column: &str, raw: &str) -> Result<f64, StatsInputError> {
    let v: f64 = raw
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| StatsInputError::NotANumber { line, column: column.into(), value: raw.into() })?;
    if v.abs() > MAX_MAGNITUDE {
        return Err(StatsInputError::TooLarge { line, column: column.into(), value: raw.into() });
    }
    Ok(v)
}

/// The index of `name` among `names` (appended where new), by a map: a lookup per row stays
/// O(1) however many groups or blocks there are.
fn index_of(names: &mut Vec<String>, index: &mut HashMap<String, usize>, name: &str) -> (usize, bool) {
    match index.get(name) {
        Some(&k) => (k, false),
        None => {
            names.push(name.to_string());
            index.insert(name.to_string(), names.len() - 1);
            (names.len() - 1, true)
        }
    }
}

impl GroupedData {
    pub fn from_csv(text: &str, group: &str, value: &str) -> Result<Self, StatsInputError> {
        Self::from_csv_where(text, group, value, &[])
    }

    /// [`Self::from_csv`] over the rows that pass `filter`.
    pub fn from_csv_where(
        text: &str,
        group: &str,
        value: &str,
        filter: &RowFilter,
    ) -> Result<Self, StatsInputError> {
        let mut data = GroupedData { names: Vec::new(), groups: Vec::new() };
        let mut index = HashMap::new();
        each_row(text, &[group, value], filter, |line, cells| {
            let v = value_of(line, value, cells[1])?;
            let (k, new) = index_of(&mut data.names, &mut index, cells[0]);
            if new {
                data.groups.push(Vec::new());
            }
            data.groups[k].push(v);
            Ok(())
        })?;
        if data.names.is_empty() && !filter.is_empty() {
            return Err(StatsInputError::NoRowsWhere(describe(filter)));
        }
        if data.names.len() < 2 {
            return Err(StatsInputError::OneGroup(group.into()));
        }
        for (name, g) in data.names.iter().zip(&data.groups) {
            if g.len() < 3 {
                return Err(StatsInputError::TooFew { group: name.clone(), n: g.len() });
            }
        }
        let first = data.groups[0][0];
        if data.groups.iter().flatten().all(|&v| v == first) {
            return Err(StatsInputError::AllEqual { column: value.into(), value: first });
        }
        Ok(data)
    }
}

/// Dunn's p-values for one adjustment, rows and columns in `groups` order.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DunnMatrix {
    pub groups: Vec<String>,
    #[serde(deserialize_with = "super::json::nan_if_null_matrix")]
    pub p: Vec<Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DunnReport {
    pub none: DunnMatrix,
    pub bonferroni: DunnMatrix,
    pub holm: DunnMatrix,
}

/// Shapiro-Wilk per group, Kruskal-Wallis across groups, Dunn's post-hoc test.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct StatsReport {
    pub shapiro: std::collections::BTreeMap<String, ShapiroResult>,
    /// Group names in order of first appearance.
    pub groups: Vec<String>,
    pub kruskal: KruskalResult,
    pub dunn: DunnReport,
}

impl StatsReport {
    pub fn compute(data: &GroupedData) -> Self {
        let shapiro = data
            .names
            .iter()
            .zip(&data.groups)
            .map(|(n, g)| (n.clone(), shapiro(g).expect("groups hold at least 3 values")))
            .collect();
        let matrix = |a| DunnMatrix { groups: data.names.clone(), p: dunn(&data.groups, a) };
        Self {
            shapiro,
            groups: data.names.clone(),
            kruskal: kruskal(&data.groups),
            dunn: DunnReport {
                none: matrix(Adjustment::None),
                bonferroni: matrix(Adjustment::Bonferroni),
                holm: matrix(Adjustment::Holm),
            },
        }
    }

    /// A plain-text table.
    pub fn table(&self) -> String {
        let mut s = String::from("Shapiro-Wilk\n  group                     W          p\n");
        for name in &self.groups {
            let r = &self.shapiro[name];
            s += &format!("  {name:<16} {:>10.6} {:>12.4e}\n", r.w, r.p);
        }
        s += &format!(
            "Kruskal-Wallis\n  H = {:.4}, df = {}, p = {:.4e}\nDunn (Bonferroni)\n",
            self.kruskal.h, self.kruskal.df, self.kruskal.p
        );
        s += &format!("  {:<16}", "");
        for name in &self.groups {
            s += &format!(" {name:>12}");
        }
        s.push('\n');
        for (i, name) in self.groups.iter().enumerate() {
            s += &format!("  {name:<16}");
            for p in &self.dunn.bonferroni.p[i] {
                s += &format!(" {p:>12.4e}");
            }
            s.push('\n');
        }
        s
    }
}

/// A column's values in a block design: one value per (block, group), groups and blocks in order
/// of first appearance (`empowernav stats --block`).
#[derive(Clone, Debug, PartialEq)]
pub struct BlockedData {
    pub groups: Vec<String>,
    pub blocks: Vec<String>,
    /// rows[b][g]: block b's value of group g.
    pub rows: Vec<Vec<f64>>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BlockedInputError {
    #[error(transparent)]
    Input(#[from] StatsInputError),
    #[error("block `{block}` has no row of group `{group}`: paired tests need every group in every block")]
    Missing { block: String, group: String },
    #[error("line {line}: block `{block}` has a second row of group `{group}`; each pair must appear once")]
    Duplicate { line: u64, block: String, group: String },
    #[error("{k} group in column `{column}`: the paired tests compare at least 2")]
    TooFewGroups { column: String, k: usize },
    #[error("no rows: the paired tests need at least one block")]
    NoBlocks,
}

impl BlockedData {
    pub fn from_csv(text: &str, group: &str, value: &str, block: &str) -> Result<Self, BlockedInputError> {
        Self::from_csv_where(text, group, value, block, &[])
    }

    /// [`Self::from_csv`] over the rows that pass `filter`.
    pub fn from_csv_where(
        text: &str,
        group: &str,
        value: &str,
        block: &str,
        filter: &RowFilter,
    ) -> Result<Self, BlockedInputError> {
        let mut groups: Vec<String> = Vec::new();
        let mut blocks: Vec<String> = Vec::new();
        let (mut group_index, mut block_index) = (HashMap::new(), HashMap::new());
        let mut cells: Vec<Vec<Option<f64>>> = Vec::new();
        let mut duplicate = None;
        each_row(text, &[group, value, block], filter, |line, row| {
            let v = value_of(line, value, row[1])?;
            let (gk, new_group) = index_of(&mut groups, &mut group_index, row[0]);
            if new_group {
                cells.iter_mut().for_each(|r| r.push(None));
            }
            let (bk, new_block) = index_of(&mut blocks, &mut block_index, row[2]);
            if new_block {
                cells.push(vec![None; groups.len()]);
            }
            if cells[bk][gk].replace(v).is_some() && duplicate.is_none() {
                duplicate =
                    Some(BlockedInputError::Duplicate { line, block: row[2].into(), group: row[0].into() });
            }
            Ok(())
        })?;
        if let Some(e) = duplicate {
            return Err(e);
        }
        if blocks.is_empty() && !filter.is_empty() {
            return Err(StatsInputError::NoRowsWhere(describe(filter)).into());
        }
        if blocks.is_empty() {
            return Err(BlockedInputError::NoBlocks);
        }
        if groups.len() < 2 {
            return Err(BlockedInputError::TooFewGroups { column: group.into(), k: groups.len() });
        }
        let mut rows = Vec::with_capacity(blocks.len());
        for (b, row) in blocks.iter().zip(cells) {
            let mut values = Vec::with_capacity(groups.len());
            for (g, v) in groups.iter().zip(row) {
                values.push(
                    v.ok_or_else(|| BlockedInputError::Missing { block: b.clone(), group: g.clone() })?,
                );
            }
            rows.push(values);
        }
        let first = rows[0][0];
        if rows.iter().flatten().all(|&v| v == first) {
            return Err(StatsInputError::AllEqual { column: value.into(), value: first }.into());
        }
        Ok(Self { groups, blocks, rows })
    }

    /// Group g's values, block order.
    pub fn column(&self, g: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[g]).collect()
    }
}

/// Pairwise Wilcoxon signed-rank tests, x = group i, y = group j. `None` on the diagonal and for
/// a pair without a non-zero difference (no test).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct WilcoxonMatrix {
    pub groups: Vec<String>,
    pub zero_method: super::ZeroMethod,
    pub statistic: Vec<Vec<Option<f64>>>,
    pub p: Vec<Vec<Option<f64>>>,
    /// Holm over the k (k - 1) / 2 pairs.
    pub p_holm: Vec<Vec<Option<f64>>>,
    pub rank_biserial: Vec<Vec<Option<f64>>>,
}

/// The paired tests of a block design: Friedman with Kendall's W, Nemenyi and Conover (Holm),
/// pairwise Wilcoxon with effect sizes, and the median paired differences with bootstrap
/// intervals. A test the data cannot give (Friedman with 2 groups, Conover where every block ties)
/// is `None`, and `not_computable` says why: the others still stand.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PairedReport {
    pub groups: Vec<String>,
    pub blocks: usize,
    pub friedman: Option<super::FriedmanResult>,
    pub nemenyi: Option<DunnMatrix>,
    pub conover_holm: Option<DunnMatrix>,
    pub wilcoxon: WilcoxonMatrix,
    /// "test: why" for each test left out.
    pub not_computable: Vec<String>,
}

/// Per pair (row i, column j): the median over blocks of value_i - value_j and its bootstrap
/// interval (percentile, the same resamples of the blocks for every pair).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PairedDifferences {
    pub groups: Vec<String>,
    pub median: Vec<Vec<Option<f64>>>,
    pub ci_low: Vec<Vec<Option<f64>>>,
    pub ci_high: Vec<Vec<Option<f64>>>,
}

/// One pair's median paired difference and its interval (none on the diagonal).
type Difference = (Option<f64>, Option<(f64, f64)>);

impl PairedDifferences {
    /// Each pair's differences over `data`'s blocks: `resamples` bootstrap resamples from `seed`
    /// at `level` (each pair once, i < j; the mirror pair is its negation, (-high, -low)).
    pub fn compute(data: &BlockedData, resamples: usize, seed: u64, level: f64) -> Self {
        let k = data.groups.len();
        let columns: Vec<Vec<f64>> = (0..k).map(|g| data.column(g)).collect();
        let upper = |i: usize, j: usize| -> Difference {
            let d: Vec<f64> = columns[i].iter().zip(&columns[j]).map(|(x, y)| x - y).collect();
            let ci = super::bootstrap_median_ci(&d, resamples, seed, level);
            (Some(super::paired::median(&mut d.clone())), ci)
        };
        let pairs: Vec<(usize, usize)> = (0..k).flat_map(|i| (i + 1..k).map(move |j| (i, j))).collect();
        #[cfg(not(target_arch = "wasm32"))]
        let found: Vec<Difference> = {
            use rayon::prelude::*;
            pairs.par_iter().map(|&(i, j)| upper(i, j)).collect()
        };
        #[cfg(target_arch = "wasm32")]
        let found: Vec<Difference> = pairs.iter().map(|&(i, j)| upper(i, j)).collect();
        let at = |i: usize, j: usize| -> Difference {
            match i.cmp(&j) {
                std::cmp::Ordering::Equal => (None, None),
                std::cmp::Ordering::Less => found[pairs.iter().position(|&p| p == (i, j)).expect("listed")],
                std::cmp::Ordering::Greater => {
                    let (m, ci) = found[pairs.iter().position(|&p| p == (j, i)).expect("listed")];
                    (m.map(|m| -m), ci.map(|(lo, hi)| (-hi, -lo)))
                }
            }
        };
        let square = |f: &dyn Fn(Difference) -> Option<f64>| -> Vec<Vec<Option<f64>>> {
            (0..k).map(|i| (0..k).map(|j| f(at(i, j))).collect()).collect()
        };
        Self {
            groups: data.groups.clone(),
            median: square(&|d| d.0),
            ci_low: square(&|d| d.1.map(|c| c.0)),
            ci_high: square(&|d| d.1.map(|c| c.1)),
        }
    }
}

impl PairedDifferences {
    /// A plain-text table: each pair's median difference (row minus column) and its interval.
    pub fn table(&self) -> String {
        let mut s = String::from("median paired difference (row - column) [bootstrap 95% interval]\n");
        for (i, a) in self.groups.iter().enumerate() {
            for (j, b) in self.groups.iter().enumerate().skip(i + 1) {
                let (m, lo, hi) = (self.median[i][j], self.ci_low[i][j], self.ci_high[i][j]);
                let num = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:+.6}"));
                s += &format!("  {a} - {b}: {} [{}, {}]\n", num(m), num(lo), num(hi));
            }
        }
        s
    }
}

impl PairedReport {
    pub fn compute(data: &BlockedData, zero_method: super::ZeroMethod) -> Self {
        use super::paired::{WilcoxonMethod, conover_friedman, friedman, nemenyi_friedman, wilcoxon};
        let k = data.groups.len();
        let matrix = |p| DunnMatrix { groups: data.groups.clone(), p };
        let columns: Vec<Vec<f64>> = (0..k).map(|g| data.column(g)).collect();
        let mut statistic = vec![vec![None; k]; k];
        let mut p = vec![vec![None; k]; k];
        let mut rank_biserial = vec![vec![None; k]; k];
        for i in 0..k {
            p[i][i] = Some(1.0);
            for j in 0..k {
                if i == j {
                    continue;
                }
                if let Ok(r) = wilcoxon(&columns[i], &columns[j], zero_method, WilcoxonMethod::Auto) {
                    statistic[i][j] = Some(r.statistic);
                    p[i][j] = Some(r.p);
                    rank_biserial[i][j] = Some(r.rank_biserial);
                }
            }
        }
        // Holm over the tested pairs of the upper triangle (row-major), mirrored.
        let pairs: Vec<(usize, usize)> = (0..k)
            .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
            .filter(|&(i, j)| p[i][j].is_some())
            .collect();
        let upper: Vec<f64> = pairs.iter().filter_map(|&(i, j)| p[i][j]).collect();
        let mut p_holm = vec![vec![None; k]; k];
        for (i, row) in p_holm.iter_mut().enumerate() {
            row[i] = Some(1.0);
        }
        for (&(i, j), q) in pairs.iter().zip(super::nonparametric::adjust(&upper, Adjustment::Holm)) {
            p_holm[i][j] = Some(q);
            p_holm[j][i] = Some(q);
        }
        let mut not_computable = Vec::new();
        fn keep<T>(why: &mut Vec<String>, test: &str, r: Result<T, super::StatsError>) -> Option<T> {
            r.map_err(|e| why.push(format!("{test}: {e}"))).ok()
        }
        // Friedman and its post hoc tests rank 3 or more groups within each block.
        let (friedman, nemenyi, conover_holm) = if k >= 3 {
            (
                keep(&mut not_computable, "Friedman", friedman(&data.rows)),
                keep(&mut not_computable, "Nemenyi", nemenyi_friedman(&data.rows)).map(matrix),
                keep(&mut not_computable, "Conover", conover_friedman(&data.rows, Adjustment::Holm))
                    .map(matrix),
            )
        } else {
            not_computable.push(format!(
                "Friedman, Nemenyi and Conover: need at least 3 groups ({k} here); the Wilcoxon signed-rank \
                 test compares the two"
            ));
            (None, None, None)
        };
        Self {
            groups: data.groups.clone(),
            blocks: data.rows.len(),
            friedman,
            nemenyi,
            conover_holm,
            wilcoxon: WilcoxonMatrix {
                groups: data.groups.clone(),
                zero_method,
                statistic,
                p,
                p_holm,
                rank_biserial,
            },
            not_computable,
        }
    }

    /// A plain-text table.
    pub fn table(&self) -> String {
        let mut s = match &self.friedman {
            Some(f) => format!(
                "Friedman ({} blocks)\n  chi2 = {:.4}, df = {}, p = {:.4e}, Kendall's W = {:.4}\n",
                self.blocks, f.statistic, f.df, f.p, f.kendall_w
            ),
            None => format!("{} blocks\n", self.blocks),
        };
        for why in &self.not_computable {
            s += &format!("not computable: {why}\n");
        }
        let square = |s: &mut String, title: &str, m: &[Vec<Option<f64>>]| {
            *s += &format!("{title}\n  {:<16}", "");
            for name in &self.groups {
                *s += &format!(" {name:>12}");
            }
            s.push('\n');
            for (i, name) in self.groups.iter().enumerate() {
                *s += &format!("  {name:<16}");
                for v in &m[i] {
                    *s += &match v {
                        Some(v) => format!(" {v:>12.4e}"),
                        None => format!(" {:>12}", "-"),
                    };
                }
                s.push('\n');
            }
        };
        let some = |m: &[Vec<f64>]| -> Vec<Vec<Option<f64>>> {
            m.iter().map(|r| r.iter().map(|&v| Some(v)).collect()).collect()
        };
        if let Some(m) = &self.nemenyi {
            square(&mut s, "Nemenyi", &some(&m.p));
        }
        if let Some(m) = &self.conover_holm {
            square(&mut s, "Conover (Holm)", &some(&m.p));
        }
        square(&mut s, "Wilcoxon signed-rank (Holm)", &self.wilcoxon.p_holm);
        square(&mut s, "rank-biserial correlation (row vs column)", &self.wilcoxon.rank_biserial);
        s
    }
}
