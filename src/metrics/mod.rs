//! Episode metrics: CrowdNav's (outcome, nav time, discounted reward, danger) and ours (path
//! length, jerk, minimum gap, discomfort, proxemic shares). Plain data, no bevy.

use serde::{Deserialize, Serialize};

pub mod measures;
pub use measures::{Measure, Measures};

/// How an episode ended (CrowdNav's `ReachGoal`, `Collision`, `Timeout`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Success,
    Collision,
    Timeout,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Self::Success => "success",
            Self::Collision => "collision",
            Self::Timeout => "timeout",
        }
    }
}

/// What one step's judgement says (CrowdNav's `info`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepEvent {
    Nothing,
    /// Too close: the smallest gap to any human over the step.
    Danger(f64),
    Done(Outcome),
}

/// CrowdNav's `point_to_segment_dist`: distance from (x3, y3) to the segment (x1, y1)-(x2, y2).
pub fn point_to_segment_dist(x1: f64, y1: f64, x2: f64, y2: f64, x3: f64, y3: f64) -> f64 {
    let px = x2 - x1;
    let py = y2 - y1;
    if px == 0.0 && py == 0.0 {
        return ((x3 - x1) * (x3 - x1) + (y3 - y1) * (y3 - y1)).sqrt();
    }
    let u = (((x3 - x1) * px + (y3 - y1) * py) / (px * px + py * py)).clamp(0.0, 1.0);
    let dx = x1 + u * px - x3;
    let dy = y1 + u * py - y3;
    (dx * dx + dy * dy).sqrt()
}

/// The thresholds the metrics use (from the config).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricThresholds {
    pub discomfort_dist: f64,
    pub intimate_dist: f64,
    pub personal_dist: f64,
    pub gamma: f64,
    pub time_step: f64,
    pub time_limit: f64,
    pub robot_v_pref: f64,
}

/// Accumulates one episode, step by step.
#[derive(Clone, Debug, Default)]
pub struct EpisodeMetrics {
    pub steps: usize,
    pub rewards: Vec<f64>,
    pub danger_steps: usize,
    pub danger_dmin: Vec<f64>,
    pub path_length: f64,
    jerk_sum: f64,
    jerk_count: usize,
    last_velocity: Option<[f64; 2]>,
    last_acceleration: Option<[f64; 2]>,
    pub min_gap: f64,
    pub intimate_steps: usize,
    pub personal_steps: usize,
    pub human_steps: usize,
    pub discomfort_human_steps: usize,
    /// Per step, each human's gap to the robot over the step (row-major, `humans` per step).
    pub gaps: Vec<f64>,
    pub humans: usize,
    /// Per step, each human's empowerment estimate E_hat(z_t) (row-major), when scored.
    pub empowerment: Vec<f32>,
    /// Per step, each human's exact references (row-major), when computed.
    pub exact: Vec<ExactValues>,
    pub outcome: Option<Outcome>,
    pub end_time: f64,
}

impl EpisodeMetrics {
    pub fn new(humans: usize) -> Self {
        Self { humans, min_gap: f64::INFINITY, ..Default::default() }
    }

    /// Records one step: the robot's velocity over it, each human's gap, and the judgement.
    pub fn record_step(
        &mut self,
        t: &MetricThresholds,
        robot_velocity: [f64; 2],
        gaps: &[f64],
        reward: f64,
        event: StepEvent,
        global_time_after: f64,
    ) {
        self.steps += 1;
        self.rewards.push(reward);
        if let StepEvent::Danger(dmin) = event {
            self.danger_steps += 1;
            self.danger_dmin.push(dmin);
        }
        if let StepEvent::Done(outcome) = event {
            self.outcome = Some(outcome);
            self.end_time = global_time_after;
        }
        let [vx, vy] = robot_velocity;
        self.path_length += (vx * vx + vy * vy).sqrt() * t.time_step;
        if let Some([lx, ly]) = self.last_velocity {
            let a = [(vx - lx) / t.time_step, (vy - ly) / t.time_step];
            if let Some([ax, ay]) = self.last_acceleration {
                let j = [(a[0] - ax) / t.time_step, (a[1] - ay) / t.time_step];
                self.jerk_sum += (j[0] * j[0] + j[1] * j[1]).sqrt();
                self.jerk_count += 1;
            }
            self.last_acceleration = Some(a);
        } else {
            // The robot starts at rest.
            self.last_acceleration = Some([vx / t.time_step, vy / t.time_step]);
        }
        self.last_velocity = Some(robot_velocity);

        let nearest = gaps.iter().copied().fold(f64::INFINITY, f64::min);
        self.min_gap = self.min_gap.min(nearest);
        if nearest < t.intimate_dist {
            self.intimate_steps += 1;
        } else if nearest < t.personal_dist {
            self.personal_steps += 1;
        }
        self.human_steps += gaps.len();
        self.discomfort_human_steps += gaps.iter().filter(|&&g| g < t.discomfort_dist).count();
        self.gaps.extend_from_slice(gaps);
    }

