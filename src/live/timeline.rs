//! The live episode's timeline: every step kept, and the step shown.

use bevy::prelude::*;

use super::{compare, measure};

/// What the scene showed after one step of the live episode, kept so the timeline can show it again.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveFrame {
    pub time: f64,
    pub robot: compare::AgentFrame,
    pub humans: Vec<compare::AgentFrame>,
    /// Each human's colour value then: the shown measure (none before the first scored step).
    pub empowerment: Vec<Option<f32>>,
    /// Each human's value of every measure then.
    pub all: Vec<measure::MeasureValues>,
    /// The crowd of the step that led here (the exact references' options are drawn from it).
    pub crowd: Option<crate::empowerment::exact::OwnedCrowd>,
    pub discomforted: Vec<usize>,
    /// The occupancy maps and v_max the teaching view samples from.
    pub maps: Option<(Vec<f32>, Vec<f32>)>,
}

/// Every step of the live episode, and where the timeline is: `None` follows the simulation;
/// `Some(k)` shows kept step `k` (the world itself stays at the head, so playing on from there
/// replays what was kept, then simulates, as an uninterrupted run does).
#[derive(Resource, Clone, Debug, Default)]
pub struct LiveTimeline {
    /// The episode's scene (a seed's, or a replayed hand-made one).
    pub scene: Option<crate::scenario::Scene>,
    pub frames: Vec<LiveFrame>,
    pub cursor: Option<usize>,
    pub(super) clock: super::StepClock,
}

impl LiveTimeline {
    /// The step shown.
    pub fn shown(&self) -> usize {
        self.cursor.unwrap_or(self.frames.len().saturating_sub(1))
    }

    /// The frame shown while scrubbing (none while following the simulation).
    pub fn scrubbed(&self) -> Option<&LiveFrame> {
        self.cursor.and_then(|k| self.frames.get(k))
    }

    /// The `n` largest one-step drops of a human's colour value over the kept steps (pane 0).
    pub fn worst_moments(&self, n: usize) -> Vec<compare::Moment> {
        compare::rank_moments(compare::drops(0, &self.frames), n)
    }
}

impl compare::KeptStep for LiveFrame {
    fn time(&self) -> f64 {
        self.time
    }

    fn value(&self, h: usize) -> Option<f32> {
        self.empowerment.get(h).copied().flatten()
    }

    fn humans(&self) -> &[compare::AgentFrame] {
        &self.humans
    }

    fn robot(&self) -> Option<&compare::AgentFrame> {
        Some(&self.robot)
    }
}
