//! Batch runs over seeds: many episodes in parallel (one world per thread), results files.

pub mod bench;
pub mod eval;
pub mod output;

pub use eval::{EvalOptions, EvalOutput, SeedSpec, run_eval};
