//! Batch runs over seeds: many episodes in parallel (one world per thread), results files, and
//! the paper's whole experiment (`experiment`: stages, figures, report).

pub mod cells;
pub mod episodes;
pub mod error;
pub mod eval;
pub mod figures;
pub mod paper;
pub mod plan;
pub mod progress;
pub mod render;
pub mod shards;
pub mod stage_files;
pub mod statistics;
pub mod study;
pub mod study_config;
pub mod study_report;
pub mod tables;
pub mod validity;

pub use error::ExperimentError;
pub use eval::{EvalOptions, EvalOutput, run_eval};
pub use plan::Shard;
pub use progress::ExperimentProgress;
pub use shards::merge_slices;
pub use study::{StageTiming, run_experiment};
pub use study_config::ExperimentConfig;
