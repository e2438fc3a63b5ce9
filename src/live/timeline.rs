//! A timeline: every step of an episode kept, and the step shown. The live view has one, and each
//! compare pane has one of the same frames; both rank their worst moments with [`drops`] and
//! [`rank_moments`], and both play through a [`super::StepClock`].

use bevy::prelude::*;

use super::measure::{self, MeasureValues};
use crate::empowerment::Measure;
use crate::metrics::Outcome;

/// One agent as drawn at one step (the picture module's, so a kept step draws into a GIF).
pub type AgentFrame = crate::picture::episode::Body;

/// One kept step: the state at `time`, and what was measured of it once the step from it ran
/// (the last state of an ended episode never is).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub time: f64,
    /// None in the no-robot pane.
    pub robot: Option<AgentFrame>,
    pub humans: Vec<AgentFrame>,
    /// Each human's value of every measure of this state (empty until scored).
    pub values: Vec<MeasureValues>,
    /// Each human's gap to the robot's body over the step from here (none until it ran).
    pub gaps: Option<Vec<f64>>,
    /// This state's crowd as the exact references read it (the teaching view draws its options).
    pub crowd: Option<crate::empowerment::exact::OwnedCrowd>,
    /// Each human's occupancy map of this state (`[humans, map len]`) and v_max, for the teaching
    /// view.
    pub maps: Option<(Vec<f32>, Vec<f32>)>,
    /// Set on the episode's last frame.
    pub outcome: Option<Outcome>,
}

impl Frame {
    /// The state `o` shows, before the step from it scores it (`with_robot`: false in the no-robot
    /// pane).
    pub fn unscored(o: &crate::sim::env::Observation, with_robot: bool, outcome: Option<Outcome>) -> Self {
        let body = |p: bevy::math::DVec2, v: bevy::math::DVec2, r: f64| AgentFrame::new(p, v, r);
        Self {
            time: o.time,
            robot: with_robot.then_some(body(o.robot.position, o.robot.velocity, o.robot.radius)),
            humans: o.humans.iter().map(|h| body(h.position, h.velocity, h.radius)).collect(),
            values: Vec::new(),
            gaps: None,
            crowd: None,
            maps: None,
            outcome,
        }
    }

    /// Records what the step from this state measured in `world` (the world just stepped from it):
    /// every measure, the gaps, the crowd and the maps.
    pub fn score(
        &mut self,
        world: &World,
        measuring: &measure::Measuring,
        seed: u32,
        step: usize,
        gaps: &[f64],
    ) {
        let scoring = world.resource::<crate::sim::Scoring>();
        self.values = measuring.values(scoring, self.humans.len(), seed, step);
        self.maps = (!scoring.maps.is_empty()).then(|| (scoring.maps.clone(), scoring.v_max.clone()));
        self.crowd = Some(crate::sim::scoring::exact_crowd_of(world));
        self.gaps = Some(gaps.to_vec());
    }

    /// Whether the step from this state has run.
    pub fn is_scored(&self) -> bool {
        self.gaps.is_some()
    }

    /// Human `h`'s value of `m` here (none where not known).
    pub fn value(&self, h: usize, m: Measure) -> Option<f32> {
        self.values.get(h)?[m.index()]
    }

    /// Every human's value of `m` here.
    pub fn values_of(&self, m: Measure) -> Vec<Option<f32>> {
        (0..self.humans.len()).map(|h| self.value(h, m)).collect()
    }

    /// The humans whose gap to the robot fell below `discomfort_dist` over the step from here.
    pub fn discomforted(&self, discomfort_dist: f64) -> Vec<usize> {
        let gaps = self.gaps.iter().flatten().enumerate();
        gaps.filter(|(_, g)| **g < discomfort_dist).map(|(i, _)| i).collect()
    }
}

/// The last scored frame at or before `k` (an ended episode's last state is not scored, and a
/// running one's head is not yet): what the scene colours its humans by.
pub fn scored_at(frames: &[Frame], k: usize) -> Option<&Frame> {
    scored_index(frames, k).map(|j| &frames[j])
}

