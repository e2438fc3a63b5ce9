//! The measures of a human's empowerment, each registered once (here, below the configs that name
//! them): the paper's learned estimator,
//! the stochastic estimator, and the exact references. Every list of measures (`--measures`,
//! `--measure`, the experiment's config, the files' columns, the Python env's infos, the
//! visualiser's menu, links, the teaching view) reads [`Measure::ALL`] and [`MeasureInfo`].
//!
//! A new measure is one variant of [`Measure`] and one entry of `INFO` (its name, labels, columns,
//! colour scale, where its value comes from and what it means), plus the code that computes it.

use serde::{Deserialize, Serialize};

use super::ExactValues;
use crate::palette::{ColourScale, EMPOWERMENT_RANGE};

/// One measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The paper's estimator E_hat (a learned Barber-Agakov bound; `empowerment::inference`).
    Paper,
    /// The estimator with a stochastic transition (`assets/models/empowerment-stochastic`).
    Stochastic,
    /// ln(distinct end cells of the held actions) (`empowerment::exact`).
    Reach,
    /// ln(distinct next occupancy maps) (`empowerment::exact`).
    MapExact,
}

/// Where a measure's value comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source {
    /// The world's estimator (`sim::Scoring`, the paper's model or its walls twin).
    PaperEstimator,
    /// The stochastic estimator, loaded by the visualiser beside the world.
    StochasticEstimator,
    /// The simulator's exact references (`empowerment::exact`, computed together): its field.
    Exact(fn(&ExactValues) -> f64),
}

/// What a measure is.
#[derive(Debug)]
pub struct MeasureInfo {
    /// Its name in `--measures`, files, configs and links.
    pub name: &'static str,
    /// How reports write it.
    pub label: &'static str,
    /// How menus and plots write it.
    pub menu: &'static str,
    /// The `episodes.csv` columns of its per-episode mean and its cost against the no-robot
    /// baseline; none for a measure that runs (eval, the experiment, Python) do not report.
    pub columns: Option<(&'static str, &'static str)>,
    /// Its fixed colour scale (nats).
    pub scale: ColourScale,
    pub source: Source,
    /// What it gives a human alone on open floor, and why (lesson 1 and the panel).
    pub alone: &'static str,
    /// What it is made of, for the teaching view.
    pub explanation: &'static str,
}

/// The exact references' colour scale: 0 to ln 33 (every one of 33 actions distinct).
const EXACT_SCALE: (f32, f32) = (0.0, ColourScale::EXACT_MAX);

/// Each measure's facts, in [`Measure::ALL`] order.
static INFO: [MeasureInfo; Measure::COUNT] = [
    MeasureInfo {
        name: "paper",
        label: "paper estimator E_hat",
        menu: "paper estimator (E_hat)",
        columns: Some(("mean_empowerment", "empowerment_cost")),
        scale: ColourScale::PAPER,
        source: Source::PaperEstimator,
        alone: "about 4 nats, near its ceiling: its transition network is a point estimate, and the planning \
                network decodes the step from the smallest difference it makes, so a lone human looks most \
                empowered although nothing it does changes its (empty) map",
        explanation: "The paper's estimator sees the person's 4 x 4 occupancy map (who is around, and how they \
                move), samples actions from a source network, predicts each action's next map with a \
                transition network, and scores how well a planning network can tell the action back from \
                that prediction (a lower bound on I(a; z'), nats). Its transition is a point estimate, so \
                the planning network can decode an action from the smallest difference it makes: the \
                number is highest for a person alone, whose map never changes.",
    },
    MeasureInfo {
        name: "stochastic",
        label: "stochastic estimator E_hat",
        menu: "stochastic estimator (E_hat)",
        columns: None,
        scale: ColourScale { name: "stochastic E_hat", range: EMPOWERMENT_RANGE },
        source: Source::StochasticEstimator,
        alone: "about 0: its transition is a distribution, and where the next map does not depend on the step, \
                a sampled map says nothing about it",
        explanation: "The same estimator with a transition that predicts a distribution over next maps; the \
                planning network is trained on maps sampled from it. Where the next map does not depend \
                on the action, a sample says nothing about it, and the bound is about 0.",
    },
    MeasureInfo {
        name: "reach",
        label: "reach (exact)",
        menu: "reach (exact)",
        columns: Some(("mean_reach", "reach_cost")),
        scale: ColourScale { name: "reach", range: EXACT_SCALE },
        source: Source::Exact(|v| v.reach),
        alone: "ln 33 = 3.50 nats, the most: every one of its 33 ways (16 headings at two speeds, or standing) \
                ends in a different place",
        explanation: "Reach counts options: each of 33 ways to move (16 headings at half and full speed, or \
                standing) is held for a second in a copy of the crowd, where the others react as they \
                would; a way is cut short where the person would touch someone. Reach is ln(the number \
                of different places, 0.1 m cells, the ways end in): ln 33 = 3.50 nats on open floor.",
    },
    MeasureInfo {
        name: "map_exact",
        label: "map_exact (exact)",
        menu: "map_exact (exact)",
        columns: Some(("mean_map_exact", "map_exact_cost")),
        scale: ColourScale { name: "map_exact", range: EXACT_SCALE },
        source: Source::Exact(|v| v.map_exact),
        alone: "0: whatever it does, its next map is the same empty map",
        explanation: "map_exact is the paper's own quantity computed exactly: ln(the number of different next \
                occupancy maps the 33 ways lead to). A deterministic channel's capacity is the log of its \
                number of distinct outputs. It is 0 for a person alone (the map stays empty) and grows \
                with neighbours whose place in the map the person's step changes.",
    },
];

