//! Checkpoints of a training run: networks, optimizer states, replay memory and the loop's state,
//! written into `checkpoint.tmp/` and renamed to `checkpoint/` whole (the store's folder commit),
//! so an interrupt leaves either the previous checkpoint or the new one, never a mix.

use std::path::{Path, PathBuf};

use burn::optim::{ModuleOptimizer, OptimizerRecord};

use crate::store::{self, StoreError};

/// What can stop a training run.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("{path}: {message}")]
    Checkpoint { path: String, message: String },
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
}

/// The finished checkpoint folder inside a training run's output folder (one a killed commit
/// left aside is put back first, so a resume reads a whole checkpoint).
pub fn dir(out: &Path) -> PathBuf {
    let dir = out.join("checkpoint");
    store::recover_folder(&dir);
    dir
}

/// An empty folder to write the next checkpoint into.
pub fn begin(out: &Path) -> Result<PathBuf, TrainError> {
    Ok(store::begin_folder(&dir(out))?)
}

/// Makes the folder from [`begin`] the checkpoint.
pub fn commit(out: &Path) -> Result<(), TrainError> {
    Ok(store::commit_folder(&dir(out))?)
}

/// Removes the checkpoint once the run has written its final model.
pub fn remove(out: &Path) {
    store::remove_folder(&dir(out));
}

/// A checkpoint's weights file, loaded into `module` (refused unless it fits exactly).
pub fn load_module<M: burn::module::Module>(module: &mut M, path: &Path) -> Result<(), TrainError> {
    Ok(store::load_weights(module, path, "the checkpoint is incomplete: delete it to start over")?)
}

pub fn save_optimizer(optimizer: &ModuleOptimizer, path: &Path) -> Result<(), TrainError> {
    optimizer
        .to_record()
        .save(path)
        .map_err(|e| TrainError::Checkpoint { path: path.display().to_string(), message: format!("{e:?}") })
}

pub fn load_optimizer(optimizer: ModuleOptimizer, path: &Path) -> Result<ModuleOptimizer, TrainError> {
    let record = OptimizerRecord::load(path).map_err(|e| TrainError::Checkpoint {
        path: path.display().to_string(),
        message: format!("{e:?}"),
    })?;
    Ok(optimizer.load_record(record))
}

/// Little-endian f32s.
pub fn write_f32s(path: &Path, values: &[f32]) -> Result<(), TrainError> {
    let bytes: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
    Ok(store::write_atomic(path, &bytes)?)
}

pub fn read_f32s(path: &Path) -> Result<Vec<f32>, TrainError> {
    let bytes = std::fs::read(path).map_err(StoreError::io(path))?;
    if bytes.len() % 4 != 0 {
        return Err(TrainError::Checkpoint { path: path.display().to_string(), message: "truncated".into() });
    }
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}
