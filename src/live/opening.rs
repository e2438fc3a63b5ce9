//! What a session opens on: the `gui` command's flags, or the browser's address. The caller
//! checks each value (a link, a scene file, an ONNX graph, a results row) before the window opens.

use std::path::PathBuf;

use crate::config::RobotPolicyKind;
use crate::policy::LearnedModels;

#[derive(Clone, Debug, Default)]
pub struct Opening {
    /// Open the teaching view on this human.
    pub select: Option<usize>,
    /// Open compare mode with these panes.
    pub compare: Option<Vec<super::compare::PaneRobot>>,
    /// The first scene's seed.
    pub seed: Option<u32>,
    /// A results folder and the index of the row to open.
    pub replay: Option<(PathBuf, usize)>,
    /// Take this human over.
    pub control: Option<usize>,
    /// Open this lesson (1-based).
    pub lesson: Option<usize>,
    /// Open this link's view (after the options above), and show these notices about the values
    /// it ignored (the browser's address).
    pub link: Option<super::link::Link>,
    pub link_notices: Vec<String>,
    /// Play this hand-made scene.
    pub scene: Option<crate::scenario::Scene>,
    /// Open with this policy (an ONNX one's graph is in `onnx`).
    pub policy: Option<RobotPolicyKind>,
    /// ONNX policies loaded (and checked) by the caller.
    pub onnx: LearnedModels,
}
