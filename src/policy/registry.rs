//! The learned robot policies, each registered once. A learned policy is one file that implements
//! [`LearnedPolicy`] beside its loader (its name, the files of its model folder, how to load them
//! from a folder or from bytes compiled in) and one line in [`BUILT_IN`]; every list of policies
//! (the CLI's, the menus', the experiment's checks, a replay's model files) is read from here.
//!
//! [`LearnedModels`] holds what was loaded, and why what was not could not be, by kind.

use std::any::Any;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use crate::config::{Config, LearnedName, OnnxName, RobotPolicyKind};
use crate::store::{self, StoreError};

use super::RobotPolicy;
use super::onnx_policy::{OnnxModel, OnnxPolicy};

/// A loaded model, or why its files do not load.
pub type Loaded = Result<Arc<dyn LoadedPolicy>, StoreError>;

/// A learned policy: how its model folder is read and how a robot is made from it.
pub trait LearnedPolicy: Sync {
    /// Its name in tables, files, links and `--policy` (`sarl`).
    fn name(&self) -> &'static str;
    /// How menus, figures and reports write it (`SARL`).
    fn label(&self) -> &'static str;
    /// The files of its model folder a result depends on (listed in `summary.json` and
    /// `run.json`, checked by a replay and the experiment's fingerprint).
    fn files(&self) -> &'static [&'static str];
    /// Loads and checks its model folder; the error names the file and the fix.
    fn load(&self, dir: &Path) -> Loaded;
    /// The shipped model compiled into the binary (the browser and the Python package have no
    /// assets folder), where the policy ships one.
    fn embedded(&self) -> Option<Loaded> {
        None
    }
}

/// A loaded model: makes a robot for each episode (the weights are shared).
pub trait LoadedPolicy: Send + Sync + std::fmt::Debug + Any {
    fn robot(&self, kind: RobotPolicyKind, config: &Config) -> Box<dyn RobotPolicy>;
}

/// A learned policy whose model is a folder of files (weights + `config.toml` + `SHA256SUMS`):
/// the built-ins are one `static` of this each, beside their loaders.
pub struct FolderPolicy {
    pub name: &'static str,
    pub label: &'static str,
    pub files: &'static [&'static str],
    pub load: fn(&Path) -> Loaded,
    /// The shipped model compiled in, where there is one.
    pub embedded: Option<fn() -> Loaded>,
}

impl FolderPolicy {
    pub const fn new(
        name: &'static str,
        label: &'static str,
        files: &'static [&'static str],
        load: fn(&Path) -> Loaded,
        embedded: Option<fn() -> Loaded>,
    ) -> Self {
        Self { name, label, files, load, embedded }
    }

    /// A policy whose folder is of kind `K` (its files, its loader); several policies may share a
    /// kind (SARL, SARL (walls) and SARL-E are all SARL folders).
    pub const fn of<K: PolicyFolder>(
        name: &'static str,
        label: &'static str,
        embedded: Option<fn() -> Loaded>,
    ) -> Self {
        Self::new(name, label, K::FILES, load_folder::<K>, embedded)
    }
}

/// A model folder kind ([`store::ModelKind`]) whose loaded network drives a robot.
pub trait PolicyFolder: store::ModelKind + Sized {
    /// The folder's files a result depends on: the weights and the training config.
    const FILES: &'static [&'static str] = &[Self::WEIGHTS_FILE, store::CONFIG_FILE];
    /// The loaded model of a checked folder.
    fn model(network: Self::Network, config: Self::Config) -> Arc<dyn LoadedPolicy>;

    /// The shipped folder (the files as [`crate::shipped_model!`] gives them).
    fn shipped(files: Result<store::ShippedFiles, store::StoreError>) -> Loaded {
        store::load_shipped::<Self>(files).map(|(network, config)| Self::model(network, config))
    }
}

/// Loads a folder of kind `K` (checksums, config ranges, fit, finite weights).
fn load_folder<K: PolicyFolder>(dir: &Path) -> Loaded {
    store::load_kind::<K>(dir).map(|(network, config)| K::model(network, config))
}

