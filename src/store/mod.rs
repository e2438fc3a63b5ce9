//! Everything that reaches the disk goes through here: atomic file writes (a temporary file
//! beside the target, then a rename, so an interrupt never leaves a half-written file), folders
//! committed whole, and model folders (weights + the config they were trained with), loaded only
//! when the weights fit that config exactly.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::store::{BurnpackStore, ModuleSnapshot};

pub mod page;

/// A model folder's config file (the config the weights were trained with).
pub const CONFIG_FILE: &str = "config.toml";
/// A model folder's training record (losses, validations, time).
pub const RECORD_FILE: &str = "record.json";
/// A model folder's checksums: `sha256sum` lines for its weights and its config, written with
/// them and checked before they load (`sha256sum -c SHA256SUMS` checks them by hand).
pub const CHECKSUMS_FILE: &str = "SHA256SUMS";

/// What can go wrong reading or writing files; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// (`cause`, not `source`: the message holds it once, and an error chain does not repeat it.)
    #[error("{path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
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
    #[error(
        "{dir}: holds {found} results; this {wanted} run would mix its files with them. Name a new or empty folder"
    )]
    ForeignFolder { dir: PathBuf, found: &'static str, wanted: String },
    #[error("{dir}: files cannot be created here ({cause}); name a folder you can write into")]
    CannotWrite { dir: PathBuf, cause: std::io::Error },
    #[error(
        "{0}: exists and is not a regular file (a device, FIFO, link or folder); name a new or regular file"
    )]
    NotARegularFile(PathBuf),
    #[error(
        "{path}: damaged (its SHA-256 is {found}, {CHECKSUMS_FILE} says {expected}); retrain, or restore the folder"
    )]
    Corrupt { path: String, expected: String, found: String },
    #[error(
        "{dir}: no {CHECKSUMS_FILE} entry for {file}, so its integrity cannot be checked; retrain to write one"
    )]
    NoChecksum { dir: String, file: String },
    #[error("{name}: tensor {tensor} holds a NaN or infinite value; retrain (the run diverged)")]
    NonFinite { name: String, tensor: String },
    /// A file the browser page was to fetch beside the module (`page`).
    #[error("data/{path}: {problem}; serve web/dist/ whole, as web/build.sh writes it")]
    PageFile { path: String, problem: String },
}

impl StoreError {
    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> Self + '_ {
        move |cause| Self::Io { path: path.to_path_buf(), cause }
    }
}

/// Refuses a target that exists and is not a regular file: a rename over a device node, FIFO or
/// symbolic link would replace it (as root, `--json /dev/full` would destroy `/dev/full`).
pub fn check_target(path: &Path) -> Result<(), StoreError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => Err(StoreError::NotARegularFile(path.to_path_buf())),
        _ => Ok(()),
    }
}

/// Writes `contents` to `path` through a temporary file and a rename (creating the folder), so an
/// interrupt leaves the old file or the new one; the folder is synced after the rename, so the
/// new name survives a crash.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), StoreError> {
    check_target(path)?;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(StoreError::io(dir))?;
    let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    replace_by_temporary(dir, &file_name, path, contents).map_err(StoreError::io(path))
}

/// tempfile's temporary: a fresh name created exclusively (two threads or two runs never share
/// one), removed if the write fails. Its prefix holds this process's pid, so that
/// [`clear_stale_temporaries`] can tell a killed run's temporary from a live one's.
#[cfg(not(target_arch = "wasm32"))]
fn replace_by_temporary(dir: &Path, file_name: &str, path: &Path, contents: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let prefix = format!(".{file_name}.tmp-{}-", std::process::id());
    let mut tmp = tempfile::Builder::new().prefix(&prefix).tempfile_in(dir)?;
    tmp.write_all(contents)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    // The rename is durable once the folder is.
    std::fs::File::open(dir).and_then(|d| d.sync_all()).or(Ok(()))
}

/// The browser build has no disk to write to.
#[cfg(target_arch = "wasm32")]
fn replace_by_temporary(_: &Path, _: &str, _: &Path, _: &[u8]) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// The kinds of results folder, each by the file that marks it: `eval --out` writes
/// `summary.json`, the experiment (and merge) `stages.json`, `experiment --shard` `slice.json`,
/// `empowerment validate` `validity.json`.
pub const FOLDER_KINDS: [(&str, &str); 5] = [
    ("experiment", "stages.json"),
    ("scenarios", "scenarios.json"),
    ("slice", "slice.json"),
    ("eval", "summary.json"),
    ("validity", "validity.json"),
];