impl Measure {
    /// How many measures there are.
    pub const COUNT: usize = 4;

    /// Every measure, in the order files, menus and the visualiser's frames list them.
    pub const ALL: [Measure; Self::COUNT] = [Self::Paper, Self::Stochastic, Self::Reach, Self::MapExact];

    /// Its facts.
    pub fn info(self) -> &'static MeasureInfo {
        &INFO[self.index()]
    }

    /// Its place in [`Measure::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name `--measures`, the files and links use.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// What the measure is, in a few words (reports).
    pub fn label(self) -> &'static str {
        self.info().label
    }

    /// Whether runs (eval, the experiment, the Python env) report it, with its columns.
    pub fn reported(self) -> bool {
        self.info().columns.is_some()
    }

    /// The measures runs report, in file order.
    pub fn reported_all() -> impl Iterator<Item = Measure> {
        Self::ALL.into_iter().filter(|m| m.reported())
    }

    /// The episode column of its per-episode mean (`episodes.csv`).
    pub fn episode_column(self) -> &'static str {
        self.info().columns.map_or("", |c| c.0)
    }

    /// The episode column of its cost against the no-robot baseline.
    pub fn cost_column(self) -> &'static str {
        self.info().columns.map_or("", |c| c.1)
    }

    /// Its colour scale (GIFs, the visualiser).
    pub fn scale(self) -> ColourScale {
        self.info().scale
    }

    /// Whether the simulator computes it (no estimator needed).
    pub fn is_exact(self) -> bool {
        matches!(self.info().source, Source::Exact(_))
    }

    /// Any measure by name (links, the visualiser).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// A measure runs report, by name (`--measure`, `--measures`, configs); the error lists them.
    pub fn parse_reported(name: &str) -> Result<Self, String> {
        Self::parse(name).filter(|m| m.reported()).ok_or_else(|| {
            let names: Vec<&str> = Self::reported_all().map(Measure::name).collect();
            let shown: String = name.chars().take(40).collect();
            format!("unknown measure {shown:?}: allowed one of {}", names.join(", "))
        })
    }
}

/// Which measures a run reports (a set over [`Measure::ALL`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Measures([bool; Measure::COUNT]);

impl Default for Measures {
    /// Every measure runs report.
    fn default() -> Self {
        Measure::reported_all().fold(Self::NONE, |s, m| s.with(m, true))
    }
}

impl Measures {
    /// None of them (`--no-empowerment`).
    pub const NONE: Measures = Measures([false; Measure::COUNT]);

    /// A comma-separated list such as `paper,reach,map_exact`; an unknown name is refused with the
    /// list of measures.
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut out = Self::NONE;
        for name in list.split(',').map(str::trim) {
            let m = Measure::parse_reported(name)
                .map_err(|e| e.replace("allowed one of ", "allowed a comma-separated list of "))?;
            out.set(m, true);
        }
        Ok(out)
    }

    pub fn has(&self, m: Measure) -> bool {
        self.0[m.index()]
    }

    pub fn set(&mut self, m: Measure, on: bool) {
        self.0[m.index()] = on;
    }

    /// This set with `m` on or off.
    pub fn with(mut self, m: Measure, on: bool) -> Self {
        self.set(m, on);
        self
    }

    /// Whether any exact reference is asked for (the simulator then computes them all at once).
    pub fn exact(&self) -> bool {
        self.list().iter().any(|m| m.is_exact())
    }

    /// The measures both sets hold.
    pub fn and(self, other: Measures) -> Measures {
        Measures(std::array::from_fn(|i| self.0[i] && other.0[i]))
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
        // The stochastic estimator is the visualiser's alone: runs do not report it.
        assert!(Measures::parse("stochastic").is_err());
        assert_eq!(Measure::parse("stochastic"), Some(Measure::Stochastic));
    }

    #[test]
    fn every_measure_is_registered_once_in_its_place() {
        for (i, m) in Measure::ALL.into_iter().enumerate() {
            assert_eq!(m.index(), i);
            assert_eq!(Measure::parse(m.name()), Some(m));
        }
        let names: std::collections::HashSet<_> = Measure::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names.len(), Measure::COUNT);
        let columns: Vec<_> = Measure::reported_all().map(|m| m.episode_column()).collect();
        assert_eq!(columns, ["mean_empowerment", "mean_reach", "mean_map_exact"]);
    }
}
