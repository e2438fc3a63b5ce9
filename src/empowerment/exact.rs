//! Exact empowerment references, by counterfactual simulation (no learning, no Monte Carlo noise).
//!
//! For human k at step t, every action of a discrete set A (`[exact]`: headings x speed fractions
//! of v_pref, plus standing still) is held over a horizon of H steps in a copy of the crowd:
//! - step 0 is the step the world is taking: the others' velocities are the ones they chose from
//!   the state at t (every agent chooses at once), so the first step is the same for every action;
//! - from step 1 on, the others that can touch k's path within H move by their own policy (ORCA or
//!   Linear, as the world's humans), seeing the counterfactual human as they would; the rest keep
//!   their velocity (they cannot reach k, so they change none of its outcomes directly);
//! - the robot keeps its current velocity (its policy is not re-run inside the horizon); the humans
//!   see it only when it is visible;
//! - k stops for good at its last free position when its own step would carry its body into (deeper)
//!   overlap with another agent's, the robot's too, visible or not.
//!
//! Then, per human: **reach** = ln(distinct end cells), **options_free** = the actions that ran
//! their whole horizon unblocked, **map_exact** = ln(distinct next occupancy maps z' at t + 1, the
//! velocities quantised). A deterministic channel a -> y has capacity ln(the number of distinct
//! outputs) (Klyubin, Polani & Nehaniv 2005; Salge, Glackin & Polani 2014), so both logarithms are
//! the empowerment of the channel they name. Plain Rust over the ORCA core: deterministic.

use crate::config::{Config, ExactConfig, HumanPolicyKind};
use crate::empowerment::occupancy::{MapFrame, OccupancyMapConfig, occupancy_map};
use crate::metrics::{ExactValues, point_to_segment_dist};
use crate::orca::OrcaAgent;
use crate::orca::crowdnav::{CrowdNavOrca, CrowdNavOrcaParams, ObservedAgent, linear_velocity, observed};
use crate::walls::Walls;

/// An agent's state at t, as the references need it: what CrowdNav's ORCA knows of an agent.
pub use crate::orca::crowdnav::SelfState as Agent;

/// How a human other than the one scored moves after the first step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Moves {
    /// By the crowd's policy.
    Policy,
    /// Holding its first-step velocity (a human a person drives).
    Held,
}

/// The crowd at step t: every human's state and the velocity it takes over step t, and the robot.
#[derive(Clone, Copy, Debug)]
pub struct Crowd<'a> {
    pub humans: &'a [Agent],
    /// Each human's velocity over step t (already chosen by its policy, or commanded).
    pub actions: &'a [[f64; 2]],
    /// Each human's way of moving after step 0 (empty: all by policy).
    pub moves: &'a [Moves],
    /// The robot and whether the humans see it; none in the no-robot world.
    pub robot: Option<(Agent, bool)>,
    /// Each human's map heading at t (used in the heading frame when an action stands still).
    pub headings: &'a [f64],
    /// The scene's walls: an action that would walk into one is blocked there.
    pub walls: &'a Walls,
}

/// A [`Crowd`] that owns its data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OwnedCrowd {
    pub humans: Vec<Agent>,
    pub actions: Vec<[f64; 2]>,
    pub moves: Vec<Moves>,
    pub robot: Option<(Agent, bool)>,
    pub headings: Vec<f64>,
    pub walls: std::sync::Arc<Walls>,
}

impl OwnedCrowd {
    pub fn view(&self) -> Crowd<'_> {
        Crowd {
            humans: &self.humans,
            actions: &self.actions,
            moves: &self.moves,
            robot: self.robot,
            headings: &self.headings,
            walls: &self.walls,
        }
    }
}

/// One human's options: where each action of A ends and whether it ran unblocked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Per action (A's order: standing still first, then speed by speed, heading by heading).
    pub ends: Vec<[f64; 2]>,
    pub free: Vec<bool>,
    /// Distinct end cells.
    pub cells: usize,
    /// Distinct next maps.
    pub maps: usize,
}

/// Computes the references for the humans of a world (buffers kept between calls).
#[derive(Clone, Debug)]
pub struct ExactScorer {
    config: ExactConfig,
    map: OccupancyMapConfig,
    orca_params: CrowdNavOrcaParams,
    policy: HumanPolicyKind,
    time_step: f64,
    /// The action set as fractions of v_pref: unit direction times speed fraction.
    actions: Vec<[f64; 2]>,
    orca: CrowdNavOrca,
    scratch: Scratch,
}

