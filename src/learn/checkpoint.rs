//! Checkpoints of a training run: networks, optimizer states, replay memory and the loop's state,
//! written into `checkpoint.tmp/` and renamed to `checkpoint/` whole, so an interrupt leaves either
//! the previous checkpoint or the new one, never a mix.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::{ModuleOptimizer, OptimizerRecord};
use burn::store::{BurnpackStore, ModuleSnapshot};

const DIR: &str = "checkpoint";
const TMP: &str = "checkpoint.tmp";

/// The finished checkpoint folder inside a training run's output folder.
pub fn dir(out: &Path) -> PathBuf {
    out.join(DIR)
}

/// An empty folder to write the next checkpoint into.
pub fn begin(out: &Path) -> Result<PathBuf, String> {
    let tmp = out.join(TMP);
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    Ok(tmp)
}

/// Makes the folder from [`begin`] the checkpoint.
pub fn commit(out: &Path) -> Result<(), String> {
    let (tmp, dir) = (out.join(TMP), dir(out));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::rename(&tmp, &dir).map_err(|e| format!("{}: {e}", dir.display()))
}

/// Removes the checkpoint once the run has written its final model.
pub fn remove(out: &Path) {
    let _ = std::fs::remove_dir_all(dir(out));
    let _ = std::fs::remove_dir_all(out.join(TMP));
}

/// Saves a module's weights (atomically: a temporary file renamed).
pub fn save_module<M: Module>(module: &M, path: &Path) -> Result<(), String> {
    let tmp = path.with_extension("bpk.tmp");
    let mut store = BurnpackStore::from_file(&tmp).overwrite(true);
    module.save_into(&mut store).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Loads weights into `module`, refusing a file whose tensors do not fit it exactly.
pub fn load_module<M: Module>(module: &mut M, path: &Path) -> Result<(), String> {
    if !path.is_file() {
        return Err(format!("{}: no such weights file", path.display()));
    }
    load_from_store(module, &mut BurnpackStore::from_file(path), &path.display().to_string())
}

/// Loads weights embedded in the binary (the browser build has no file system).
pub fn load_module_static<M: Module>(module: &mut M, bytes: &'static [u8], name: &str) -> Result<(), String> {
    load_from_store(module, &mut BurnpackStore::from_static(bytes), name)
}

fn load_from_store<M: Module>(module: &mut M, store: &mut BurnpackStore, name: &str) -> Result<(), String> {
    let result = module
        .load_from(store)
        .map_err(|e| format!("{name}: does not match its config.toml or is damaged ({e})"))?;
    if !result.errors.is_empty() || !result.missing.is_empty() || !result.unused.is_empty() {
        return Err(format!(
            "{name}: does not match its config.toml (missing {:?}, unexpected {:?}); retrain, or use the \
             config it was trained with",
            result.missing.iter().map(|m| &m.0).collect::<Vec<_>>(),
            result.unused
        ));
    }
    Ok(())
}

/// Writes a trained model folder: `weights_name`, `config.toml` and `record.json` (each
/// atomically), and drops the run's checkpoint.
pub fn save_model_folder<M: Module>(
    dir: &Path,
    weights_name: &str,
    model: &M,
    config: &impl serde::Serialize,
    record: &impl serde::Serialize,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    save_module(model, &dir.join(weights_name))?;
    let write = |name: &str, text: String| {
        crate::empowerment::data::write_text(&dir.join(name), &text)
            .map_err(|e| format!("{}: {e}", dir.display()))
    };
    write("config.toml", toml::to_string(config).expect("the config serializes"))?;
    write("record.json", serde_json::to_string(record).expect("the record serializes"))?;
    remove(dir);
    Ok(())
}

/// A model folder's `config.toml`, parsed (unknown keys refused).
pub fn read_model_config<C: serde::de::DeserializeOwned>(dir: &Path) -> Result<C, String> {
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    crate::config::parse_toml(&text).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn save_optimizer(optimizer: &ModuleOptimizer, path: &Path) -> Result<(), String> {
    optimizer.to_record().save(path).map_err(|e| format!("{}: {e:?}", path.display()))
}

pub fn load_optimizer(optimizer: ModuleOptimizer, path: &Path) -> Result<ModuleOptimizer, String> {
    let record = OptimizerRecord::load(path).map_err(|e| format!("{}: {e:?}", path.display()))?;
    Ok(optimizer.load_record(record))
}

/// Little-endian f32s.
pub fn write_f32s(path: &Path, values: &[f32]) -> Result<(), String> {
    let bytes: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn read_f32s(path: &Path) -> Result<Vec<f32>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() % 4 != 0 {
        return Err(format!("{}: truncated", path.display()));
    }
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}
