//! EmpowerNav: CrowdNav-exact crowd simulation, robot navigation policies, and human empowerment.
//!
//! - [`orca`]: RVO2's ORCA in `f32` (no bevy);
//! - [`scenario`]: CrowdNav's scene generators and numpy's RNG stream;
//! - [`config`]: the TOML configuration and its validation;
//! - [`policy`]: robot and human policies behind one seam;
//! - [`sim`]: the bevy ECS world and its step schedule;
//! - [`metrics`]: per-episode metrics and CrowdNav's summary.

pub mod config;
pub mod empowerment;
pub mod experiment;
#[cfg(feature = "gui")]
pub mod gui;
pub mod learn;
pub mod live;
pub mod metrics;
pub mod orca;
pub mod policy;
pub mod scenario;
pub mod sim;
pub mod stats;

pub use config::Config;
pub use sim::{EpisodeRunner, SimStep};
