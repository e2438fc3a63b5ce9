//! `empowernav stats`: the three tests on any CSV, grouped by one column.

use serde::Serialize;

use super::{Adjustment, KruskalResult, ShapiroResult, dunn, kruskal, shapiro};

/// A column's values split by group, groups in order of first appearance.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupedData {
    pub names: Vec<String>,
    pub groups: Vec<Vec<f64>>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StatsInputError {
    #[error("column `{0}` is not in the CSV header (columns: {1})")]
    MissingColumn(String, String),
    #[error("line {line}: column `{column}` holds `{value}`, which is not a number")]
    NotANumber { line: usize, column: String, value: String },
    #[error("group `{group}` has {n} values; each group needs at least 3")]
    TooFew { group: String, n: usize },
    #[error("the CSV has no header line")]
    Empty,
    #[error("fewer than 2 groups in column `{0}`; the tests compare groups")]
    OneGroup(String),
    #[error("no row has {0}: check the --where column and value (cells must match exactly)")]
    NoRowsWhere(String),
    #[error(
        "every value of `{column}` is {value}: rank tests cannot compare groups without differences (scipy refuses this too)"
    )]
    AllEqual { column: String, value: f64 },
}

fn split(line: &str) -> Vec<String> {
    // Plain CSV with optional double quotes (no embedded quotes or commas needed here).
    line.split(',').map(|c| c.trim().trim_matches('"').to_string()).collect()
}

/// Rows kept by `column = value` conditions (all must hold), as `stats --where` names them.
pub type RowFilter = [(String, String)];

/// `a = x and b = y`, for messages.
fn describe(filter: &RowFilter) -> String {
    filter.iter().map(|(c, v)| format!("{c} = {v}")).collect::<Vec<_>>().join(" and ")
}

/// The CSV's non-empty lines after the header that pass `filter` (numbered from 0 = the file's
/// first line), and the positions of the `names` columns in the header.
fn columns<'a>(
    text: &'a str,
    names: &[&str],
    filter: &'a RowFilter,
) -> Result<(impl Iterator<Item = (usize, &'a str)> + use<'a>, Vec<usize>), StatsInputError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(StatsInputError::Empty)?;
    let header = split(header);
    let position = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| StatsInputError::MissingColumn(name.into(), header.join(", ")))
    };
    let found = names.iter().map(|&name| position(name)).collect::<Result<Vec<_>, _>>()?;
    let conditions: Vec<(usize, &str)> =
        filter.iter().map(|(c, v)| position(c).map(|i| (i, v.as_str()))).collect::<Result<_, _>>()?;
    let kept = lines.filter(move |(_, line)| {
        conditions.is_empty() || {
            let cells = split(line);
            conditions.iter().all(|&(i, v)| cells.get(i).is_some_and(|c| c == v))
        }
    });
    Ok((kept, found))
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
        let (lines, found) = columns(text, &[group, value], filter)?;
        let (gi, vi) = (found[0], found[1]);
        let mut data = GroupedData { names: Vec::new(), groups: Vec::new() };
        for (i, line) in lines {
            let cells = split(line);
            let cell = |j: usize| cells.get(j).cloned().unwrap_or_default();
            let g = cell(gi);
            let raw = cell(vi);
            let v: f64 = raw.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                StatsInputError::NotANumber { line: i + 1, column: value.into(), value: raw.clone() }
            })?;
            match data.names.iter().position(|n| *n == g) {
                Some(k) => data.groups[k].push(v),
                None => {
                    data.names.push(g);
                    data.groups.push(vec![v]);
                }
            }
        }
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
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DunnMatrix {
    pub groups: Vec<String>,
    pub p: Vec<Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DunnReport {
    pub none: DunnMatrix,
    pub bonferroni: DunnMatrix,
    pub holm: DunnMatrix,
}

/// Shapiro-Wilk per group, Kruskal-Wallis across groups, Dunn's post-hoc test.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    Duplicate { line: usize, block: String, group: String },
    #[error(
        "{k} groups in column `{column}`: Friedman's test needs at least 3 (for 2, compare them with the unpaired tests, without --block)"
    )]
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
        let (lines, found) = columns(text, &[group, value, block], filter)?;
        let (gi, vi, bi) = (found[0], found[1], found[2]);
        let mut groups: Vec<String> = Vec::new();
        let mut blocks: Vec<String> = Vec::new();
        let mut cells: Vec<Vec<Option<f64>>> = Vec::new();
        for (i, line) in lines {
            let row = split(line);
            let cell = |j: usize| row.get(j).cloned().unwrap_or_default();
            let (g, b, raw) = (cell(gi), cell(bi), cell(vi));
            let v: f64 = raw.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                StatsInputError::NotANumber { line: i + 1, column: value.into(), value: raw.clone() }
            })?;
            let gk = groups.iter().position(|n| *n == g).unwrap_or_else(|| {
                groups.push(g.clone());
                cells.iter_mut().for_each(|r| r.push(None));
                groups.len() - 1
            });
            let bk = blocks.iter().position(|n| *n == b).unwrap_or_else(|| {
                blocks.push(b.clone());
                cells.push(vec![None; groups.len()]);
                blocks.len() - 1
            });
            if cells[bk][gk].replace(v).is_some() {
                return Err(BlockedInputError::Duplicate { line: i + 1, block: b, group: g });
            }
        }
        if blocks.is_empty() && !filter.is_empty() {
            return Err(StatsInputError::NoRowsWhere(describe(filter)).into());
        }
        if blocks.is_empty() {
            return Err(BlockedInputError::NoBlocks);
        }
        if groups.len() < 3 {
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
#[derive(Clone, Debug, PartialEq, Serialize)]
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
/// pairwise Wilcoxon with effect sizes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedReport {
    pub groups: Vec<String>,
    pub blocks: usize,
    pub friedman: super::FriedmanResult,
    pub nemenyi: DunnMatrix,
    pub conover_holm: DunnMatrix,
    pub wilcoxon: WilcoxonMatrix,
}

impl PairedReport {
    pub fn compute(data: &BlockedData, zero_method: super::ZeroMethod) -> Result<Self, super::StatsError> {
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
        Ok(Self {
            groups: data.groups.clone(),
            blocks: data.rows.len(),
            friedman: friedman(&data.rows)?,
            nemenyi: matrix(nemenyi_friedman(&data.rows)?),
            conover_holm: matrix(conover_friedman(&data.rows, Adjustment::Holm)?),
            wilcoxon: WilcoxonMatrix {
                groups: data.groups.clone(),
                zero_method,
                statistic,
                p,
                p_holm,
                rank_biserial,
            },
        })
    }

    /// A plain-text table.
    pub fn table(&self) -> String {
        let f = &self.friedman;
        let mut s = format!(
            "Friedman ({} blocks)\n  chi2 = {:.4}, df = {}, p = {:.4e}, Kendall's W = {:.4}\n",
            self.blocks, f.statistic, f.df, f.p, f.kendall_w
        );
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
        square(&mut s, "Nemenyi", &some(&self.nemenyi.p));
        square(&mut s, "Conover (Holm)", &some(&self.conover_holm.p));
        square(&mut s, "Wilcoxon signed-rank (Holm)", &self.wilcoxon.p_holm);
        square(&mut s, "rank-biserial correlation (row vs column)", &self.wilcoxon.rank_biserial);
        s
    }
}