#[derive(Clone, Debug, Default)]
struct Scratch {
    positions: Vec<[f64; 2]>,
    velocities: Vec<[f64; 2]>,
    next: Vec<[f64; 2]>,
    relevant: Vec<usize>,
    agents: Vec<OrcaAgent>,
    cells: Vec<(i64, i64)>,
    maps: Vec<Vec<i32>>,
    map: Vec<f32>,
}

impl ExactScorer {
    /// The references of a world run under `config`, with next maps shaped as `map`.
    pub fn new(config: &Config, map: OccupancyMapConfig) -> Self {
        let exact = config.exact.clone();
        let mut actions = vec![[0.0, 0.0]];
        for &speed in &exact.speeds {
            for h in 0..exact.headings {
                let angle = std::f64::consts::TAU * h as f64 / exact.headings as f64;
                actions.push([angle.cos() * speed, angle.sin() * speed]);
            }
        }
        Self {
            config: exact,
            // map_exact counts the paper's three channels whichever estimator runs beside it: a
            // walls channel would make the reference depend on that choice.
            map: OccupancyMapConfig { walls: false, ..map },
            orca_params: crate::orca::crowdnav::CrowdNavOrcaParams {
                neighbor_dist: config.orca.neighbor_dist,
                max_neighbors: config.orca.max_neighbors.max(0) as usize,
                time_horizon: config.orca.time_horizon,
                time_horizon_obst: config.orca.time_horizon_obst,
                safety_space: 0.0,
                max_speed: config.orca.max_speed,
                strict_max_speed: config.orca.strict_max_speed,
            },
            policy: config.humans.policy,
            time_step: config.env.time_step,
            actions,
            orca: CrowdNavOrca::default(),
            scratch: Scratch::default(),
        }
    }

    /// The number of actions in A.
    pub fn actions(&self) -> usize {
        self.actions.len()
    }

    /// Every human's references, in index order, into `out`.
    pub fn score(&mut self, crowd: &Crowd, out: &mut Vec<ExactValues>) {
        out.clear();
        for k in 0..crowd.humans.len() {
            let values = self.values_of(crowd, k);
            out.push(values);
        }
    }

    /// Human `k`'s references.
    pub fn values_of(&mut self, crowd: &Crowd, k: usize) -> ExactValues {
        let options = self.options(crowd, k);
        ExactValues {
            reach: (options.cells as f64).ln(),
            options_free: options.free.iter().filter(|&&f| f).count() as u32,
            map_exact: (options.maps as f64).ln(),
        }
    }

    /// Human `k`'s options: each action's end point and whether it ran free, and the counts.
    pub fn options(&mut self, crowd: &Crowd, k: usize) -> Options {
        let me = crowd.humans[k];
        let mut options = Options::default();
        self.scratch.cells.clear();
        self.scratch.maps.clear();
        for a in 0..self.actions.len() {
            let u = self.actions[a];
            let velocity = [u[0] * me.v_pref, u[1] * me.v_pref];
            let (end, first, free) = self.hold(crowd, k, velocity);
            let cell = |d: f64| (d / self.config.cell + 0.5).floor() as i64;
            self.scratch.cells.push((cell(end[0] - me.position[0]), cell(end[1] - me.position[1])));
            let map = self.next_map(crowd, k, first, velocity);
            self.scratch.maps.push(map);
            options.ends.push(end);
            options.free.push(free);
        }
        options.cells = count_distinct(&mut self.scratch.cells);
        options.maps = count_distinct(&mut self.scratch.maps);
        options
    }

