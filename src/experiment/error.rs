//! What can stop the experiment (and `eval`, `render`, the validity report): typed, so the CLI
//! tells the user's mistakes (exit 2) from failures of the run (exit 1).

use std::path::Path;

use crate::config::ConfigError;
use crate::scenario::ScenarioError;
use crate::store::StoreError;

#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A model folder that is missing or does not load.
    #[error("{0}")]
    Model(String),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Eval(#[from] super::eval::EvalError),
    #[error("{0}")]
    Io(String),
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A stage file that cannot be read back as written.
    #[error("{0}")]
    Stage(String),
    /// A flag or folder named on the command line that cannot be used (a shard, a slice).
    #[error("{0}")]
    Input(String),
}

pub fn io(path: &Path) -> impl Fn(std::io::Error) -> ExperimentError + '_ {
    move |e| ExperimentError::Io(format!("{}: {e}", path.display()))
}