impl LearnedPolicy for FolderPolicy {
    fn name(&self) -> &'static str {
        self.name
    }

    fn label(&self) -> &'static str {
        self.label
    }

    fn files(&self) -> &'static [&'static str] {
        self.files
    }

    fn load(&self, dir: &Path) -> Loaded {
        (self.load)(dir)
    }

    fn embedded(&self) -> Option<Loaded> {
        self.embedded.map(|load| load())
    }
}

/// The built-in learned policies, in the order tables and menus list them: one line each.
pub static BUILT_IN: &[&dyn LearnedPolicy] = &[
    &super::sarl::SARL,
    &super::sac::SAC,
    &super::sarl::SARL_WALLS,
    &super::sac::SAC_WALLS,
    &super::sarl::SARL_E,
];

/// Policies registered at run time ([`register`]: a plug-in, a test's dummy).
static REGISTERED: RwLock<Vec<&'static dyn LearnedPolicy>> = RwLock::new(Vec::new());

/// Adds a learned policy to every list; its name must be free and well spelled.
pub fn register(policy: &'static dyn LearnedPolicy) -> Result<(), String> {
    LearnedName::new(policy.name())?;
    let mut registered = REGISTERED.write().unwrap_or_else(std::sync::PoisonError::into_inner);
    if BUILT_IN.iter().chain(registered.iter()).any(|p| p.name() == policy.name()) {
        return Err(format!("a learned policy called `{}` is already registered", policy.name()));
    }
    registered.push(policy);
    Ok(())
}

/// Every learned policy, built-in first.
pub fn learned() -> Vec<&'static dyn LearnedPolicy> {
    let registered = REGISTERED.read().unwrap_or_else(std::sync::PoisonError::into_inner);
    BUILT_IN.iter().copied().chain(registered.iter().copied()).collect()
}

/// The learned policy `kind` names, where one is registered under that name.
pub fn find(kind: RobotPolicyKind) -> Option<&'static dyn LearnedPolicy> {
    match kind {
        RobotPolicyKind::Learned(name) => learned().into_iter().find(|p| p.name() == name.as_str()),
        _ => None,
    }
}

/// Every policy that needs no file of the user's: the hand-written ones, then the learned ones.
pub fn kinds() -> Vec<RobotPolicyKind> {
    let learned = learned().into_iter().filter_map(|p| LearnedName::new(p.name()).ok());
    RobotPolicyKind::HAND_WRITTEN.into_iter().chain(learned.map(RobotPolicyKind::Learned)).collect()
}

/// What `--policy` and a config's `robot.policy` may be, in words (the CLI's list).
pub fn names_allowed() -> String {
    let names: Vec<&str> = kinds().iter().map(|p| p.name()).collect();
    format!("{} or onnx:NAME", names.join(", "))
}

/// Refuses a learned name that no policy is registered under, naming the ones that are.
pub fn check(kind: RobotPolicyKind) -> Result<(), String> {
    match kind {
        RobotPolicyKind::Learned(name) if find(kind).is_none() => {
            Err(format!("`{}` is not a policy: allowed {}", name.as_str(), names_allowed()))
        }
        _ => Ok(()),
    }
}

/// The policy `name` spells, where it is one the registry knows (or an ONNX name): what links,
/// compare panes and results folders accept.
pub fn parse(name: &str) -> Option<RobotPolicyKind> {
    RobotPolicyKind::parse(name).filter(|&k| check(k).is_ok())
}

/// How menus, figures and reports write a policy: the paper's spelling, an ONNX policy's name.
pub fn label(kind: RobotPolicyKind) -> &'static str {
    match kind {
        RobotPolicyKind::Orca => "ORCA",
        RobotPolicyKind::Linear => "Linear",
        RobotPolicyKind::Learned(name) => find(kind).map_or(name.as_str(), |p| p.label()),
        RobotPolicyKind::Onnx(name) => name.as_str(),
    }
}

/// The label of the policy a table names `name` (the name itself where it names none: "none").
pub fn label_of_name(name: &str) -> String {
    RobotPolicyKind::parse(name).map_or_else(|| name.to_string(), |p| label(p).to_string())
}

/// Where each learned policy's model folder is: `ROOT/NAME` (`assets/models/sarl`) unless one is
/// named on its own (`--model sarl=DIR`, the experiment's `[models] sarl = "DIR"`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelDirs {
    pub root: PathBuf,
    pub named: Vec<(LearnedName, PathBuf)>,
}