    /// Human k's next map z' when it takes `velocity` over step t and ends it at `first`
    /// (its start, where that step was blocked), the velocities quantised.
    fn next_map(&mut self, crowd: &Crowd, k: usize, first: [f64; 2], velocity: [f64; 2]) -> Vec<i32> {
        let dt = self.time_step;
        let me = crowd.humans[k];
        let moved = first != me.position;
        let v = if moved { velocity } else { [0.0, 0.0] };
        let heading = if moved && self.map.frame == MapFrame::Heading {
            v[1].atan2(v[0])
        } else {
            crowd.headings.get(k).copied().unwrap_or(0.0)
        };
        let step = |a: &Agent, v: [f64; 2]| ([a.position[0] + v[0] * dt, a.position[1] + v[1] * dt], v);
        let others = crowd
            .humans
            .iter()
            .zip(crowd.actions)
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, (h, &a))| step(h, a));
        let robot = crowd.robot.filter(|_| self.map.include_robot).map(|(r, _)| step(&r, r.velocity));
        occupancy_map(&self.map, first, heading, others.chain(robot), crowd.walls, &mut self.scratch.map);
        let q = self.config.quantum as f32;
        let cells = self.map.cells();
        self.scratch
            .map
            .iter()
            .enumerate()
            .map(|(i, &x)| if i < cells { x as i32 } else { (x / q).round() as i32 })
            .collect()
    }

    /// Holds `velocity` for human k over the horizon: its end point, where the first step left it,
    /// and whether no step was blocked.
    fn hold(&mut self, crowd: &Crowd, k: usize, velocity: [f64; 2]) -> ([f64; 2], [f64; 2], bool) {
        let dt = self.time_step;
        let steps = self.config.steps(dt);
        let me = crowd.humans[k];
        let n = crowd.humans.len();
        let horizon = steps as f64 * dt;
        let path_end = [me.position[0] + velocity[0] * horizon, me.position[1] + velocity[1] * horizon];
        let s = &mut self.scratch;
        // The humans that can touch k's path within the horizon move by their policy after step 0.
        // Whether human j, at `q`, can still reach the rest of k's path (from `from`) within `left` s.
        let reaches = |j: usize, q: [f64; 2], from: [f64; 2], left: f64| {
            let h = &crowd.humans[j];
            let speed = h.v_pref.max(norm(crowd.actions[j])) * 1.01 + 1e-6;
            let d = point_to_segment_dist(from[0], from[1], path_end[0], path_end[1], q[0], q[1]);
            d - me.radius - h.radius <= speed * left
        };
        s.relevant.clear();
        for (j, h) in crowd.humans.iter().enumerate() {
            if j != k
                && crowd.moves.get(j) != Some(&Moves::Held)
                && reaches(j, h.position, me.position, horizon)
            {
                s.relevant.push(j);
            }
        }
        s.positions.clear();
        s.positions.extend(crowd.humans.iter().map(|h| h.position));
        s.velocities.clear();
        s.velocities.extend(crowd.actions.iter().copied());
        let mut robot = crowd.robot.map(|(r, visible)| (r.position, r.velocity, r.radius, visible));
        let mut p = me.position;
        let mut first = me.position;
        for step in 0..steps {
            if step > 0 {
                // The others choose from the state now, k moving at `velocity`; those that can no
                // longer reach the rest of its path keep their velocity from here on.
                s.velocities[k] = velocity;
                let left = (steps - step) as f64 * dt;
                let positions = &s.positions;
                s.relevant.retain(|&j| reaches(j, positions[j], p, left));
                if !s.relevant.is_empty() {
                    s.agents.clear();
                    let agent = |position, velocity, radius| {
                        observed(&ObservedAgent { position, velocity, radius }, &self.orca_params)
                    };
                    for j in 0..n {
                        s.agents.push(agent(s.positions[j], s.velocities[j], crowd.humans[j].radius));
                    }
                    if let Some((position, velocity, radius, true)) = robot {
                        s.agents.push(agent(position, velocity, radius));
                    }
                    for &j in &s.relevant {
                        let h = crowd.humans[j];
                        let state = Agent { position: s.positions[j], velocity: s.velocities[j], ..h };
                        s.next.push(match self.policy {
                            HumanPolicyKind::Orca => self.orca.action_in(
                                &mut s.agents,
                                j,
                                &state,
                                crowd.walls.orca(),
                                &self.orca_params,
                                dt,
                            ),
                            HumanPolicyKind::Linear => linear_velocity(state.position, h.goal, h.v_pref),
                        });
                    }
                    for (i, &j) in s.relevant.iter().enumerate() {
                        s.velocities[j] = s.next[i];
                    }
                    s.next.clear();
                }
            }
            for j in (0..n).filter(|&j| j != k) {
                let (q, v) = (s.positions[j].into(), s.velocities[j].into());
                s.positions[j] = crowd.walls.moved(q, v, crowd.humans[j].radius, dt).to_array();
            }
            if let Some((q, v, _, _)) = &mut robot {
                *q = [q[0] + v[0] * dt, q[1] + v[1] * dt];
            }
            let proposed = [p[0] + velocity[0] * dt, p[1] + velocity[1] * dt];
            let others = (0..n)
                .filter(|&j| j != k)
                .map(|j| (s.positions[j], crowd.humans[j].radius))
                .chain(robot.map(|(q, _, r, _)| (q, r)));
            let blocked = others.into_iter().any(|(q, r)| {
                let after = dist(proposed, q);
                after < me.radius + r && after < dist(p, q)
            });
            // A wall blocks k as the world's move would stop it there.
            let walled = !crowd.walls.is_empty()
                && crowd.walls.sweep(p.into(), [velocity[0] * dt, velocity[1] * dt].into(), me.radius) < 1.0;
            if blocked || walled {
                return (p, first, false);
            }
            p = proposed;
            s.positions[k] = p;
            if step == 0 {
                first = p;
            }
        }
        (p, first, true)
    }
}

