//! Which measure of empowerment the visualiser shows (the humans' colours, the plot, the teaching
//! view): the paper's estimator, the stochastic estimator, or an exact reference. Every kept frame
//! holds all four, so switching is instant and keeps the episode.

use crate::empowerment::Measure;
use crate::palette::{ColourScale, EMPOWERMENT_RANGE};

/// A measure the visualiser can show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShownMeasure {
    /// The paper's estimator E_hat (deterministic transition).
    #[default]
    Paper,
    /// The stochastic-transition estimator (where its model is loaded).
    Stochastic,
    /// ln(distinct end cells of the held actions), exact.
    Reach,
    /// ln(distinct next occupancy maps), exact.
    MapExact,
}

/// One human's value of every measure at one step (none where not known), in
/// [`ShownMeasure::ALL`] order.
pub type MeasureValues = [Option<f32>; 4];

impl ShownMeasure {
    pub const ALL: [ShownMeasure; 4] = [Self::Paper, Self::Stochastic, Self::Reach, Self::MapExact];

    /// The measure a run reports that this is (`empowerment::Measure`, the one list of names,
    /// columns and scales); none for the stochastic estimator, which only the visualiser shows.
    pub fn reported(self) -> Option<Measure> {
        match self {
            Self::Paper => Some(Measure::Paper),
            Self::Stochastic => None,
            Self::Reach => Some(Measure::Reach),
            Self::MapExact => Some(Measure::MapExact),
        }
    }

    /// Its name in links (`?measure=reach`): a reported measure's name, or `stochastic`.
    pub fn name(self) -> &'static str {
        self.reported().map_or("stochastic", Measure::name)
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Its place in a [`MeasureValues`].
    pub fn index(self) -> usize {
        Self::ALL.iter().position(|&m| m == self).expect("listed")
    }

    /// Its name in menus and on the plot.
    pub fn label(self) -> &'static str {
        match self {
            Self::Paper => "paper estimator (E_hat)",
            Self::Stochastic => "stochastic estimator (E_hat)",
            Self::Reach => "reach (exact)",
            Self::MapExact => "map_exact (exact)",
        }
    }

    /// Its fixed colour scale (nats): the estimators' shared one, and 0..ln 33 for the exact
    /// references (33 actions at most distinct).
    pub fn range(self) -> (f32, f32) {
        self.scale().range
    }

    /// Its colour scale (the scene, the legend, the GIFs).
    pub fn scale(self) -> ColourScale {
        match self.reported() {
            Some(m) => m.scale(),
            None => ColourScale { name: "stochastic E_hat", range: EMPOWERMENT_RANGE },
        }
    }

    /// What it gives a human alone on open floor, and why (lesson 1 and the panel).
    pub fn alone(self) -> &'static str {
        match self {
            Self::Paper => {
                "about 4 nats, near its ceiling: its transition network is a point estimate, and the planning \
                 network decodes the step from the smallest difference it makes, so a lone human looks most \
                 empowered although nothing it does changes its (empty) map"
            }
            Self::Stochastic => {
                "about 0: its transition is a distribution, and where the next map does not depend on the step, \
                 a sampled map says nothing about it"
            }
            Self::Reach => {
                "ln 33 = 3.50 nats, the most: every one of its 33 ways (16 headings at two speeds, or standing) \
                 ends in a different place"
            }
            Self::MapExact => "0: whatever it does, its next map is the same empty map",
        }
    }

    /// What the measure is made of, for the teaching view.
    pub fn explanation(self) -> &'static str {
        match self {
            Self::Paper => {
                "The paper's estimator sees the person's 4 x 4 occupancy map (who is around, and how they \
                 move), samples actions from a source network, predicts each action's next map with a \
                 transition network, and scores how well a planning network can tell the action back from \
                 that prediction (a lower bound on I(a; z'), nats). Its transition is a point estimate, so \
                 the planning network can decode an action from the smallest difference it makes: the \
                 number is highest for a person alone, whose map never changes."
            }
            Self::Stochastic => {
                "The same estimator with a transition that predicts a distribution over next maps; the \
                 planning network is trained on maps sampled from it. Where the next map does not depend \
                 on the action, a sample says nothing about it, and the bound is about 0."
            }
            Self::Reach => {
                "Reach counts options: each of 33 ways to move (16 headings at half and full speed, or \
                 standing) is held for a second in a copy of the crowd, where the others react as they \
                 would; a way is cut short where the person would touch someone. Reach is ln(the number \
                 of different places, 0.1 m cells, the ways end in): ln 33 = 3.50 nats on open floor."
            }
            Self::MapExact => {
                "map_exact is the paper's own quantity computed exactly: ln(the number of different next \
                 occupancy maps the 33 ways lead to). A deterministic channel's capacity is the log of its \
                 number of distinct outputs. It is 0 for a person alone (the map stays empty) and grows \
                 with neighbours whose place in the map the person's step changes."
            }
        }
    }
}

/// What a timeline measures of each state: the paper estimator (in the world's scoring), the
/// stochastic estimator where it loads, and the exact references (where the world computes them).
#[derive(Clone, Debug, Default)]
pub struct Measuring {
    pub stochastic: Option<std::sync::Arc<crate::empowerment::Estimator>>,
}

impl Measuring {
    /// Every measure of each of `humans` for the state `scoring` just scored, step `step` of the
    /// episode of scene seed `seed` (the stochastic estimate's noise is seeded by both, so a
    /// moment shows the same values every time, in the live view and in a compare pane alike).
    pub fn values(
        &self,
        scoring: &crate::sim::Scoring,
        humans: usize,
        seed: u32,
        step: usize,
    ) -> Vec<MeasureValues> {
        let stochastic = self.stochastic.as_ref().filter(|_| !scoring.maps.is_empty()).and_then(|e| {
            let seed = u64::from(seed) ^ (step as u64) << 32;
            let maps = crate::empowerment::occupancy::maps_as(&scoring.maps, &scoring.map, &e.config.map)?;
            Some(e.estimate(&maps, &scoring.v_max, &mut crate::rng::NoiseRng::new(seed)))
        });
        let mut out = vec![[None; 4]; humans];
        for (i, v) in out.iter_mut().enumerate() {
            v[ShownMeasure::Paper.index()] =
                scoring.values.get(i).copied().filter(|_| scoring.estimator.is_some());
            v[ShownMeasure::Stochastic.index()] = stochastic.as_ref().and_then(|s| s.get(i).copied());
            if let Some(e) = scoring.exact_values.get(i) {
                v[ShownMeasure::Reach.index()] = Some(e.reach as f32);
                v[ShownMeasure::MapExact.index()] = Some(e.map_exact as f32);
            }
        }
        out
    }
}
