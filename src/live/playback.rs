//! Play, pause and speed, and the clock every timeline plays through.

use bevy::prelude::*;

/// Playback speeds offered (x real time).
pub const SPEED_RANGE: (f64, f64) = (0.25, 8.0);
/// At most this many simulation steps per frame, so a slow frame never snowballs.
pub const MAX_STEPS_PER_FRAME: usize = 16;

/// Play, pause, speed.
#[derive(Resource, Clone, Debug)]
pub struct Playback {
    pub playing: bool,
    /// After an episode ends, load the next seed (after a short pause to show the outcome).
    pub auto_next: bool,
    /// x real time, in [`SPEED_RANGE`].
    pub speed: f64,
    /// Simulated seconds owed to the simulation.
    pub(super) clock: StepClock,
    /// Wall seconds the finished episode has been shown.
    pub(super) shown_finished: f64,
}

/// Wall time owed to a timeline, paid in steps of `dt`: the live simulation, a scrubbed-back
/// timeline and compare mode each play through one of these, with [`StepClock::play`]. It holds at most
/// [`MAX_STEPS_PER_FRAME`] steps, so a slow frame never snowballs.
#[derive(Clone, Debug, Default)]
pub struct StepClock {
    owed: f64,
}

impl StepClock {
    /// Owes `real_seconds` of wall time at `speed` more.
    pub fn add(&mut self, real_seconds: f64, speed: f64, dt: f64) {
        self.owed = (self.owed + real_seconds.max(0.0) * speed).min(dt * MAX_STEPS_PER_FRAME as f64);
    }

    /// Pays one step of `dt`, if that much is owed.
    pub fn take(&mut self, dt: f64) -> bool {
        let owed = self.owed >= dt;
        if owed {
            self.owed -= dt;
        }
        owed
    }

    pub fn reset(&mut self) {
        self.owed = 0.0;
    }

    /// The one playback loop: owes `real_seconds` at `speed` more, then calls `step` once per step
    /// of `dt` owed until it says the timeline has ended (false), which forgets the rest. Returns
    /// whether the timeline goes on.
    pub fn play(&mut self, real_seconds: f64, speed: f64, dt: f64, mut step: impl FnMut() -> bool) -> bool {
        self.add(real_seconds, speed, dt);
        while self.take(dt) {
            if !step() {
                self.reset();
                return false;
            }
        }
        true
    }
}

/// Wall seconds a finished episode stays on screen before the next one (with `auto_next`).
pub const LINGER_SECONDS: f64 = 2.0;

impl Default for Playback {
    fn default() -> Self {
        Self { playing: true, auto_next: true, speed: 1.0, clock: StepClock::default(), shown_finished: 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::{MAX_STEPS_PER_FRAME, StepClock};

    #[test]
    fn the_clock_pays_whole_steps_and_never_owes_more_than_a_frames_worth() {
        let (dt, mut clock) = (0.25, StepClock::default());
        clock.add(0.625, 1.0, dt);
        let paid = std::iter::from_fn(|| clock.take(dt).then_some(())).count();
        assert_eq!(paid, 2, "0.625 s pays two 0.25 s steps");
        clock.add(0.0625, 2.0, dt);
        assert!(clock.take(dt), "the 0.125 s left over and 0.0625 s at 2x make a step");
        // A frame that took a minute at 8x owes at most MAX_STEPS_PER_FRAME steps.
        clock.add(60.0, 8.0, dt);
        let paid = std::iter::from_fn(|| clock.take(dt).then_some(())).count();
        assert_eq!(paid, MAX_STEPS_PER_FRAME);
        clock.add(-5.0, 1.0, dt);
        assert!(!clock.take(dt), "negative wall time owes nothing");
    }
}
