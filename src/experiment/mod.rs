//! Batch runs over seeds: many episodes in parallel (one world per thread), results files, and
//! the paper's whole experiment (`experiment`: stages, figures, report).

pub mod episodes;
pub mod eval;
pub mod figures;
pub mod output;
pub mod paper;
pub mod plan;
pub mod render;
pub mod shards;
pub mod stage_files;
pub mod statistics;
pub mod study;
pub mod study_config;
pub mod study_report;
pub mod tables;
pub mod validity;

pub use eval::{EvalOptions, EvalOutput, run_eval};
pub use plan::Shard;
pub use shards::merge_slices;
pub use stage_files::{ExperimentError, ExperimentProgress};
pub use study::{StageTiming, run_experiment};
pub use study_config::ExperimentConfig;