    /// The episode's row.
    pub fn finish(&self, t: &MetricThresholds) -> EpisodeSummary {
        let outcome = self.outcome.unwrap_or(Outcome::Timeout);
        // CrowdNav counts a timeout as lasting time_limit.
        let time = if outcome == Outcome::Timeout { t.time_limit } else { self.end_time };
        let total_reward = self
            .rewards
            .iter()
            .enumerate()
            .map(|(i, r)| t.gamma.powf(i as f64 * t.time_step * t.robot_v_pref) * r)
            .sum();
        let steps = self.steps.max(1) as f64;
        EpisodeSummary {
            outcome,
            time,
            steps: self.steps,
            total_reward,
            danger_steps: self.danger_steps,
            danger_frequency: self.danger_steps as f64 / (time / t.time_step),
            min_separation_in_danger: mean(&self.danger_dmin),
            path_length: self.path_length,
            mean_jerk: if self.jerk_count > 0 { self.jerk_sum / self.jerk_count as f64 } else { 0.0 },
            min_gap: self.min_gap,
            discomfort_rate: if self.human_steps > 0 {
                self.discomfort_human_steps as f64 / self.human_steps as f64
            } else {
                0.0
            },
            intimate_share: self.intimate_steps as f64 / steps,
            personal_share: self.personal_steps as f64 / steps,
            danger_dmin_sum: self.danger_dmin.iter().sum(),
            mean_empowerment: None,
            mean_reach: None,
            mean_map_exact: None,
        }
    }
}

/// One human's exact empowerment references at one step (`empowerment::exact`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExactValues {
    /// ln(distinct end cells of the actions held over the horizon), nats.
    pub reach: f64,
    /// How many actions run their whole horizon unblocked.
    pub options_free: u32,
    /// ln(distinct next occupancy maps over the actions), nats.
    pub map_exact: f64,
}

/// How many of a human's `steps` scored states count: a human that reached its goal at time T is
/// scored on the states before T (at least one), else on all of them.
pub fn scored_steps(reached: Option<f64>, time_step: f64, steps: usize) -> usize {
    reached.map(|t| ((t / time_step).round() as usize).clamp(1, steps)).unwrap_or(steps)
}

/// The paper's Mean Empowerment of an episode: per human, the mean of E_hat over the steps from
/// the start until it reaches its goal (all steps if it never does); then the mean over humans.
/// `reached[i]` is the time human i first reached its goal; step k scores the state at k * dt.
pub fn mean_empowerment(
    empowerment: &[f32],
    humans: usize,
    reached: &[Option<f64>],
    time_step: f64,
) -> Option<f64> {
    mean_over_scored(empowerment, humans, reached, time_step, |&v| f64::from(v))
}

/// [`mean_empowerment`]'s rule for any per-(step, human) series (row-major): the exact
/// references' episode means use the same scored steps as Mean Empowerment.
pub fn mean_over_scored<T>(
    values: &[T],
    humans: usize,
    reached: &[Option<f64>],
    time_step: f64,
    value: impl Fn(&T) -> f64,
) -> Option<f64> {
    if humans == 0 || values.is_empty() {
        return None;
    }
    let steps = values.len() / humans;
    let per_human: Vec<f64> = (0..humans)
        .map(|i| {
            let until = scored_steps(reached.get(i).copied().flatten(), time_step, steps);
            (0..until).map(|k| value(&values[k * humans + i])).sum::<f64>() / until as f64
        })
        .collect();
    Some(per_human.iter().sum::<f64>() / humans as f64)
}

fn mean(xs: &[f64]) -> Option<f64> {
    (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
}

/// One episode's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    pub outcome: Outcome,
    /// Seconds: the end time (time_limit for a timeout, as CrowdNav counts it).
    pub time: f64,
    pub steps: usize,
    /// sum_t gamma^(t * dt * v_pref) r_t.
    pub total_reward: f64,
    pub danger_steps: usize,
    /// Danger steps per step.
    pub danger_frequency: f64,
    /// Mean smallest gap over the danger steps (none if never in danger).
    pub min_separation_in_danger: Option<f64>,
    /// Metres the robot travelled.
    pub path_length: f64,
    /// Mean |jerk| of the robot (m/s^3).
    pub mean_jerk: f64,
    /// Smallest gap (m) between the robot and any human over the episode.
    pub min_gap: f64,
    /// Share of human-steps with a gap below discomfort_dist.
    pub discomfort_rate: f64,
    /// Share of steps whose nearest human is within intimate distance.
    pub intimate_share: f64,
    /// Share of steps whose nearest human is within personal (but not intimate) distance.
    pub personal_share: f64,
    /// Sum of the smallest gaps over the danger steps (the summary's mean separation in danger).
    pub danger_dmin_sum: f64,
    /// The paper's Mean Empowerment (nats), when an estimator scored the episode.
    pub mean_empowerment: Option<f64>,
    /// Mean reach (nats) over the same scored steps, when the exact references were computed.
    #[serde(default)]
    pub mean_reach: Option<f64>,
    /// Mean map_exact (nats) over the same scored steps, when computed.
    #[serde(default)]
    pub mean_map_exact: Option<f64>,
}