fn norm(v: [f64; 2]) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1]])
}

fn count_distinct<T: Ord>(items: &mut Vec<T>) -> usize {
    items.sort_unstable();
    items.dedup();
    items.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn human(position: [f64; 2], goal: [f64; 2]) -> Agent {
        Agent { position, velocity: [0.0, 0.0], goal, radius: 0.3, v_pref: 1.0 }
    }

    fn far_robot(visible: bool) -> Option<(Agent, bool)> {
        Some((human([0.0, -20.0], [0.0, 20.0]), visible))
    }

    fn score(humans: &[Agent], actions: &[[f64; 2]], robot: Option<(Agent, bool)>) -> Vec<ExactValues> {
        let mut scorer = ExactScorer::new(&Config::default(), OccupancyMapConfig::default());
        let crowd = Crowd { humans, actions, moves: &[], robot, headings: &[], walls: &Walls::default() };
        let mut out = Vec::new();
        scorer.score(&crowd, &mut out);
        out
    }

    #[test]
    fn a_lone_human_has_every_option_and_an_empty_map() {
        let ln33 = 33f64.ln();
        for (velocity, goal) in [([1.0, 0.0], [10.0, 0.0]), ([0.0, 0.0], [0.0, 0.0])] {
            let mut h = human([0.0, 0.0], goal);
            h.velocity = velocity;
            let v = score(&[h], &[velocity], far_robot(false));
            assert!((v[0].reach - ln33).abs() < 1e-12, "{v:?}");
            assert_eq!(v[0].options_free, 33);
            assert_eq!(v[0].map_exact, 0.0);
        }
    }

    #[test]
    fn a_human_boxed_in_by_eight_has_fewer_options() {
        let mut humans = vec![human([0.0, 0.0], [0.0, 0.0])];
        for i in 0..8 {
            let a = std::f64::consts::TAU * i as f64 / 8.0;
            let p = [0.75 * a.cos(), 0.75 * a.sin()];
            humans.push(human(p, p));
        }
        let actions = vec![[0.0, 0.0]; 9];
        let v = score(&humans, &actions, far_robot(false));
        assert!(v[0].reach < 33f64.ln() - 0.5, "{:?}", v[0]);
        assert!(v[0].options_free < 33, "{:?}", v[0]);
        // Standing still is always free.
        assert!(v[0].options_free >= 1, "{:?}", v[0]);
    }

    #[test]
    fn the_robot_in_the_way_blocks_even_when_invisible() {
        let h = human([0.0, 0.0], [0.0, 0.0]);
        let robot = Agent { position: [0.7, 0.0], ..human([0.7, 0.0], [0.7, 0.0]) };
        let with = score(&[h], &[[0.0, 0.0]], Some((robot, false)));
        let without = score(&[h], &[[0.0, 0.0]], None);
        assert_eq!(without[0].options_free, 33);
        assert!(with[0].options_free < 33 && with[0].reach < without[0].reach, "{with:?}");
    }

    #[test]
    fn every_action_is_tried_once_and_standing_is_first() {
        let scorer = ExactScorer::new(&Config::default(), OccupancyMapConfig::default());
        assert_eq!(scorer.actions(), 33);
        assert_eq!(scorer.actions[0], [0.0, 0.0]);
    }
}
