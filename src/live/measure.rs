//! Every measure of each kept state, for the visualiser (the humans' colours, the plot, the
//! teaching view show one, `empowerment::Measure`): every kept frame holds them all, so switching
//! is instant and keeps the episode.

use crate::empowerment::Measure;
use crate::empowerment::measures::Source;

/// One human's value of every measure at one step (none where not known), in
/// [`Measure::ALL`] order.
pub type MeasureValues = [Option<f32>; Measure::COUNT];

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
        let mut out = vec![[None; Measure::COUNT]; humans];
        for m in Measure::ALL {
            let values = match m.info().source {
                Source::StochasticEstimator => stochastic.clone(),
                _ => scoring.values_of(m),
            };
            for (v, x) in out.iter_mut().zip(values.unwrap_or_default()) {
                v[m.index()] = Some(x);
            }
        }
        out
    }
}
