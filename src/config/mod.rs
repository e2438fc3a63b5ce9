//! The TOML configuration (`assets/configs/crowdnav.toml` holds CrowdNav's defaults) and its
//! validation. Every field has a documented range; an error names the field and that range.

pub mod exact;
pub mod robot_policy;
pub mod sac;
pub mod sarl;
pub mod scene;

pub use exact::ExactConfig;
pub use robot_policy::{LearnedName, OnnxName, PolicySpec, RobotPolicyKind};

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::scenario::{ScenarioKind, ScenarioSpec};

/// Most humans a scene may hold.
pub const MAX_HUMANS: i64 = 50;

/// A bad configuration value: which field, what it was, what is allowed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ConfigError {
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange { field: String, value: String, allowed: String },
    /// A config or scene file that cannot be read (`message` names why, and the file).
    #[error("{message}")]
    Read { path: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
}

impl ConfigError {
    pub fn out_of_range(field: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Self::OutOfRange { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }
}

/// The whole configuration. Unknown keys are rejected.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub env: EnvConfig,
    pub scenario: ScenarioConfig,
    pub humans: HumanConfig,
    pub robot: RobotConfig,
    pub orca: OrcaConfig,
    pub metrics: MetricsConfig,
    /// The exact empowerment references' action set and horizon.
    pub exact: ExactConfig,
}

/// CrowdNav's env.config `[env]` and `[reward]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Seconds per step (0, 1]. Smaller is finer but costs more steps per episode.
    pub time_step: f64,
    /// Seconds before an episode times out (CrowdNav ends it at time_limit - 1). Range (1, 1000].
    pub time_limit: f64,
    /// Draw each human's v_pref U(0.5, 1.5) and radius U(0.3, 0.5).
    pub randomize_attributes: bool,
    /// Reward on reaching the goal.
    pub success_reward: f64,
    /// Reward on a collision (CrowdNav: -0.25).
    pub collision_penalty: f64,
    /// Gap (m) under which the robot is "in danger" / a human in discomfort. Range [0, 10].
    pub discomfort_dist: f64,
    /// Scales the danger penalty (dmin - discomfort_dist) * factor * time_step.
    pub discomfort_penalty_factor: f64,
    /// Discount of the total reward, per second at v_pref 1 (CrowdNav's test.py: 0.9). Range (0, 1].
    pub gamma: f64,
    /// Whether a collision ends the episode: `end` (CrowdNav, every evaluation) or `continue`
    /// (training, where ending would make a collision cheaper than the distance still to go).
    #[serde(skip_serializing_if = "CollisionRule::is_end")]
    pub collision: CollisionRule,
}

/// What a collision does to the episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionRule {
    /// The episode ends (CrowdNav's rule).
    #[default]
    End,
    /// The step is judged a collision, and the episode goes on.
    Continue,
}

impl CollisionRule {
    fn is_end(&self) -> bool {
        *self == Self::End
    }
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            time_step: 0.25,
            time_limit: 25.0,
            randomize_attributes: false,
            success_reward: 1.0,
            collision_penalty: -0.25,
            discomfort_dist: 0.2,
            discomfort_penalty_factor: 0.5,
            gamma: 0.9,
            collision: CollisionRule::End,
        }
    }
}

/// CrowdNav's `[sim]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    pub kind: ScenarioKind,
    /// Number of humans, 0..=50. More humans cost time per step and may not fit the scene.
    pub humans: i64,
    /// Radius (m) of the circle humans start on; also where the robot starts (0, -r) and ends (0, r).
    /// Range (0, 100].
    pub circle_radius: f64,
    /// Side (m) of the square_crossing area. Range (0, 100].
    pub square_width: f64,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self { kind: ScenarioKind::CircleCrossing, humans: 5, circle_radius: 4.0, square_width: 10.0 }
    }
}

/// How humans move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HumanPolicyKind {
    Orca,
    Linear,
}

/// CrowdNav's `[humans]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanConfig {
    pub policy: HumanPolicyKind,
    /// Body radius (m), (0, 2].
    pub radius: f64,
    /// Preferred (and max) speed (m/s), (0, 5].
    pub v_pref: f64,
}

impl Default for HumanConfig {
    fn default() -> Self {
        Self { policy: HumanPolicyKind::Orca, radius: 0.3, v_pref: 1.0 }
    }
}

/// CrowdNav's `[robot]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    pub policy: RobotPolicyKind,
    /// Whether humans see (and avoid) the robot. CrowdNav's default: false.
    pub visible: bool,
    /// Body radius (m), (0, 2].
    pub radius: f64,
    /// Preferred (and max) speed (m/s), (0, 5].
    pub v_pref: f64,
    /// Extra radius (m) the robot's ORCA keeps around everyone, [0, 1]. CrowdNav: 0.
    pub safety_space: f64,
    /// With `policy = "onnx"`: the ONNX file (README, "Evaluate your own policy").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub onnx_model: Option<String>,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            policy: RobotPolicyKind::Orca,
            visible: false,
            radius: 0.3,
            v_pref: 1.0,
            safety_space: 0.0,
            onnx_model: None,
        }
    }
}