/// Where [`scored_at`]'s frame is.
pub fn scored_index(frames: &[Frame], k: usize) -> Option<usize> {
    (0..(k + 1).min(frames.len())).rev().find(|&j| frames[j].is_scored())
}

/// Each human's value of `m` at each kept step (NaN where not known).
pub fn human_series(frames: &[Frame], human: usize, m: Measure) -> Vec<f64> {
    frames.iter().map(|f| f.value(human, m).map_or(f64::NAN, f64::from)).collect()
}

/// The mean over the humans of `m` at each kept step (NaN where none is known).
pub fn mean_series(frames: &[Frame], m: Measure) -> Vec<f64> {
    let mean = |f: &Frame| {
        let v: Vec<f64> = (0..f.humans.len()).filter_map(|h| f.value(h, m)).map(f64::from).collect();
        if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
    };
    frames.iter().map(mean).collect()
}

/// A largest one-step drop of one human's shown value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moment {
    pub pane: usize,
    pub human: usize,
    /// The step whose value is lower than the step before's.
    pub step: usize,
    pub time: f64,
    /// value(step - 1) - value(step), nats (> 0).
    pub drop: f32,
    /// The human's distance to the robot's body at that step (none in the no-robot pane).
    pub distance: Option<f64>,
}

/// The `n` largest drops of `moments`, largest first (ties in pane, human, step order): the one
/// ranking of compare mode's and the live view's worst moments.
pub fn rank_moments(mut moments: Vec<Moment>, n: usize) -> Vec<Moment> {
    moments.sort_by(|a, b| {
        b.drop.total_cmp(&a.drop).then((a.pane, a.human, a.step).cmp(&(b.pane, b.human, b.step)))
    });
    moments.truncate(n);
    moments
}

/// Every one-step drop of a human's value of `m` over one pane's kept steps, unranked.
pub fn drops(pane: usize, frames: &[Frame], m: Measure) -> Vec<Moment> {
    let mut moments = Vec::new();
    for (k, pair) in frames.windows(2).enumerate() {
        let (before, now) = (&pair[0], &pair[1]);
        for h in 0..now.humans.len() {
            if let (Some(b), Some(a)) = (before.value(h, m), now.value(h, m))
                && b > a
            {
                let distance = now.robot.as_ref().map(|r| distance_to(r, &now.humans[h]));
                moments.push(Moment { pane, human: h, step: k + 1, time: now.time, drop: b - a, distance });
            }
        }
    }
    moments
}

/// A human's distance to the robot's body (m).
pub fn distance_to(robot: &AgentFrame, human: &AgentFrame) -> f64 {
    let (x, r) = (human.position, robot.position);
    ((x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2)).sqrt() - robot.radius - human.radius
}

/// The live episode's timeline. `cursor`: `None` follows the simulation; `Some(k)` shows kept step
/// `k` (the world itself stays at the head, so playing on from there replays what was kept, then
/// simulates, as an uninterrupted run does).
#[derive(Resource, Clone, Debug, Default)]
pub struct LiveTimeline {
    /// The episode's scene (a seed's, or a replayed hand-made one).
    pub scene: Option<crate::scenario::Scene>,
    pub frames: Vec<Frame>,
    pub cursor: Option<usize>,
    pub(super) clock: super::StepClock,
}

impl LiveTimeline {
    /// The step shown.
    pub fn shown(&self) -> usize {
        self.cursor.unwrap_or(self.frames.len().saturating_sub(1))
    }

    /// The frame shown while scrubbing (none while following the simulation).
    pub fn scrubbed(&self) -> Option<&Frame> {
        self.cursor.and_then(|k| self.frames.get(k))
    }

    /// The frame the humans are coloured by: the last scored one at or before the step shown.
    pub fn coloured_by(&self) -> Option<&Frame> {
        scored_at(&self.frames, self.shown())
    }

    /// The `n` largest one-step drops of a human's value of `m` over the kept steps (pane 0).
    pub fn worst_moments(&self, n: usize, m: Measure) -> Vec<Moment> {
        rank_moments(drops(0, &self.frames, m), n)
    }
}