impl EpisodeSummary {
    /// The episode's mean of a reported measure (none where it was not scored, or for a measure
    /// runs do not report).
    pub fn mean_of(&self, m: Measure) -> Option<f64> {
        match m {
            Measure::Paper => self.mean_empowerment,
            Measure::Reach => self.mean_reach,
            Measure::MapExact => self.mean_map_exact,
            Measure::Stochastic => None,
        }
    }
}

/// CrowdNav's test summary over many episodes (explorer.run_k_episodes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub episodes: usize,
    pub success_rate: f64,
    pub collision_rate: f64,
    pub timeout_rate: f64,
    /// Mean time of the successful episodes (time_limit if none).
    pub nav_time: f64,
    pub total_reward: f64,
    /// Danger steps / all steps (timeouts counted at time_limit).
    pub danger_frequency: f64,
    /// Mean smallest gap over all danger steps (0 if none, as CrowdNav's `average`).
    pub min_separation_in_danger: f64,
    pub path_length: f64,
    pub mean_jerk: f64,
    pub min_gap: f64,
    pub discomfort_rate: f64,
    pub intimate_share: f64,
    pub personal_share: f64,
    /// Mean over the scored episodes of their Mean Empowerment (nats).
    pub mean_empowerment: Option<f64>,
    /// The same for the exact references' episode means (nats), when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_reach: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_map_exact: Option<f64>,
}

impl Summary {
    pub fn from_episodes(episodes: &[EpisodeSummary], t: &MetricThresholds) -> Self {
        let k = episodes.len().max(1) as f64;
        let count = |o: Outcome| episodes.iter().filter(|e| e.outcome == o).count() as f64;
        let success_times: Vec<f64> =
            episodes.iter().filter(|e| e.outcome == Outcome::Success).map(|e| e.time).collect();
        let avg = |f: fn(&EpisodeSummary) -> f64| episodes.iter().map(f).sum::<f64>() / k;
        let total_steps: f64 = episodes.iter().map(|e| e.time / t.time_step).sum();
        let danger: usize = episodes.iter().map(|e| e.danger_steps).sum();
        let dmin_sum: f64 = episodes.iter().map(|e| e.danger_dmin_sum).sum();
        Self {
            episodes: episodes.len(),
            success_rate: count(Outcome::Success) / k,
            collision_rate: count(Outcome::Collision) / k,
            timeout_rate: count(Outcome::Timeout) / k,
            nav_time: mean(&success_times).unwrap_or(t.time_limit),
            total_reward: avg(|e| e.total_reward),
            danger_frequency: if total_steps > 0.0 { danger as f64 / total_steps } else { 0.0 },
            min_separation_in_danger: if danger > 0 { dmin_sum / danger as f64 } else { 0.0 },
            path_length: avg(|e| e.path_length),
            mean_jerk: avg(|e| e.mean_jerk),
            min_gap: avg(|e| e.min_gap),
            discomfort_rate: avg(|e| e.discomfort_rate),
            intimate_share: avg(|e| e.intimate_share),
            personal_share: avg(|e| e.personal_share),
            mean_empowerment: mean(&episodes.iter().filter_map(|e| e.mean_empowerment).collect::<Vec<f64>>()),
            mean_reach: mean(&episodes.iter().filter_map(|e| e.mean_reach).collect::<Vec<f64>>()),
            mean_map_exact: mean(&episodes.iter().filter_map(|e| e.mean_map_exact).collect::<Vec<f64>>()),
        }
    }

    /// The lines CrowdNav's test.py prints.
    pub fn crowdnav_lines(&self) -> String {
        format!(
            "TEST  has success rate: {:.2}, collision rate: {:.2}, nav time: {:.2}, total reward: {:.4}\n\
             Frequency of being in danger: {:.2} and average min separate distance in danger: {:.2}",
            self.success_rate,
            self.collision_rate,
            self.nav_time,
            self.total_reward,
            self.danger_frequency,
            self.min_separation_in_danger
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_empowerment_stops_at_each_humans_goal() {
        // 3 steps, 2 humans; human 0 reached its goal after 1 step (t = 0.25), human 1 never.
        let e = [1.0, 10.0, 5.0, 20.0, 5.0, 30.0];
        let m = mean_empowerment(&e, 2, &[Some(0.25), None], 0.25).unwrap();
        assert_eq!(m, (1.0 + 20.0) / 2.0);
        assert_eq!(mean_empowerment(&[], 0, &[], 0.25), None);
    }

    #[test]
    fn point_to_segment_distance_cases() {
        // Perpendicular foot inside the segment.
        assert_eq!(point_to_segment_dist(-1.0, 1.0, 1.0, 1.0, 0.0, 0.0), 1.0);
        // Foot beyond the end: distance to the end point.
        assert_eq!(point_to_segment_dist(1.0, 0.0, 2.0, 0.0, 0.0, 0.0), 1.0);
        // Degenerate segment.
        assert_eq!(point_to_segment_dist(3.0, 4.0, 3.0, 4.0, 0.0, 0.0), 5.0);
    }
}