impl Default for ModelDirs {
    fn default() -> Self {
        Self::under("assets/models")
    }
}

impl ModelDirs {
    pub fn under(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into(), named: Vec::new() }
    }

    /// Names learned policy `name`'s folder; the error says why `name` is not one.
    pub fn set(&mut self, name: &str, dir: PathBuf) -> Result<(), String> {
        let name = LearnedName::new(name)?;
        check(RobotPolicyKind::Learned(name))?;
        self.named.retain(|(n, _)| *n != name);
        self.named.push((name, dir));
        Ok(())
    }

    /// The model folder of learned policy `name`.
    pub fn dir(&self, name: &str) -> PathBuf {
        self.named
            .iter()
            .find(|(n, _)| n.as_str() == name)
            .map_or_else(|| self.root.join(name), |(_, d)| d.clone())
    }

    /// The files `kinds`' results depend on: each learned policy's folder files (an ONNX
    /// policy's file is its spec's, listed by whoever read it).
    pub fn files_of(&self, kinds: &[RobotPolicyKind]) -> Vec<PathBuf> {
        let mut files = Vec::new();
        for policy in learned() {
            if kinds.iter().any(|k| k.name() == policy.name()) {
                let dir = self.dir(policy.name());
                files.extend(policy.files().iter().map(|f| dir.join(f)));
            }
        }
        files
    }
}

/// The trained models the learned policies act with (loaded once, shared by every world), and
/// why any that was asked for is missing, by kind.
#[derive(Clone, Debug, Default)]
pub struct LearnedModels {
    loaded: Vec<(RobotPolicyKind, Arc<dyn LoadedPolicy>)>,
    problems: Vec<(RobotPolicyKind, String)>,
}

impl LearnedModels {
    /// Loads the models `kinds` need from `dirs`; the first that does not load is the error,
    /// naming the policy, the file and the fix (for commands, which stop there).
    pub fn load_for(kinds: &[RobotPolicyKind], dirs: &ModelDirs) -> Result<Self, String> {
        let mut models = Self::default();
        for &kind in kinds {
            check(kind)?;
            if let Some(policy) = find(kind)
                && models.get(kind).is_none()
            {
                let dir = dirs.dir(policy.name());
                let model = policy.load(&dir).map_err(|e| format!("the {} model: {e}", policy.label()))?;
                models.loaded.push((kind, model));
            }
        }
        Ok(models)
    }

    /// Every learned policy's model from `dirs`, keeping why each that does not load cannot
    /// (for the visualiser, which offers the rest).
    pub fn load_all(dirs: &ModelDirs) -> Self {
        Self::gather(|policy| Some(policy.load(&dirs.dir(policy.name()))))
    }

    /// Every learned policy's model compiled into the binary.
    pub fn embedded() -> Self {
        Self::gather(|policy| policy.embedded())
    }

    /// Loads `kind`'s compiled-in model again (the browser's, once the page has fetched its
    /// files), replacing what was known of it.
    pub fn reload_embedded(&mut self, kind: RobotPolicyKind) {
        let Some(loaded) = find(kind).and_then(|policy| policy.embedded()) else { return };
        match loaded {
            Ok(model) => self.insert(kind, model),
            Err(e) => {
                self.problems.retain(|(k, _)| *k != kind);
                self.problems.push((kind, e.to_string()));
            }
        }
    }

    fn gather(mut load: impl FnMut(&dyn LearnedPolicy) -> Option<Loaded>) -> Self {
        let mut models = Self::default();
        for policy in learned() {
            let Ok(name) = LearnedName::new(policy.name()) else { continue };
            let kind = RobotPolicyKind::Learned(name);
            match load(policy) {
                Some(Ok(model)) => models.loaded.push((kind, model)),
                Some(Err(e)) => models.problems.push((kind, e.to_string())),
                None => models.problems.push((kind, "this build ships no model for it".into())),
            }
        }
        models
    }

    /// The model `kind` acts with, where it is loaded.
    pub fn get(&self, kind: RobotPolicyKind) -> Option<&Arc<dyn LoadedPolicy>> {
        self.loaded.iter().find(|(k, _)| *k == kind).map(|(_, m)| m)
    }

