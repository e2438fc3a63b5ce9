//! Which robot drives: a hand-written policy, a learned one, or an ONNX graph of the user's, by
//! name (`orca`, `sarl`, `onnx:mine`) and, where a file must be read, by spec
//! (`onnx:models/mine.onnx`). Which learned policies exist is the policy registry's to say
//! (`policy::registry`, a tier above): here a learned name is only checked for its spelling.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

/// Which robot policy drives the robot. Written and read as its [`Self::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum RobotPolicyKind {
    Orca,
    Linear,
    /// A learned policy of the registry's (`sarl`, `sac`, ...), by name.
    Learned(LearnedName),
    /// An ONNX graph of the user's (`--policy onnx:PATH`, `robot.onnx_model`), named after its
    /// file: not in [`Self::ALL`].
    Onnx(OnnxName),
}

impl RobotPolicyKind {
    /// The hand-written policies, which need no model.
    pub const HAND_WRITTEN: [Self; 2] = [Self::Orca, Self::Linear];
    /// The paper's learned policies, for code that names them (its reported numbers, the default
    /// experiment); what is available is the registry's list.
    pub const SARL: Self = Self::Learned(LearnedName("sarl"));
    pub const SAC: Self = Self::Learned(LearnedName("sac"));

    /// The policy `name` spells (as [`Self::name`] writes it): `orca`, `linear`, a learned
    /// policy's name, `onnx:STEM`, or `onnx` (a config's `policy = "onnx"`, named after its
    /// `robot.onnx_model` once that is read).
    pub fn parse(name: &str) -> Option<Self> {
        if name == OnnxName::UNNAMED.0 {
            return Some(Self::Onnx(OnnxName::UNNAMED));
        }
        if let Some(stem) = name.strip_prefix(ONNX_PREFIX) {
            return OnnxName::of_stem(stem).ok().map(Self::Onnx);
        }
        if let Some(p) = Self::HAND_WRITTEN.into_iter().find(|p| p.name() == name) {
            return Some(p);
        }
        LearnedName::new(name).ok().map(Self::Learned)
    }

    /// Whether it acts with trained weights (a learned policy, an ONNX graph).
    pub fn is_learned(self) -> bool {
        matches!(self, Self::Learned(_) | Self::Onnx(_))
    }

    pub fn is_onnx(self) -> bool {
        matches!(self, Self::Onnx(_))
    }

    /// Its name in tables, files and links.
    pub fn name(self) -> &'static str {
        match self {
            Self::Orca => "orca",
            Self::Linear => "linear",
            Self::Learned(name) => name.0,
            Self::Onnx(name) => name.as_str(),
        }
    }
}

impl From<RobotPolicyKind> for String {
    fn from(p: RobotPolicyKind) -> Self {
        p.name().into()
    }
}

impl TryFrom<String> for RobotPolicyKind {
    type Error = String;

    fn try_from(name: String) -> Result<Self, String> {
        Self::parse(&name).ok_or_else(|| format!("`{name}` is not {SPELLING}"))
    }
}

/// What a policy name may look like, in words (for errors; the registry lists the learned ones).
pub const SPELLING: &str = "orca, linear, a learned policy's name (lower-case letters, digits and '-') \
                            or onnx:NAME";

/// A learned policy's name (`sarl`): 1 to 32 lower-case letters, digits and '-', starting with a
/// letter. Whether one is registered under it is the policy registry's to say.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LearnedName(&'static str);

impl LearnedName {
    pub const MAX_LEN: usize = 32;

    pub fn new(name: &str) -> Result<Self, String> {
        let fits = name.len() <= Self::MAX_LEN
            && name.starts_with(|c: char| c.is_ascii_lowercase())
            && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
            && !matches!(name, "orca" | "linear" | "onnx" | "none");
        if !fits {
            return Err(format!(
                "a learned policy's name is 1 to {} lower-case letters, digits and '-', starting with a \
                 letter, and not orca, linear, onnx or none (found {name:?})",
                Self::MAX_LEN
            ));
        }
        Ok(Self(intern(name.to_string())))
    }

    pub fn as_str(self) -> &'static str {
        self.0
    }
}

const ONNX_PREFIX: &str = "onnx:";

/// An ONNX policy's name, `onnx:` and its file's stem (`onnx:mine` for `models/mine.onnx`): the
/// prefix keeps a file called `sac.onnx` apart from the built-in SAC in every table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct OnnxName(&'static str);

impl OnnxName {
    /// A config's `policy = "onnx"` before its file is read.
    pub const UNNAMED: Self = Self("onnx");
    /// Longest stem: names go into CSV columns, menus and links.
    pub const MAX_STEM: usize = 48;

    /// `onnx:STEM`; the error says what a stem may be.
    pub fn of_stem(stem: &str) -> Result<Self, String> {
        let fits = !stem.is_empty()
            && !stem.starts_with('.')
            && stem.len() <= Self::MAX_STEM
            && stem.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if !fits {
            return Err(format!(
                "a file name (without .onnx) of 1 to {} letters, digits, '-', '_' or '.' (found {stem:?}); \
                 rename the file",
                Self::MAX_STEM
            ));
        }
        Ok(Self(intern(format!("{ONNX_PREFIX}{stem}"))))
    }