/// Refuses `dir` where it holds another kind of results than `kind` (an eval folder as a merge's
/// `--out`, a merge into a slice folder): writing there would mix two result sets. A missing or
/// empty folder, or one of the same kind, is fine.
pub fn check_folder_kind(dir: &Path, kind: &str) -> Result<(), StoreError> {
    for (other, marker) in FOLDER_KINDS {
        if other != kind && dir.join(marker).exists() {
            return Err(StoreError::ForeignFolder {
                dir: dir.to_path_buf(),
                found: other,
                wanted: kind.to_string(),
            });
        }
    }
    Ok(())
}

/// An advisory lock on a folder (`flock` on the folder itself), held until dropped: a second run
/// writing into the same folder waits for the first, so their files never mix.
pub struct FolderLock(#[allow(dead_code)] std::fs::File);

/// Locks `dir` (created if missing), waiting, with a line on stderr, while another run holds it.
pub fn lock_folder(dir: &Path) -> Result<FolderLock, StoreError> {
    std::fs::create_dir_all(dir).map_err(StoreError::io(dir))?;
    let file = std::fs::File::open(dir).map_err(StoreError::io(dir))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            eprintln!("{}: another empowernav run is writing here; waiting for it to finish", dir.display());
            file.lock().map_err(StoreError::io(dir))?;
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(StoreError::io(dir)(e)),
    }
    Ok(FolderLock(file))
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
    std::fs::write(&probe, b"")
        .map_err(|e| StoreError::CannotWrite { dir: existing.to_path_buf(), cause: e })?;
    std::fs::remove_file(&probe).map_err(StoreError::io(&probe))
}

/// Writes a set of files into `dir` that belongs together (one run's results): stale temporaries
/// of runs that died are removed, the old set's `SHA256SUMS` goes first (from then on the folder
/// reads as incomplete), each file is written atomically, and a new `SHA256SUMS` listing them all
/// comes last. A run killed part-way leaves no checksums file, never a mix that looks whole:
/// `sha256sum -c SHA256SUMS` (or [`verify_set`]) tells.
pub fn write_set(dir: &Path, files: &[(&str, &[u8])]) -> Result<Vec<PathBuf>, StoreError> {
    let _lock = lock_folder(dir)?;
    for (name, _) in files {
        check_target(&dir.join(name))?;
    }
    clear_stale_temporaries(dir);
    let sums_path = dir.join(CHECKSUMS_FILE);
    match std::fs::remove_file(&sums_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(StoreError::io(&sums_path)(e)),
        _ => {}
    }
    let mut written = Vec::new();
    let mut sums = String::new();
    for &(name, contents) in files {
        let path = dir.join(name);
        write_atomic(&path, contents)?;
        sums += &format!("{}  {name}\n", sha256_hex(contents));
        written.push(path);
    }
    write_text(&sums_path, &sums)?;
    Ok(written)
}

/// Checks that `names` in `dir` are the set its `SHA256SUMS` lists.
pub fn verify_set(dir: &Path, names: &[&str]) -> Result<(), StoreError> {
    let sums = std::fs::read_to_string(dir.join(CHECKSUMS_FILE))
        .map_err(|_| StoreError::NoChecksum { dir: dir.display().to_string(), file: names.join(", ") })?;
    let contents: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).map_err(StoreError::io(&dir.join(n))))
        .collect::<Result<_, _>>()?;
    let files: Vec<(&str, &[u8])> = names.iter().copied().zip(contents.iter().map(Vec::as_slice)).collect();
    verify_checksums(&dir.display().to_string(), &sums, &files)
}

/// Removes `.NAME.tmp-PID-N` files that [`write_atomic`] left when process PID died mid-write.
pub fn clear_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(tail) = name.strip_prefix('.').and_then(|n| n.rsplit_once(".tmp-")).map(|(_, t)| t) else {
            continue;
        };
        // `PID-RANDOM` (and an older build's `PID-N` or `PID`).
        let Ok(pid) = tail.split('-').next().unwrap_or_default().parse::<u32>() else { continue };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Whether process `pid` runs (where that can be told; elsewhere assume it does).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") { Path::new(&format!("/proc/{pid}")).exists() } else { true }
}

