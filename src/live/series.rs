//! What the live plots show.

use bevy::prelude::*;

use super::measure;

/// What the plots show: per step, each human's empowerment; discomfort events; notes for the user.
#[derive(Resource, Clone, Debug, Default)]
pub struct LiveSeries {
    /// The time of each recorded step's state.
    pub times: Vec<f64>,
    /// Per human, the shown measure at each recorded step where it is known.
    pub empowerment: Vec<Vec<f32>>,
    /// Per human, every measure at each recorded step (what a switch of measure redraws from).
    pub all: Vec<Vec<measure::MeasureValues>>,
    /// (time, human) whenever a human's gap to the robot fell below discomfort_dist.
    pub discomfort: Vec<(f64, usize)>,
    /// This step's discomforted humans (the view flashes them).
    pub discomforted_now: Vec<usize>,
    /// The scene actually loaded (its seed may differ from the one asked for, see `note`).
    pub seed: u32,
    /// A message for the user about the last change (a seed skipped, a circle widened).
    pub note: Option<String>,
    /// The paper's Mean Empowerment of the episode so far (`metrics::mean_empowerment`: each
    /// human until it reaches its goal), the number `eval` writes for the same episode.
    pub mean_empowerment: Option<f64>,
}

impl LiveSeries {
    /// Mean over humans at each recorded step.
    pub fn mean(&self) -> Vec<f64> {
        (0..self.times.len())
            .map(|k| {
                let v: Vec<f64> =
                    self.empowerment.iter().filter_map(|h| h.get(k)).map(|&x| f64::from(x)).collect();
                if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
            })
            .collect()
    }
}
