//! Everything that reaches the disk goes through here: atomic file writes (a temporary file
//! beside the target, then a rename, so an interrupt never leaves a half-written file), folders
//! committed whole, and model folders (weights + the config they were trained with), loaded only
//! when the weights fit that config exactly.

use std::io::Write;
use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::store::{BurnpackStore, ModuleSnapshot};

/// A model folder's config file (the config the weights were trained with).
pub const CONFIG_FILE: &str = "config.toml";
/// A model folder's training record (losses, validations, time).
pub const RECORD_FILE: &str = "record.json";

/// What can go wrong reading or writing files; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: no such weights file; {fix}")]
    MissingWeights { path: String, fix: String },
    #[error(
        "{name}: does not match its config.toml or is damaged ({message}); retrain, or keep the config and weights of one training run together"
    )]
    Damaged { name: String, message: String },
    #[error(
        "{name}: does not match its config.toml (missing {missing:?}, unexpected {unexpected:?}, errors {errors:?}); retrain, or use the config it was trained with"
    )]
    Mismatch { name: String, missing: Vec<String>, unexpected: Vec<String>, errors: Vec<String> },
    #[error("{path}: {message}")]
    Config { path: String, message: String },
    #[error("{0}: exists and is not a folder; name a folder (it is created if missing)")]
    NotAFolder(PathBuf),
}

impl StoreError {
    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> Self + '_ {
        move |source| Self::Io { path: path.to_path_buf(), source }
    }
}

/// Writes `contents` to `path` through a temporary file and a rename (creating the folder).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), StoreError> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(StoreError::io(dir))?;
    let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(contents)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(StoreError::io(path))
}

/// Checks that `dir` can become a folder of results: it is a folder, or its nearest existing
/// ancestor is a folder that files can be written into. Nothing is left behind, so a run can refuse
/// a bad output folder before its work, and still write nothing when it fails later.
pub fn check_writable_folder(dir: &Path) -> Result<(), StoreError> {
    let mut existing = dir;
    while !existing.exists() {
        match existing.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => existing = parent,
            _ => {
                existing = Path::new(".");
                break;
            }
        }
    }
    if !existing.is_dir() {
        return Err(StoreError::NotAFolder(existing.to_path_buf()));
    }
    let probe = existing.join(format!(".empowernav-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(StoreError::io(existing))?;
    std::fs::remove_file(&probe).map_err(StoreError::io(&probe))
}

/// [`write_atomic`] for text.
pub fn write_text(path: &Path, text: &str) -> Result<(), StoreError> {
    write_atomic(path, text.as_bytes())
}

/// The staging folder for [`commit_folder`]: `final_dir` with `.tmp` appended, emptied.
pub fn begin_folder(final_dir: &Path) -> Result<PathBuf, StoreError> {
    let mut name = final_dir.as_os_str().to_owned();
    name.push(".tmp");
    let tmp = PathBuf::from(name);
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(StoreError::io(&tmp))?;
    Ok(tmp)
}

/// Replaces `final_dir` by the folder [`begin_folder`] made, whole: an interrupt leaves the old
/// folder or the new one, never a mix.
pub fn commit_folder(final_dir: &Path) -> Result<(), StoreError> {
    let mut name = final_dir.as_os_str().to_owned();
    name.push(".tmp");
    let _ = std::fs::remove_dir_all(final_dir);
    std::fs::rename(PathBuf::from(name), final_dir).map_err(StoreError::io(final_dir))
}

/// Removes `final_dir` and its staging folder.
pub fn remove_folder(final_dir: &Path) {
    let mut name = final_dir.as_os_str().to_owned();
    name.push(".tmp");
    let _ = std::fs::remove_dir_all(final_dir);
    let _ = std::fs::remove_dir_all(PathBuf::from(name));
}

/// Saves a module's weights (burnpack), atomically.
pub fn save_weights<M: Module>(module: &M, path: &Path) -> Result<(), StoreError> {
    let damaged = |message: String| StoreError::Damaged { name: path.display().to_string(), message };
    let mut store = BurnpackStore::from_bytes(None);
    module.save_into(&mut store).map_err(|e| damaged(e.to_string()))?;
    let bytes = store.get_bytes().map_err(|e| damaged(e.to_string()))?;
    write_atomic(path, &bytes)
}

/// Loads weights into `module`, refusing a file whose tensors do not fit it exactly. `fix` says
/// how to get the file when it is missing (e.g. the training command).
pub fn load_weights<M: Module>(module: &mut M, path: &Path, fix: &str) -> Result<(), StoreError> {
    if !path.is_file() {
        return Err(StoreError::MissingWeights { path: path.display().to_string(), fix: fix.into() });
    }
    load_from_store(module, &mut BurnpackStore::from_file(path), &path.display().to_string())
}

/// Loads weights embedded in the binary (the browser build has no file system).
pub fn load_weights_static<M: Module>(
    module: &mut M,
    bytes: &'static [u8],
    name: &str,
) -> Result<(), StoreError> {
    load_from_store(module, &mut BurnpackStore::from_static(bytes), name)
}

fn load_from_store<M: Module>(
    module: &mut M,
    store: &mut BurnpackStore,
    name: &str,
) -> Result<(), StoreError> {
    let result = module
        .load_from(store)
        .map_err(|e| StoreError::Damaged { name: name.into(), message: e.to_string() })?;
    if !result.errors.is_empty() || !result.missing.is_empty() || !result.unused.is_empty() {
        return Err(StoreError::Mismatch {
            name: name.into(),
            missing: result.missing.iter().map(|m| m.0.clone()).collect(),
            unexpected: result.unused.clone(),
            errors: result.errors.iter().map(|e| e.to_string()).collect(),
        });
    }
    Ok(())
}

/// Writes a trained model folder: `weights_name`, `config.toml` (TOML of `config`) and
/// `record.json`, each atomically.
pub fn save_model_folder<M: Module>(
    dir: &Path,
    weights_name: &str,
    model: &M,
    config: &impl serde::Serialize,
    record: &impl serde::Serialize,
) -> Result<(), StoreError> {
    std::fs::create_dir_all(dir).map_err(StoreError::io(dir))?;
    save_weights(model, &dir.join(weights_name))?;
    let config_path = dir.join(CONFIG_FILE);
    let text = toml::to_string(config).map_err(|e| StoreError::Config {
        path: config_path.display().to_string(),
        message: e.to_string(),
    })?;
    write_text(&config_path, &text)?;
    write_text(&dir.join(RECORD_FILE), &serde_json::to_string_pretty(record).expect("a record serializes"))
}

/// A model folder's `config.toml`, parsed by `parse` (which refuses unknown keys and checks
/// ranges); the error names the file.
pub fn read_model_config<C>(
    dir: &Path,
    parse: impl FnOnce(&str) -> Result<C, crate::config::ConfigError>,
) -> Result<C, StoreError> {
    let path = dir.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(StoreError::io(&path))?;
    parse(&text).map_err(|e| StoreError::Config { path: path.display().to_string(), message: e.to_string() })
}
