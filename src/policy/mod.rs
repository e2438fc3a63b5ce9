//! Robot and human policies. The robot's policy sits behind [`RobotPolicy`], the seam the learned
//! policies (SARL, SAC) plug into; humans follow CrowdNav's ORCA (or Linear).

pub mod linear;
pub mod onnx_policy;
pub mod orca;
pub mod sac;
pub mod sac_network;
pub mod sarl;
pub mod sarl_network;

use bevy::math::DVec2;

use crate::config::{Config, RobotPolicyKind};

pub use linear::Linear;
pub use orca::OrcaRobot;

/// An agent's full state as CrowdNav's `FullState` (what the robot knows of itself).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FullState {
    pub position: DVec2,
    pub velocity: DVec2,
    pub radius: f64,
    pub goal: DVec2,
    pub v_pref: f64,
    pub theta: f64,
}

/// What anyone can see of an agent (CrowdNav's `ObservableState`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObservableState {
    pub position: DVec2,
    pub velocity: DVec2,
    pub radius: f64,
}

impl FullState {
    /// Within its own radius of its goal: the learned robots stop there.
    pub fn at_goal(&self) -> bool {
        (self.position - self.goal).length() < self.radius
    }
}

impl From<FullState> for ObservableState {
    fn from(s: FullState) -> Self {
        Self { position: s.position, velocity: s.velocity, radius: s.radius }
    }
}

/// What the robot's policy is given each step (CrowdNav's `JointState`).
#[derive(Clone, Copy, Debug)]
pub struct RobotObservation<'a> {
    pub robot: FullState,
    /// Every human, in the scene's order.
    pub humans: &'a [ObservableState],
    pub time_step: f64,
    pub global_time: f64,
    /// The humans' states after this step, when the simulation offers them (CrowdNav's
    /// `onestep_lookahead`, used by SARL's query_env form). Their actions do not depend on the
    /// robot's, so one lookahead serves every candidate action.
    pub human_next: Option<&'a [ObservableState]>,
}

/// A robot policy: from the observation to the velocity the robot takes this step (holonomic).
pub trait RobotPolicy: Send + Sync {
    /// The policy's name as `eval --policy` spells it.
    fn name(&self) -> &'static str;
    /// The robot's velocity over the next step.
    fn act(&mut self, ob: &RobotObservation) -> DVec2;
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Why the last [`Self::act`] could not give a velocity (its velocity then was zero); the
    /// episode stops and the runner reports it.
    fn failure(&self) -> Option<String> {
        None
    }
}

/// No robot: the stand-in of the no-robot baseline world ([`crate::sim::Env::without_robot`]),
/// which leaves it out of every occupancy map and every human's sight. It never moves.
#[derive(Clone, Copy, Debug, Default)]
pub struct Absent;

impl RobotPolicy for Absent {
    fn name(&self) -> &'static str {
        "none"
    }

    fn act(&mut self, _: &RobotObservation) -> DVec2 {
        DVec2::ZERO
    }
}

/// Trained models the learned policies act with (loaded once, shared by every world).
#[derive(Clone, Debug, Default)]
pub struct LearnedModels {
    /// SARL's value network, its discount and its lookahead form.
    pub sarl: Option<(std::sync::Arc<sarl_network::ValueNetwork>, f64, bool)>,
    /// SAC's actor and how many humans it observes.
    pub sac: Option<(std::sync::Arc<sac_network::Actor>, usize)>,
    /// The ONNX graphs `onnx:NAME` robots run, by name (loaded by whoever names the files).
    pub onnx: Vec<(crate::config::OnnxName, onnx_policy::OnnxModel)>,
}

impl LearnedModels {
    /// The ONNX graph called `name`, where it is loaded.
    pub fn onnx_model(&self, name: crate::config::OnnxName) -> Option<&onnx_policy::OnnxModel> {
        self.onnx.iter().find(|(n, _)| *n == name).map(|(_, m)| m)
    }

    /// The ONNX graph an `onnx:NAME` policy runs; none for the built-ins.
    pub fn onnx_model_of_kind(&self, policy: RobotPolicyKind) -> Option<&onnx_policy::OnnxModel> {
        match policy {
            RobotPolicyKind::Onnx(name) => self.onnx_model(name),
            _ => None,
        }
    }

    /// Loads (and checks) the ONNX file an `onnx:PATH` spec names, under its name; nothing for a
    /// built-in. The error names the file and what is wrong.
    pub fn load_onnx(&mut self, spec: &crate::config::PolicySpec) -> Result<(), String> {
        if let (RobotPolicyKind::Onnx(name), Some(file)) = (spec.kind, &spec.onnx_file) {
            self.add_onnx(name, onnx_policy::OnnxModel::load(file)?);
        }
        Ok(())
    }

    /// Adds (or replaces) the ONNX graph called `name`.
    pub fn add_onnx(&mut self, name: crate::config::OnnxName, model: onnx_policy::OnnxModel) {
        self.onnx.retain(|(n, _)| *n != name);
        self.onnx.push((name, model));
    }

    /// What keeps `policy` from running with these models, in words; none when it can.
    pub fn missing_for(&self, policy: RobotPolicyKind) -> Option<&'static str> {
        match policy {
            RobotPolicyKind::Sarl if self.sarl.is_none() => Some("its model is not loaded"),
            RobotPolicyKind::Sac if self.sac.is_none() => Some("its model is not loaded"),
            RobotPolicyKind::Onnx(name) if self.onnx_model(name).is_none() => {
                Some("that ONNX file is not loaded")
            }
            _ => None,
        }
    }

    /// Loads the models `policies` need from their folders (SARL's and SAC's); the error names
    /// the folder and what is wrong with it.
    pub fn load_for(
        policies: &[RobotPolicyKind],
        sarl_dir: &std::path::Path,
        sac_dir: &std::path::Path,
    ) -> Result<Self, crate::store::StoreError> {
        let mut models = Self::default();
        if policies.contains(&RobotPolicyKind::Sarl) {
            let (model, sarl) = sarl::load_sarl(sarl_dir)?;
            models.sarl = Some((std::sync::Arc::new(model), sarl.gamma, sarl.query_env));
        }
        if policies.contains(&RobotPolicyKind::Sac) {
            let (actor, sac) = sac::load_sac(sac_dir)?;
            models.sac = Some((std::sync::Arc::new(actor), sac.network.humans_observed));
        }
        Ok(models)
    }
}

/// Builds the configured robot policy.
///
/// # Panics
/// For a learned policy whose model is not in `models` (callers load it first).
pub fn make_robot_policy(
    kind: RobotPolicyKind,
    config: &Config,
    models: &LearnedModels,
) -> Box<dyn RobotPolicy> {
    match kind {
        RobotPolicyKind::Orca => Box::new(OrcaRobot::from_config(config)),
        RobotPolicyKind::Linear => Box::new(Linear),
        RobotPolicyKind::Sarl => {
            let (model, gamma, query_env) = models.sarl.clone().expect("the SARL model should be loaded");
            Box::new(sarl::Sarl::new(model, gamma, query_env))
        }
        RobotPolicyKind::Sac => {
            let (actor, humans_observed) = models.sac.clone().expect("the SAC model should be loaded");
            Box::new(sac::Sac::new(actor, humans_observed))
        }
        RobotPolicyKind::Onnx(name) => {
            let model = models.onnx_model(name).cloned().expect("the ONNX model should be loaded");
            Box::new(onnx_policy::OnnxPolicy::new(name, model))
        }
    }
}
