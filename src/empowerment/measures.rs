//! The measures of a human's empowerment a run can report, by name (`--measures`): the paper's
//! learned estimator and the exact references. One list: the CLI, the experiment, the files' columns
//! and the Python env's infos all read it.

use serde::{Deserialize, Serialize};

/// One measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The paper's estimator E_hat (a learned Barber-Agakov bound; `empowerment::inference`).
    Paper,
    /// ln(distinct end cells of the held actions) (`empowerment::exact`).
    Reach,
    /// ln(distinct next occupancy maps) (`empowerment::exact`).
    MapExact,
}

impl Measure {
    /// Every measure, in the order files list them.
    pub const ALL: [Measure; 3] = [Measure::Paper, Measure::Reach, Measure::MapExact];

    /// The name `--measures` and the files use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Reach => "reach",
            Self::MapExact => "map_exact",
        }
    }

    /// What the measure is, in a few words (reports, panels).
    pub fn label(self) -> &'static str {
        match self {
            Self::Paper => "paper estimator E_hat",
            Self::Reach => "reach (exact)",
            Self::MapExact => "map_exact (exact)",
        }
    }

    /// The episode column of its per-episode mean (`episodes.csv`).
    pub fn episode_column(self) -> &'static str {
        match self {
            Self::Paper => "mean_empowerment",
            Self::Reach => "mean_reach",
            Self::MapExact => "mean_map_exact",
        }
    }

    /// The episode column of its cost against the no-robot baseline.
    pub fn cost_column(self) -> &'static str {
        match self {
            Self::Paper => "empowerment_cost",
            Self::Reach => "reach_cost",
            Self::MapExact => "map_exact_cost",
        }
    }

    /// Its colour scale (GIFs, the visualiser).
    pub fn scale(self) -> crate::palette::ColourScale {
        use crate::palette::ColourScale;
        match self {
            Self::Paper => ColourScale::PAPER,
            m => ColourScale { name: m.name(), range: (0.0, ColourScale::EXACT_MAX) },
        }
    }

    /// Whether the simulator computes it (no estimator needed).
    pub fn is_exact(self) -> bool {
        self != Self::Paper
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Which measures a run reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Measures {
    pub paper: bool,
    pub reach: bool,
    pub map_exact: bool,
}

impl Default for Measures {
    /// All of them.
    fn default() -> Self {
        Self { paper: true, reach: true, map_exact: true }
    }
}

impl Measures {
    /// None of them (`--no-empowerment`).
    pub const NONE: Measures = Measures { paper: false, reach: false, map_exact: false };

    /// A comma-separated list such as `paper,reach,map_exact`; an unknown name is refused with the
    /// list of measures.
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut out = Self::NONE;
        for name in list.split(',').map(str::trim) {
            match Measure::parse(name) {
                Some(m) => out.set(m, true),
                None => {
                    let names: Vec<&str> = Measure::ALL.iter().map(|m| m.name()).collect();
                    let shown: String = name.chars().take(40).collect();
                    return Err(format!(
                        "unknown measure {shown:?}: allowed a comma-separated list of {}",
                        names.join(", ")
                    ));
                }
            }
        }
        Ok(out)
    }

    pub fn has(&self, m: Measure) -> bool {
        match m {
            Measure::Paper => self.paper,
            Measure::Reach => self.reach,
            Measure::MapExact => self.map_exact,
        }
    }

    pub fn set(&mut self, m: Measure, on: bool) {
        match m {
            Measure::Paper => self.paper = on,
            Measure::Reach => self.reach = on,
            Measure::MapExact => self.map_exact = on,
        }
    }

    /// Whether any exact reference is asked for (the simulator then computes them all at once).
    pub fn exact(&self) -> bool {
        self.reach || self.map_exact
    }

    /// The measures both sets hold.
    pub fn and(self, other: Measures) -> Measures {
        Measures {
            paper: self.paper && other.paper,
            reach: self.reach && other.reach,
            map_exact: self.map_exact && other.map_exact,
        }
    }

    /// The measures asked for, in file order.
    pub fn list(&self) -> Vec<Measure> {
        Measure::ALL.into_iter().filter(|&m| self.has(m)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_and_unknown_names_are_refused_with_the_list() {
        assert_eq!(Measures::parse("paper,reach,map_exact").unwrap(), Measures::default());
        assert_eq!(Measures::parse("reach").unwrap().list(), vec![Measure::Reach]);
        let err = Measures::parse("reach,empowerment").unwrap_err();
        assert_eq!(
            err,
            "unknown measure \"empowerment\": allowed a comma-separated list of paper, reach, map_exact"
        );
        assert!(Measures::parse("").is_err());
    }
}
