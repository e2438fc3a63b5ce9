//! `[exact]`: the action set and horizon of the exact empowerment references (`empowerment::exact`:
//! reach, options_free, map_exact). Every field has a range; an error names the field and it.

use serde::{Deserialize, Serialize};

use super::{ConfigError, check_count, check_open_closed};

/// Most headings the action set may have (33 actions at the default; 4,097 at most, a bound on
/// the work per human and step).
pub const MAX_HEADINGS: usize = 64;
/// Most speed fractions.
pub const MAX_SPEEDS: usize = 8;

/// How the exact references try a human's options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExactConfig {
    /// Evenly spaced headings of the action set (the first along +x), 1..=64.
    pub headings: usize,
    /// Speeds as fractions of the human's v_pref, each in (0, 1], 1..=8 of them, distinct. Standing
    /// still is always one more action.
    pub speeds: Vec<f64>,
    /// Seconds each action is held (a whole number of env.time_step steps), (0, 5].
    pub horizon: f64,
    /// Side (m) of the cells end points are counted in (reach), (0, 1].
    pub cell: f64,
    /// Velocity quantum (m/s) of the next maps compared by map_exact, (0, 1].
    pub quantum: f64,
}

impl Default for ExactConfig {
    fn default() -> Self {
        Self { headings: 16, speeds: vec![0.5, 1.0], horizon: 1.0, cell: 0.1, quantum: 0.1 }
    }
}

impl ExactConfig {
    /// The number of actions: every heading at every speed, and standing still.
    pub fn actions(&self) -> usize {
        self.headings * self.speeds.len() + 1
    }

    /// The horizon in steps of `time_step`.
    pub fn steps(&self, time_step: f64) -> usize {
        (self.horizon / time_step).round() as usize
    }

    /// Checks every field; `time_step` is the world's (the horizon must be a whole number of steps).
    pub fn validate(&self, time_step: f64) -> Result<(), ConfigError> {
        check_count("exact.headings", self.headings, 1, MAX_HEADINGS)?;
        check_count("exact.speeds (its length)", self.speeds.len(), 1, MAX_SPEEDS)?;
        for (i, &s) in self.speeds.iter().enumerate() {
            check_open_closed(&format!("exact.speeds[{i}]"), s, 0.0, 1.0)?;
            if self.speeds[..i].contains(&s) {
                return Err(ConfigError::out_of_range(
                    &format!("exact.speeds[{i}]"),
                    s,
                    "a speed fraction not already listed",
                ));
            }
        }
        check_open_closed("exact.horizon", self.horizon, 0.0, 5.0)?;
        let steps = self.horizon / time_step;
        if (steps - steps.round()).abs() > 1e-9 || steps.round() < 1.0 {
            return Err(ConfigError::out_of_range(
                "exact.horizon",
                self.horizon,
                &format!("a whole number (1 or more) of env.time_step = {time_step} s, at most 5 s"),
            ));
        }
        check_open_closed("exact.cell", self.cell, 0.0, 1.0)?;
        check_open_closed("exact.quantum", self.quantum, 0.0, 1.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_33_actions_over_4_steps() {
        let c = ExactConfig::default();
        assert_eq!(c.actions(), 33);
        assert_eq!(c.steps(0.25), 4);
        c.validate(0.25).unwrap();
    }

    #[test]
    fn bad_fields_are_named_with_their_range() {
        type Edit = fn(&mut ExactConfig);
        let cases: [(Edit, &str); 7] = [
            (|c| c.headings = 0, "exact.headings = 0 is out of range: allowed an integer in 1..=64"),
            (
                |c| c.speeds = vec![],
                "exact.speeds (its length) = 0 is out of range: allowed an integer in 1..=8",
            ),
            (
                |c| c.speeds = vec![0.5, f64::NAN],
                "exact.speeds[1] = NaN is out of range: allowed a number in (0, 1]",
            ),
            (
                |c| c.speeds = vec![0.5, 0.5],
                "exact.speeds[1] = 0.5 is out of range: allowed a speed fraction",
            ),
            (|c| c.horizon = 0.3, "exact.horizon = 0.3 is out of range: allowed a whole number"),
            (|c| c.cell = 0.0, "exact.cell = 0 is out of range: allowed a number in (0, 1]"),
            (|c| c.quantum = -1.0, "exact.quantum = -1 is out of range: allowed a number in (0, 1]"),
        ];
        for (edit, message) in cases {
            let mut c = ExactConfig::default();
            edit(&mut c);
            let err = c.validate(0.25).unwrap_err().to_string();
            assert!(err.starts_with(message), "{err}");
        }
        let c = ExactConfig { horizon: 6.0, ..Default::default() };
        assert!(c.validate(0.25).unwrap_err().to_string().contains("(0, 5]"));
    }
}
