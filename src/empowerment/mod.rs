//! Human empowerment: occupancy maps, the source / transition / planning networks, training, the
//! estimate E_hat, and the scoring plugin that puts it on every human each step.

pub mod collect;
pub mod config;
pub mod model;
pub mod occupancy;
pub mod sampling;
pub mod scoring;

pub use config::{EstimatorConfig, SourceMode};
pub use occupancy::{MapFrame, OccupancyMapConfig, occupancy_map};
pub mod data;
pub mod inference;
pub mod training;

pub use inference::Estimator;
pub use scoring::{Empowerment, Scoring, ScoringPlugin, TransitionLog};
