//! The trained models the live session offers, and why any is missing (the UI disables that
//! choice and says why).

use std::path::Path;
use std::sync::Arc;

use bevy::prelude::*;

use crate::config::RobotPolicyKind;
use crate::empowerment::Estimator;
use crate::empowerment::inference::{PAPER_FOLDER, STOCHASTIC_FOLDER, WALLS_FOLDER};
use crate::policy::{LearnedModels, ModelDirs};

#[derive(Resource, Clone, Debug, Default)]
pub struct LiveModels {
    /// The learned policies' models and problems, by kind.
    pub models: LearnedModels,
    pub estimator: Option<Arc<Estimator>>,
    /// The paper estimator whose maps see walls (`empowerment-walls/`), for scenes with walls.
    pub walls_estimator: Option<Arc<Estimator>>,
    /// The stochastic-transition estimator (`empowerment-stochastic/`), shown beside the paper's.
    pub stochastic: Option<Arc<Estimator>>,
    pub empowerment_problem: Option<String>,
}

impl LiveModels {
    /// Loads whatever of `dir/{empowerment,NAME...}` loads; never fails.
    pub fn load(dir: &Path) -> Self {
        let mut live = Self { models: LearnedModels::load_all(&ModelDirs::under(dir)), ..Self::default() };
        match Estimator::load(&dir.join(PAPER_FOLDER)) {
            Ok(e) => live.estimator = Some(Arc::new(e)),
            Err(e) => live.empowerment_problem = Some(format!("no empowerment scores: {e}")),
        }
        live.walls_estimator = Estimator::load(&dir.join(WALLS_FOLDER)).ok().map(Arc::new);
        live.stochastic = Estimator::load(&dir.join(STOCHASTIC_FOLDER)).ok().map(Arc::new);
        live
    }

    /// The paper estimator a scene is scored with: the walls model where the scene has walls and
    /// that model is loaded (the browser embeds only the open floor's), else the open floor's.
    pub fn paper(&self, walled: bool) -> Option<&Arc<Estimator>> {
        let walls = self.walls_estimator.as_ref().filter(|_| walled);
        walls.or(self.estimator.as_ref())
    }

    /// The shipped models (`shipped_model!`: compiled into the Python package; fetched beside the
    /// module by the browser page). A build that never calls it links none of the estimator's
    /// bytes.
    pub fn embedded() -> Self {
        let mut live = Self { models: LearnedModels::embedded(), ..Self::default() };
        let files = crate::shipped_model!("empowerment", "model.bpk");
        match files.and_then(|(config, weights, sums)| Estimator::from_embedded(config, weights, sums)) {
            Ok(e) => live.estimator = Some(Arc::new(e)),
            Err(e) => live.empowerment_problem = Some(format!("no empowerment scores: {e}")),
        }
        live
    }

    /// The loaded ONNX policies, in the order they were loaded.
    pub fn onnx_policies(&self) -> Vec<RobotPolicyKind> {
        self.models.onnx_kinds()
    }

    /// Why `policy` cannot be chosen, if it cannot.
    pub fn problem(&self, policy: RobotPolicyKind) -> Option<String> {
        self.models.problem(policy)
    }
}