/// A model file results depend on, with a digest of its bytes: results folders list the files
/// they were made with, and a replay refuses other weights.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ModelFile {
    pub path: PathBuf,
    /// `N bytes, sha256 HEX`.
    pub digest: String,
}

impl ModelFile {
    /// Reads `path` and digests it.
    pub fn read(path: &Path) -> Result<(Self, Vec<u8>), StoreError> {
        let bytes = std::fs::read(path).map_err(StoreError::io(path))?;
        Ok((Self { path: path.to_path_buf(), digest: digest(&bytes) }, bytes))
    }
}

/// A stable digest of bytes: the length and SHA-256 (the one digest of the project, as in
/// `SHA256SUMS`).
pub fn digest(bytes: &[u8]) -> String {
    format!("{} bytes, sha256 {}", bytes.len(), sha256_hex(bytes))
}

/// [`write_atomic`] for text.
pub fn write_text(path: &Path, text: &str) -> Result<(), StoreError> {
    write_atomic(path, text.as_bytes())
}

/// `final_dir` with `suffix` appended to its name (its staging and set-aside folders).
fn beside(final_dir: &Path, suffix: &str) -> PathBuf {
    let mut name = final_dir.as_os_str().to_owned();
    name.push(suffix);
    PathBuf::from(name)
}