/// The ORCA parameters every ORCA agent uses (CrowdNav's orca.py).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaConfig {
    /// Agents farther than this (m) are ignored, (0, 1000]. Raising it costs time.
    pub neighbor_dist: f64,
    /// At most this many nearest agents are avoided, 0..=100.
    pub max_neighbors: i64,
    /// Seconds ahead collisions with agents are avoided, (0, 100]. Larger is safer but more timid.
    pub time_horizon: f64,
    /// Seconds ahead collisions with obstacles are avoided, (0, 100].
    pub time_horizon_obst: f64,
    /// Max speed given to the other agents in each per-agent simulator, (0, 10].
    pub max_speed: f64,
    /// Project a velocity that overshoots v_pref back onto it. RVO2 (and so CrowdNav) can
    /// overshoot by a few tenths of a percent when agents overlap; false keeps CrowdNav's numbers.
    pub strict_max_speed: bool,
}

impl Default for OrcaConfig {
    /// CrowdNav's orca.py values, as `CrowdNavOrcaParams` holds them.
    fn default() -> Self {
        let p = crate::orca::crowdnav::CrowdNavOrcaParams::default();
        Self {
            neighbor_dist: p.neighbor_dist,
            max_neighbors: p.max_neighbors as i64,
            time_horizon: p.time_horizon,
            time_horizon_obst: p.time_horizon_obst,
            max_speed: p.max_speed,
            strict_max_speed: p.strict_max_speed,
        }
    }
}

/// Proxemic bands for the distance metrics (gaps between bodies, m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetricsConfig {
    /// Gaps below this are "intimate" (Hall: 0.45 m), (0, 10].
    pub intimate_dist: f64,
    /// Gaps from intimate_dist to this are "personal" (Hall: 1.2 m), (intimate_dist, 10].
    pub personal_dist: f64,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self { intimate_dist: 0.45, personal_dist: 1.2 }
    }
}

/// Parses TOML into `T` (unknown keys are refused by `T`'s serde attributes).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: "<text>".into(),
        message: e.to_string().trim_end().to_string(),
    })
}

/// [`parse_toml`], then `validate`: a config text with every field's range checked.
pub fn parse_checked<T: serde::de::DeserializeOwned>(
    text: &str,
    validate: impl FnOnce(&T) -> Result<(), ConfigError>,
) -> Result<T, ConfigError> {
    let config: T = parse_toml(text)?;
    validate(&config)?;
    Ok(config)
}

/// Largest config file read: every config is a few kilobytes.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The text of a config or scene file: a regular file of at most `max` bytes.
pub fn read_file(path: &Path, max: u64, what: &'static str) -> Result<String, ConfigError> {
    crate::input::read_input_text(path, max, what)
        .map_err(|e| ConfigError::Read { path: path.display().to_string(), message: e.to_string() })
}

/// Reads `path` and parses it with `parse`, naming the file in any error.
pub fn load_toml<T>(path: &Path, parse: fn(&str) -> Result<T, ConfigError>) -> Result<T, ConfigError> {
    let text = read_file(path, MAX_CONFIG_BYTES, "config file")?;
    parse(&text).map_err(|e| match e {
        ConfigError::Parse { message, .. } => {
            ConfigError::Parse { path: path.display().to_string(), message }
        }
        other => other,
    })
}

/// The crowd sizes a training run cycles through: `humans_min..=humans` (no minimum: `humans` only).
pub fn training_crowd(humans: i64, humans_min: Option<i64>) -> std::ops::RangeInclusive<i64> {
    humans_min.unwrap_or(humans)..=humans
}

/// Checks a training config's `humans` (1..=MAX_HUMANS) and `humans_min` (0..=humans).
pub(crate) fn check_training_crowd(humans: i64, humans_min: Option<i64>) -> Result<(), ConfigError> {
    check_int("humans", humans, 1, MAX_HUMANS)?;
    match humans_min {
        Some(min) => check_int("humans_min", min, 0, humans),
        None => Ok(()),
    }
}

/// `lo < x <= hi`, finite.
pub(crate) fn check_open_closed(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x > lo && x <= hi {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, x, &format!("a number in ({lo}, {hi}]")))
    }
}

/// `lo <= x <= hi`, finite.
pub(crate) fn check_closed(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, x, &format!("a number in [{lo}, {hi}]")))
    }
}

/// A count in `lo..=hi`.
pub(crate) fn check_count(field: &str, x: usize, lo: usize, hi: usize) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, x, &format!("an integer in {lo}..={hi}")))
    }
}

/// An integer in `lo..=hi`.
pub(crate) fn check_int(field: &str, x: i64, lo: i64, hi: i64) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, x, &format!("an integer in {lo}..={hi}")))
    }
}

