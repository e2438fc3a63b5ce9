//! The empowerment term of an empowerment-aware SARL (`sarl-e`, `[empowerment]` in a SARL
//! training config), after SCR (van der Heiden et al. 2020, arXiv 2003.08158): the humans' mean
//! measure at the state an action leads to enters training, in one of two forms.
//!
//! - `target`: SCR's value target, y = (1 - beta) y_TD + beta E(s_{t+1});
//! - `reward`: r_t - lambda (B(s_{t+1}) - E(s_{t+1})), B the same seed's crowd without the robot
//!   at the same step (the experiment's no-robot baseline, step by step).
//!
//! E(s) is the mean over the humans of the chosen measure (the paper estimator, the stochastic
//! estimator or an exact reference) at state s. An episode's last action leads to its final
//! state, which no step scores: the last scored state stands in for it. A scene without humans
//! has no empowerment to keep, and its targets and rewards are left as they are.

use std::sync::Arc;

use crate::config::Config;
use crate::config::sarl::{EmpowermentTerm, TermForm};
use crate::empowerment::Estimator;
use crate::empowerment::measures::{Measure, Source};
use crate::metrics::EpisodeMetrics;
use crate::scenario::Scene;
use crate::sim::{Env, Scorers};
use crate::store::StoreError;

/// A term ready to train with: its config, the scored world the episodes run in and, for the
/// reward form, the no-robot world.
pub struct Term {
    pub config: EmpowermentTerm,
    /// The world the reinforcement episodes run in (scoring the measure each step).
    pub world: Env,
    baseline: Option<Env>,
}

impl Term {
    /// Loads the term's estimator (for an estimated measure) and makes its worlds; an estimator
    /// folder that does not load is refused before training starts.
    pub fn new(config: &EmpowermentTerm, env: &Config) -> Result<Self, StoreError> {
        let scorers = scorers(config)?;
        let world = Env::with_estimator(env.clone(), scorers.clone());
        let baseline =
            (config.form == TermForm::Reward).then(|| Env::without_robot(env.clone(), scorers.clone()));
        Ok(Self { config: config.clone(), world, baseline })
    }

    /// E(s_{t+1}) for each of an episode's `steps` actions, from the scored episode's metrics
    /// (none for a scene without humans).
    pub fn next_means(&self, metrics: &EpisodeMetrics, steps: usize) -> Option<Vec<f64>> {
        next_of(&state_means(metrics, self.config.measure)?, steps)
    }

    /// The reward form's cost of each action, B(s_{t+1}) - E(s_{t+1}): the scene's crowd is run
    /// again without the robot for as many steps.
    pub fn next_costs(&mut self, scene: &Scene, metrics: &EpisodeMetrics, steps: usize) -> Option<Vec<f64>> {
        let baseline = self.baseline.as_mut()?;
        let alone = baseline.run_without_robot(scene, steps + 1);
        let with_robot = self.next_means(metrics, steps)?;
        let without = next_of(&state_means(&alone.metrics, self.config.measure)?, steps)?;
        Some(without.iter().zip(&with_robot).map(|(b, e)| b - e).collect())
    }

    /// Shapes an episode's rewards (form `reward`) in place; `rewards[t]` is action t's.
    pub fn shape_rewards(&mut self, scene: &Scene, metrics: &EpisodeMetrics, rewards: &mut [f64]) {
        if self.config.form != TermForm::Reward {
            return;
        }
        if let Some(costs) = self.next_costs(scene, metrics, rewards.len()) {
            for (r, c) in rewards.iter_mut().zip(costs) {
                *r -= self.config.weight * c;
            }
        }
    }

    /// Mixes an episode's value targets (form `target`) in place; `targets[t]` is state t's.
    pub fn mix_targets(&self, metrics: &EpisodeMetrics, targets: &mut [f32]) {
        if self.config.form != TermForm::Target {
            return;
        }
        let beta = self.config.weight;
        if let Some(next) = self.next_means(metrics, targets.len()) {
            for (y, e) in targets.iter_mut().zip(next) {
                *y = ((1.0 - beta) * f64::from(*y) + beta * e) as f32;
            }
        }
    }
}

/// What a world scores for `term`'s measure: its estimator (loaded from the term's folder) or
/// the exact references.
fn scorers(term: &EmpowermentTerm) -> Result<Scorers, StoreError> {
    use crate::empowerment::inference::{PAPER_FOLDER, STOCHASTIC_FOLDER};
    let folder = |name: &str| std::path::Path::new("assets/models").join(name);
    let estimator = |default: &str| -> Result<Scorers, StoreError> {
        let dir = term.model.clone().unwrap_or_else(|| folder(default));
        Ok(Scorers { estimator: Some(Arc::new(Estimator::load(&dir)?)), exact: false })
    };
    match term.measure.info().source {
        Source::PaperEstimator => estimator(PAPER_FOLDER),
        Source::StochasticEstimator => estimator(STOCHASTIC_FOLDER),
        Source::Exact(_) => Ok(Scorers { estimator: None, exact: true }),
    }
}

/// The humans' mean of `measure` at each scored state of an episode (none without humans). An
/// estimated measure is the world's estimator, whichever it is (the term loads the one it names).
pub fn state_means(metrics: &EpisodeMetrics, measure: Measure) -> Option<Vec<f64>> {
    let n = metrics.humans;
    if n == 0 {
        return None;
    }
    let mean = |xs: &mut dyn Iterator<Item = f64>| xs.sum::<f64>() / n as f64;
    let means: Vec<f64> = match measure.info().source {
        Source::Exact(field) => metrics.exact.chunks(n).map(|c| mean(&mut c.iter().map(field))).collect(),
        _ => metrics.empowerment.chunks(n).map(|c| mean(&mut c.iter().map(|&v| f64::from(v)))).collect(),
    };
    (!means.is_empty()).then_some(means)
}

/// For each of `steps` actions, the value at the state it leads to, `means[t + 1]`, the last
/// known one where the episode ended before a step scored it.
fn next_of(means: &[f64], steps: usize) -> Option<Vec<f64>> {
    let last = *means.last()?;
    Some((0..steps).map(|t| means.get(t + 1).copied().unwrap_or(last)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_action_is_paired_with_the_state_it_leads_to() {
        assert_eq!(next_of(&[1.0, 2.0, 3.0], 3), Some(vec![2.0, 3.0, 3.0]));
        assert_eq!(next_of(&[], 3), None);
        let mut m = EpisodeMetrics::new(2);
        m.empowerment = vec![1.0, 3.0, 2.0, 2.0];
        assert_eq!(state_means(&m, Measure::Paper), Some(vec![2.0, 2.0]));
        assert_eq!(state_means(&EpisodeMetrics::new(0), Measure::Paper), None);
    }
}
