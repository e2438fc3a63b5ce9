//! The components of a crowd: humans and the robot are entities carrying these.

use bevy::math::DVec2;
use bevy::prelude::*;

use crate::policy::{FullState, RobotPolicy};

/// A human; `index` is its place in CrowdNav's list of humans (observation order).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Human {
    pub index: usize,
}

/// The robot.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Robot;

/// Position (m), kept in `f64` as CrowdNav keeps it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Position(pub DVec2);

/// Velocity (m/s) taken over the last step.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity(pub DVec2);

/// Where the agent is heading now: its goal, or the next point of its route.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Goal(pub DVec2);

/// What a human heads for after its [`Goal`], in order, the last its own goal (a scene's route:
/// a doorway, a corner). Within [`WAYPOINT_REACHED`] of a route point, it heads for the next.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct Route(pub Vec<DVec2>);

/// How near (m) a human comes to a point of its route before it heads for the next.
pub const WAYPOINT_REACHED: f64 = 0.4;

/// Body radius (m).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Radius(pub f64);

/// Preferred speed v_pref (m/s), also the agent's max speed.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct PrefSpeed(pub f64);

/// CrowdNav's `theta`: a holonomic agent keeps its initial heading.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Heading(pub f64);

/// The velocity chosen in this step's act phase, applied in the move phase.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Action(pub DVec2);

/// A human a person drives (the visualiser's "be the human"): its velocity is this commanded
/// one, clipped to its v_pref, instead of its policy's; everyone else sees it as any human.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Controlled(pub DVec2);

/// When a human first reached its goal (s), if it has.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ReachedGoal(pub Option<f64>);

/// Whether humans see (and so avoid) the robot.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Visible(pub bool);

/// The robot's policy; replace it to switch policies, even mid-episode.
#[derive(Component)]
pub struct RobotBrain(pub Box<dyn RobotPolicy>);

/// Components read together to form an agent's state.
pub type AgentStateQuery = (
    &'static Position,
    &'static Velocity,
    &'static Goal,
    &'static Radius,
    &'static PrefSpeed,
    &'static Heading,
);

/// An agent's full state from its components.
pub fn full_state(
    (p, v, g, r, s, h): (&Position, &Velocity, &Goal, &Radius, &PrefSpeed, &Heading),
) -> FullState {
    FullState { position: p.0, velocity: v.0, radius: r.0, goal: g.0, v_pref: s.0, theta: h.0 }
}
