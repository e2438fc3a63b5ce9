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
    #[error(
        "every value of `{column}` is {value}: rank tests cannot compare groups without differences (scipy refuses this too)"
    )]
    AllEqual { column: String, value: f64 },
}

fn split(line: &str) -> Vec<String> {
    // Plain CSV with optional double quotes (no embedded quotes or commas needed here).
    line.split(',').map(|c| c.trim().trim_matches('"').to_string()).collect()
}

impl GroupedData {
    pub fn from_csv(text: &str, group: &str, value: &str) -> Result<Self, StatsInputError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(StatsInputError::Empty)?;
        let header = split(header);
        let find = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| StatsInputError::MissingColumn(name.into(), header.join(", ")))
        };
        let (gi, vi) = (find(group)?, find(value)?);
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