    /// The name of the policy in `file`.
    pub fn of_path(file: &Path) -> Result<Self, String> {
        let stem = file.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default();
        Self::of_stem(&stem)
    }

    pub fn as_str(self) -> &'static str {
        self.0
    }
}

/// One `&'static str` per distinct name, so a policy kind stays `Copy`; a process meets a handful
/// of ONNX files, each interned once.
fn intern(name: String) -> &'static str {
    static NAMES: Mutex<BTreeSet<&'static str>> = Mutex::new(BTreeSet::new());
    let mut names = NAMES.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(&known) = names.get(name.as_str()) {
        return known;
    }
    let leaked: &'static str = Box::leak(name.into_boxed_str());
    names.insert(leaked);
    leaked
}

/// A policy as a command or the experiment config names it: a built-in by name, or `onnx:PATH`,
/// the ONNX file to read (named [`OnnxName::of_path`]).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct PolicySpec {
    pub kind: RobotPolicyKind,
    /// The ONNX file, for an ONNX policy.
    pub onnx_file: Option<PathBuf>,
}

impl PolicySpec {
    pub fn builtin(kind: RobotPolicyKind) -> Self {
        Self { kind, onnx_file: None }
    }

    /// `orca` / `linear` / a learned policy's name, or `onnx:PATH`; the error says what is
    /// allowed.
    pub fn parse(spec: &str) -> Result<Self, String> {
        if let Some(path) = spec.strip_prefix(ONNX_PREFIX) {
            let path = path.trim();
            if path.is_empty() {
                return Err("onnx: needs the ONNX file's path, e.g. onnx:models/mine.onnx".into());
            }
            let name = OnnxName::of_path(Path::new(path)).map_err(|e| format!("onnx:{path}: {e}"))?;
            return Ok(Self { kind: RobotPolicyKind::Onnx(name), onnx_file: Some(path.into()) });
        }
        match RobotPolicyKind::parse(spec) {
            Some(kind) if !kind.is_onnx() => Ok(Self::builtin(kind)),
            _ => Err(format!(
                "`{spec}` is not orca, linear, a learned policy's name (lower-case letters, digits and \
                 '-') or onnx:PATH (an ONNX file)"
            )),
        }
    }
}

impl From<PolicySpec> for String {
    fn from(p: PolicySpec) -> Self {
        match &p.onnx_file {
            Some(file) => format!("{ONNX_PREFIX}{}", file.display()),
            None => p.kind.name().into(),
        }
    }
}

impl TryFrom<String> for PolicySpec {
    type Error = String;

    fn try_from(spec: String) -> Result<Self, String> {
        Self::parse(&spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_specs_round_trip() {
        for p in [RobotPolicyKind::Orca, RobotPolicyKind::Linear, RobotPolicyKind::SARL, RobotPolicyKind::SAC]
        {
            assert_eq!(RobotPolicyKind::parse(p.name()), Some(p));
            assert_eq!(PolicySpec::parse(p.name()).unwrap().kind, p);
        }
        let spec = PolicySpec::parse("onnx:models/sac.onnx").unwrap();
        assert_eq!(spec.kind.name(), "onnx:sac");
        assert_ne!(spec.kind, RobotPolicyKind::SAC);
        assert_eq!(RobotPolicyKind::parse("onnx:sac"), Some(spec.kind));
        assert_eq!(String::from(spec.clone()), "onnx:models/sac.onnx");
        let bad_names = ["", "onnx:", "onnx", "ORCA", "none", "9lives", "sarl_2", &"x".repeat(33)];
        for bad in bad_names.into_iter().chain(["onnx:/tmp/.onnx", "onnx:a b.onnx", "onnx:é.onnx"]) {
            assert!(PolicySpec::parse(bad).is_err(), "{bad:?} should be refused");
        }
        assert!(PolicySpec::parse(&format!("onnx:{}.onnx", "x".repeat(49))).is_err());
    }

    #[test]
    fn a_configs_onnx_robot_is_named_after_its_file() {
        let config = crate::config::Config::from_toml(
            "[robot]\npolicy = \"onnx\"\nonnx_model = \"models/mine.onnx\"\n",
        );
        assert_eq!(config.unwrap().robot.policy.name(), "onnx:mine");
        let bad =
            crate::config::Config::from_toml("[robot]\npolicy = \"onnx\"\nonnx_model = \"my file.onnx\"\n");
        assert!(bad.unwrap_err().to_string().contains("robot.onnx_model = my file.onnx is out of range"));
        let misspelt = crate::config::Config::from_toml("[robot]\npolicy = \"Tele port\"\n");
        assert!(misspelt.unwrap_err().to_string().contains("or onnx:NAME"));
    }
}
