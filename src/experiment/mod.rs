//! Batch runs over seeds: many episodes in parallel (one world per thread), results files, and
//! the paper's whole experiment (`experiment`: stages, figures, report).

pub mod bench;
pub mod eval;
pub mod figures;
pub mod output;
pub mod study;
pub mod study_config;
pub mod study_report;

pub use eval::{EvalOptions, EvalOutput, SeedSpec, run_eval};
pub use study::{ExperimentError, ExperimentProgress, StageTiming, run_experiment};
pub use study_config::ExperimentConfig;