/// The staging folder for [`commit_folder`]: `final_dir` with `.tmp` appended, emptied (after an
/// interrupted commit is undone, [`recover_folder`]).
pub fn begin_folder(final_dir: &Path) -> Result<PathBuf, StoreError> {
    recover_folder(final_dir);
    let tmp = beside(final_dir, ".tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(StoreError::io(&tmp))?;
    Ok(tmp)
}

/// Replaces `final_dir` by the folder [`begin_folder`] made, whole: the old folder is renamed aside
/// (`.old`), the new one renamed into place, then the old removed. An interrupt leaves the old
/// folder or the new one, never a mix: killed between the two renames, the old one waits aside
/// and [`recover_folder`] puts it back.
pub fn commit_folder(final_dir: &Path) -> Result<(), StoreError> {
    let (tmp, old) = (beside(final_dir, ".tmp"), beside(final_dir, ".old"));
    let _ = std::fs::remove_dir_all(&old);
    if final_dir.exists() {
        std::fs::rename(final_dir, &old).map_err(StoreError::io(final_dir))?;
    }
    std::fs::rename(&tmp, final_dir).map_err(StoreError::io(final_dir))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// Undoes a commit killed between its renames: where `final_dir` is missing and its `.old` is
/// there, the old folder comes back.
pub fn recover_folder(final_dir: &Path) {
    let old = beside(final_dir, ".old");
    if !final_dir.exists() && old.is_dir() {
        let _ = std::fs::rename(&old, final_dir);
    }
}

/// Removes `final_dir` and its staging folder.
pub fn remove_folder(final_dir: &Path) {
    let _ = std::fs::remove_dir_all(final_dir);
    let _ = std::fs::remove_dir_all(beside(final_dir, ".tmp"));
    let _ = std::fs::remove_dir_all(beside(final_dir, ".old"));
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

/// SHA-256 of `bytes`, as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Checks `files` (name, contents) against a `SHA256SUMS` text: each must be listed, with the hash
/// of its contents. `dir` names the folder in errors.
pub fn verify_checksums(dir: &str, sums: &str, files: &[(&str, &[u8])]) -> Result<(), StoreError> {
    for &(file, bytes) in files {
        let expected = sums
            .lines()
            .filter_map(|l| l.split_once("  "))
            .find(|(_, name)| name.trim() == file)
            .map(|(hash, _)| hash.trim().to_ascii_lowercase())
            .ok_or_else(|| StoreError::NoChecksum { dir: dir.into(), file: file.into() })?;
        let found = sha256_hex(bytes);
        if found != expected {
            return Err(StoreError::Corrupt { path: format!("{dir}/{file}"), expected, found });
        }
    }
    Ok(())
}

/// Checks a model folder's weights file and config against its `SHA256SUMS`.
pub fn verify_model_folder(dir: &Path, weights_name: &str, fix: &str) -> Result<(), StoreError> {
    let weights_path = dir.join(weights_name);
    if !weights_path.is_file() {
        return Err(StoreError::MissingWeights { path: weights_path.display().to_string(), fix: fix.into() });
    }
    let read = |path: &Path| std::fs::read(path).map_err(StoreError::io(path));
    let sums = std::fs::read_to_string(dir.join(CHECKSUMS_FILE))
        .map_err(|_| StoreError::NoChecksum { dir: dir.display().to_string(), file: weights_name.into() })?;
    let (weights, config) = (read(&weights_path)?, read(&dir.join(CONFIG_FILE))?);
    verify_checksums(
        &dir.display().to_string(),
        &sums,
        &[(weights_name, weights.as_slice()), (CONFIG_FILE, config.as_slice())],
    )
}

/// Refuses a module with a NaN or infinite parameter (a diverged training run saves one).
pub fn check_finite<M: Module>(module: &M, name: &str) -> Result<(), StoreError> {
    for tensor in module.collect(None, None, false) {
        let data = burn::store::bridge::to_data(&tensor)
            .map_err(|e| StoreError::Damaged { name: name.into(), message: e.to_string() })?;
        if !data.iter::<f32>().all(f32::is_finite) {
            return Err(StoreError::NonFinite { name: name.into(), tensor: tensor.name.clone() });
        }
    }
    Ok(())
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
    check_finite(module, name)
}

/// Writes a trained model folder: `weights_name`, `config.toml` (TOML of `config`),
/// `record.json` and `SHA256SUMS`, each atomically.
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
    write_text(&dir.join(RECORD_FILE), &serde_json::to_string_pretty(record).expect("a record serializes"))?;
    // The checksums last: a folder interrupted before them is refused, not half-trusted.
    let weights = std::fs::read(dir.join(weights_name)).map_err(StoreError::io(&dir.join(weights_name)))?;
    let sums =
        format!("{}  {weights_name}\n{}  {CONFIG_FILE}\n", sha256_hex(&weights), sha256_hex(text.as_bytes()));
    write_text(&dir.join(CHECKSUMS_FILE), &sums)
}

/// Loads a model folder: checks its `SHA256SUMS`, parses its config with `parse` (unknown keys and
/// out-of-range fields refused), builds the module the config describes with `build` and loads the
/// weights into it (refused unless they fit exactly and are finite). `fix` says how to get one.
pub fn load_model<M: Module, C>(
    dir: &Path,
    weights_name: &str,
    fix: &str,
    parse: impl FnOnce(&str) -> Result<C, crate::config::ConfigError>,
    build: impl FnOnce(&C) -> M,
) -> Result<(M, C), StoreError> {
    verify_model_folder(dir, weights_name, fix)?;
    let config = read_model_config(dir, parse)?;
    let mut module = build(&config);
    load_weights(&mut module, &dir.join(weights_name), fix)?;
    Ok((module, config))
}

/// Weights compiled in are read as f32 slices in place: the embedded bytes stay aligned.
#[repr(C, align(256))]
pub struct Aligned<B: ?Sized>(pub B);

/// [`load_model`] for a folder compiled into the binary (the browser build has no files): its
/// config text, weights and `SHA256SUMS` text; `name` names it in errors.
pub fn load_embedded_model<M: Module, C>(
    name: &str,
    weights_name: &str,
    (config_toml, weights, sums): (&str, &'static [u8], &str),
    parse: impl FnOnce(&str) -> Result<C, crate::config::ConfigError>,
    build: impl FnOnce(&C) -> M,
) -> Result<(M, C), StoreError> {
    verify_checksums(name, sums, &[(weights_name, weights), (CONFIG_FILE, config_toml.as_bytes())])?;
    let config = parse(config_toml).map_err(|e| config_error(&format!("{name} config"), e))?;
    let mut module = build(&config);
    load_weights_static(&mut module, weights, name)?;
    Ok((module, config))
}

/// A kind of model folder, said once: its name in errors, its weights file, how to get one, its
/// config and the network built from it; [`load_kind`] and [`load_shipped`] then load any kind.
pub trait ModelKind {
    type Config;
    type Network: Module;
    /// Names it in errors ("SARL model").
    const NAME: &'static str;
    const WEIGHTS_FILE: &'static str;
    /// How to get one ("train one with `empowernav train sarl`").
    const FIX: &'static str;
    /// Parses its `config.toml` (unknown keys refused, every range checked).
    fn parse(text: &str) -> Result<Self::Config, crate::config::ConfigError>;
    fn build(config: &Self::Config) -> Self::Network;
}

/// A model folder kind (`$kind`, a [`ModelKind`] whose network is built from its config's
/// `network` table) and its loader `$load(dir)`: one invocation per kind, so the learned policies'
/// files carry only what differs (`policy::sarl`, `policy::sac`).
#[macro_export]
macro_rules! model_folder {
    ($(#[$doc:meta])* $kind:ident, $load:ident: $config:ty => $network:ty,
     name $name:literal, weights $weights:expr, fix $fix:literal) => {
        $(#[$doc])*
        pub struct $kind;

        impl $crate::store::ModelKind for $kind {
            type Config = $config;
            type Network = $network;
            const NAME: &'static str = $name;
            const WEIGHTS_FILE: &'static str = $weights;
            const FIX: &'static str = $fix;
            fn parse(text: &str) -> Result<$config, $crate::config::ConfigError> {
                <$config>::from_toml(text)
            }
            fn build(c: &$config) -> $network {
                <$network>::new(&c.network, &Device::flex())
            }
        }

        /// Loads a model folder of this kind (`store::load_model`: checksums, config ranges, fit,
        /// finite weights).
        pub fn $load(dir: &std::path::Path) -> Result<($network, $config), $crate::store::StoreError> {
            $crate::store::load_kind::<$kind>(dir)
        }
    };
}

/// Loads a model folder of kind `K` ([`load_model`]).
pub fn load_kind<K: ModelKind>(dir: &Path) -> Result<(K::Network, K::Config), StoreError> {
    load_model(dir, K::WEIGHTS_FILE, K::FIX, K::parse, K::build)
}

/// A shipped model folder's files: its config text, its weights (aligned, read in place) and its
/// `SHA256SUMS` text.
pub type ShippedFiles = (&'static str, &'static [u8], &'static str);

/// Loads the shipped folder of kind `K` ([`load_embedded_model`]; the files as [`shipped_model!`]
/// gives them).
pub fn load_shipped<K: ModelKind>(
    files: Result<ShippedFiles, StoreError>,
) -> Result<(K::Network, K::Config), StoreError> {
    load_embedded_model(&format!("shipped {}", K::NAME), K::WEIGHTS_FILE, files?, K::parse, K::build)
}

/// The shipped model folder `assets/models/DIR`, as [`ShippedFiles`]: compiled in natively (the
/// Python package has no assets folder); in the browser build only its `SHA256SUMS` is, and the
/// config and weights are the files the page fetched beside the module ([`page`]).
#[macro_export]
macro_rules! shipped_model {
    ($dir:literal, $weights:literal) => {{
        let sums = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/", $dir, "/SHA256SUMS"));
        #[cfg(not(target_arch = "wasm32"))]
        let files: Result<$crate::store::ShippedFiles, $crate::store::StoreError> = {
            static WEIGHTS: &$crate::store::Aligned<[u8]> = &$crate::store::Aligned(*include_bytes!(
                concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/", $dir, "/", $weights)
            ));
            let config =
                include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/", $dir, "/config.toml"));
            Ok((config, &WEIGHTS.0, sums))
        };
        #[cfg(target_arch = "wasm32")]
        let files = $crate::store::page::model_files($dir, $weights, sums);
        files
    }};
}

/// A model folder's `config.toml`, parsed by `parse` (which refuses unknown keys and checks
/// ranges); the error names the file.
pub fn read_model_config<C>(
    dir: &Path,
    parse: impl FnOnce(&str) -> Result<C, crate::config::ConfigError>,
) -> Result<C, StoreError> {
    let path = dir.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(StoreError::io(&path))?;
    parse(&text).map_err(|e| config_error(&path.display().to_string(), e))
}

/// A config error, named by where the config came from (a file, or an embedded text).
pub fn config_error(source: &str, e: crate::config::ConfigError) -> StoreError {
    let message = match e {
        crate::config::ConfigError::Parse { message, .. } => message,
        other => other.to_string(),
    };
    StoreError::Config { path: source.into(), message }
}
