//! ORCA (optimal reciprocal collision avoidance) as RVO2 computes it, in `f32`.
//!
//! A line-for-line port of RVO2 (van den Berg et al.): neighbours (the `max_neighbors` nearest
//! agents within `neighbor_dist`; obstacle edges within `time_horizon_obst * max_speed + radius`),
//! ORCA half-planes, and `linear_program_1/2/3`. Two forms use this one solver: RVO2's reciprocal
//! [`Simulator`], and CrowdNav's per-agent form in [`crowdnav`]. No bevy here.

// Conditions are written as RVO2 writes them (`s >= 0 && s < 1`), so each line maps to the C++.
#![allow(clippy::manual_range_contains)]

pub mod agent;
pub mod crowdnav;
pub mod linear_program;
pub mod obstacle;
pub mod replay;
pub mod simulator;
pub mod vector2;

pub use agent::{OrcaAgent, OrcaScratch, compute_new_velocity};
pub use linear_program::Line;
pub use obstacle::Obstacles;
pub use simulator::Simulator;
pub use vector2::Vector2;

/// RVO2's `RVO_EPSILON`: "a sufficiently small positive number".
pub const RVO_EPSILON: f32 = 0.00001;
