//! Human empowerment, as plain functions over plain data (no ECS): each human's occupancy map,
//! the source / transition / planning networks (burn: model, data, training, inference) and the
//! estimate E_hat. The simulation's scoring system (`sim::scoring`) calls the estimator each step.

pub mod config;
pub mod data;
pub mod domain;
pub mod exact;
pub mod inference;
pub mod model;
pub mod occupancy;
#[cfg(not(target_arch = "wasm32"))]
pub mod training;

pub use crate::metrics::measures::{self, Measure, Measures};
pub use config::{EstimatorConfig, SourceMode, TransitionKind};
pub use exact::ExactScorer;
pub use inference::Estimator;
pub use occupancy::{MapFrame, OccupancyMapConfig, occupancy_map};