    /// The model `kind` acts with, as its own type (SAC's actor, an ONNX graph).
    pub fn model<T: LoadedPolicy>(&self, kind: RobotPolicyKind) -> Option<&T> {
        let model: &dyn Any = self.get(kind)?.as_ref();
        model.downcast_ref::<T>()
    }

    /// The ONNX graph called `name`, where it is loaded.
    pub fn onnx_model(&self, name: OnnxName) -> Option<&OnnxModel> {
        self.model(RobotPolicyKind::Onnx(name))
    }

    /// Why `kind` cannot drive scenes with walls (an ONNX graph of contract 1), if it cannot; the
    /// built-in robots all run there (Linear and the learned ones walk into walls and collide).
    pub fn problem_with_walls(&self, kind: RobotPolicyKind) -> Option<String> {
        let RobotPolicyKind::Onnx(name) = kind else { return None };
        self.onnx_model(name)?.problem_with_walls(name.as_str())
    }

    /// The loaded ONNX policies, in the order they were loaded.
    pub fn onnx_kinds(&self) -> Vec<RobotPolicyKind> {
        self.loaded.iter().map(|&(k, _)| k).filter(|k| k.is_onnx()).collect()
    }

    /// Loads (and checks) the ONNX file an `onnx:PATH` spec names, under its name; nothing for
    /// any other policy. The error names the file and what is wrong.
    pub fn load_onnx(&mut self, spec: &crate::config::PolicySpec) -> Result<(), String> {
        if let (RobotPolicyKind::Onnx(name), Some(file)) = (spec.kind, &spec.onnx_file) {
            self.add_onnx(name, OnnxModel::load(file)?);
        }
        Ok(())
    }

    /// Adds (or replaces) the ONNX graph called `name`.
    pub fn add_onnx(&mut self, name: OnnxName, model: OnnxModel) {
        self.insert(RobotPolicyKind::Onnx(name), Arc::new(model));
    }

    /// Adds `other`'s ONNX graphs (the ones a caller loaded and checked).
    pub fn add_onnx_of(&mut self, other: &LearnedModels) {
        for (kind, model) in other.loaded.iter().filter(|(k, _)| k.is_onnx()) {
            self.insert(*kind, model.clone());
        }
    }

    /// Adds (or replaces) the model `kind` acts with.
    pub fn insert(&mut self, kind: RobotPolicyKind, model: Arc<dyn LoadedPolicy>) {
        self.loaded.retain(|(k, _)| *k != kind);
        self.problems.retain(|(k, _)| *k != kind);
        self.loaded.push((kind, model));
    }

    /// Why `kind` cannot run with these models, in words; none when it can.
    pub fn problem(&self, kind: RobotPolicyKind) -> Option<String> {
        if !kind.is_learned() || self.get(kind).is_some() {
            return None;
        }
        if let Some((_, why)) = self.problems.iter().find(|(k, _)| *k == kind) {
            return Some(why.clone());
        }
        Some(match kind {
            RobotPolicyKind::Onnx(_) => "that ONNX file is not loaded".into(),
            _ => check(kind).err().unwrap_or_else(|| "its model is not loaded".into()),
        })
    }

    /// A robot driven by `kind`; the error is [`Self::problem`].
    pub fn robot(&self, kind: RobotPolicyKind, config: &Config) -> Result<Box<dyn RobotPolicy>, String> {
        match kind {
            RobotPolicyKind::Orca => Ok(Box::new(super::OrcaRobot::from_config(config))),
            RobotPolicyKind::Linear => Ok(Box::new(super::Linear)),
            _ => match self.get(kind) {
                Some(model) => Ok(model.robot(kind, config)),
                None => Err(self.problem(kind).unwrap_or_default()),
            },
        }
    }
}

impl LoadedPolicy for OnnxModel {
    fn robot(&self, kind: RobotPolicyKind, _: &Config) -> Box<dyn RobotPolicy> {
        let name = match kind {
            RobotPolicyKind::Onnx(name) => name,
            _ => OnnxName::UNNAMED,
        };
        Box::new(OnnxPolicy::new(name, self.clone()))
    }
}
