//! Batch runs over seeds: many episodes in parallel (one world per thread), results files, and
//! the paper's whole experiment (`experiment`: stages, figures, report).

pub mod cells;
pub mod error;
pub mod eval;
pub mod progress;
pub mod render;
pub mod study;
pub mod tradeoff;
pub mod validity;

pub use error::ExperimentError;
pub use eval::{EvalOptions, EvalOutput, run_eval};
pub use progress::ExperimentProgress;
pub use study::config::ExperimentConfig;
pub use study::plan::Shard;
pub use study::shards::merge_slices;
pub use study::{StageTiming, run_experiment};