impl Config {
    /// Reads and validates a TOML file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        load_toml(path, Self::from_toml)
    }

    /// Parses and validates TOML text.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let mut config: Config = parse_toml(text)?;
        config.validate()?;
        // `policy = "onnx"` is named after its file (`onnx:mine` for models/mine.onnx).
        if let (RobotPolicyKind::Onnx(named), Some(file)) = (config.robot.policy, &config.robot.onnx_model) {
            let name = OnnxName::of_path(Path::new(file))
                .map_err(|allowed| ConfigError::out_of_range("robot.onnx_model", file, &allowed))?;
            // `policy = "onnx:other"` beside `onnx_model = "good.onnx"` would run as onnx:good.
            if named != OnnxName::UNNAMED && named != name {
                return Err(ConfigError::out_of_range(
                    "robot.policy",
                    named.as_str(),
                    &format!("\"onnx\" or \"{}\", the name of robot.onnx_model = {file:?}", name.as_str()),
                ));
            }
            config.robot.policy = RobotPolicyKind::Onnx(name);
        }
        Ok(config)
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let Self { env, scenario, humans, robot, orca, metrics, exact } = self;
        check_open_closed("env.time_step", env.time_step, 0.0, 1.0)?;
        check_open_closed("env.time_limit", env.time_limit, 1.0, 1000.0)?;
        check_closed("env.success_reward", env.success_reward, -1000.0, 1000.0)?;
        check_closed("env.collision_penalty", env.collision_penalty, -1000.0, 1000.0)?;
        check_closed("env.discomfort_dist", env.discomfort_dist, 0.0, 10.0)?;
        check_closed("env.discomfort_penalty_factor", env.discomfort_penalty_factor, 0.0, 1000.0)?;
        check_open_closed("env.gamma", env.gamma, 0.0, 1.0)?;

        check_int("scenario.humans", scenario.humans, 0, MAX_HUMANS)?;
        check_open_closed("scenario.circle_radius", scenario.circle_radius, 0.0, 100.0)?;
        check_open_closed("scenario.square_width", scenario.square_width, 0.0, 100.0)?;

        check_open_closed("humans.radius", humans.radius, 0.0, 2.0)?;
        check_open_closed("humans.v_pref", humans.v_pref, 0.0, 5.0)?;

        check_open_closed("robot.radius", robot.radius, 0.0, 2.0)?;
        check_open_closed("robot.v_pref", robot.v_pref, 0.0, 5.0)?;
        check_closed("robot.safety_space", robot.safety_space, 0.0, 1.0)?;
        if robot.policy.is_onnx() && robot.onnx_model.as_deref().is_none_or(str::is_empty) {
            return Err(ConfigError::out_of_range(
                "robot.onnx_model",
                "none",
                "the ONNX file a policy = \"onnx\" robot runs (or --policy onnx:PATH)",
            ));
        }

        check_open_closed("orca.neighbor_dist", orca.neighbor_dist, 0.0, 1000.0)?;
        check_int("orca.max_neighbors", orca.max_neighbors, 0, 100)?;
        check_open_closed("orca.time_horizon", orca.time_horizon, 0.0, 100.0)?;
        check_open_closed("orca.time_horizon_obst", orca.time_horizon_obst, 0.0, 100.0)?;
        check_open_closed("orca.max_speed", orca.max_speed, 0.0, 10.0)?;

        check_open_closed("metrics.intimate_dist", metrics.intimate_dist, 0.0, 10.0)?;
        if !(metrics.personal_dist.is_finite()
            && metrics.personal_dist > metrics.intimate_dist
            && metrics.personal_dist <= 10.0)
        {
            return Err(ConfigError::out_of_range(
                "metrics.personal_dist",
                metrics.personal_dist,
                &format!("a number in (metrics.intimate_dist = {}, 10]", metrics.intimate_dist),
            ));
        }
        exact.validate(env.time_step)
    }

    /// What the scenario generator needs.
    pub fn scenario_spec(&self) -> ScenarioSpec {
        ScenarioSpec {
            kind: self.scenario.kind,
            humans: self.scenario.humans.max(0) as usize,
            circle_radius: self.scenario.circle_radius,
            square_width: self.scenario.square_width,
            discomfort_dist: self.env.discomfort_dist,
            randomize_attributes: self.env.randomize_attributes,
            human_radius: self.humans.radius,
            human_v_pref: self.humans.v_pref,
            robot_radius: self.robot.radius,
            robot_v_pref: self.robot.v_pref,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_crowdnav_config_is_the_default() {
        let text = include_str!("../../assets/configs/crowdnav.toml");
        assert_eq!(Config::from_toml(text).unwrap(), Config::default());
    }

    #[test]
    fn bad_values_name_the_field_and_range() {
        let cases = [
            ("[scenario]\nhumans = -1", "scenario.humans = -1 is out of range: allowed an integer in 0..=50"),
            ("[env]\ntime_step = 0", "env.time_step = 0 is out of range: allowed a number in (0, 1]"),
            ("[humans]\nradius = nan", "humans.radius = NaN is out of range: allowed a number in (0, 2]"),
        ];
        for (text, message) in cases {
            assert_eq!(Config::from_toml(text).unwrap_err().to_string(), message);
        }
    }

    #[test]
    fn unknown_keys_are_rejected_by_name() {
        let err = Config::from_toml("[env]\ntime_stepp = 0.25").unwrap_err().to_string();
        assert!(err.contains("time_stepp"), "{err}");
    }
}
