//! A robot policy from an ONNX graph (the README's contract): the SAC observation of the m nearest
//! humans in, (vx, vy) in units of v_pref out, turned into a velocity as SAC's is. The graph is
//! checked when it is loaded: its input must be `[batch, 5 + 7 m]` (contract 1, no walls seen) or
//! `[batch, 5 + 7 m + 16]` (contract 2: then 16 ray distances to the walls, [`RAYS`]), and its
//! output `[batch, 2]`. The two widths never coincide (16 is not a multiple of 7). A contract 1
//! graph drives only scenes without walls.

use std::path::Path;
use std::sync::Arc;

use bevy::math::DVec2;

use super::sac::{observation, velocity_of};
use super::sac_network::{ACTION_DIM, HUMAN_STATE_DIM, ROBOT_STATE_DIM};
use super::{RobotObservation, RobotPolicy};
use crate::onnx::Runnable;

/// Largest ONNX file read: a policy MLP is kilobytes to a few megabytes.
pub const MAX_FILE_BYTES: usize = 64 << 20;

/// Why a file of `len` bytes is not read as a policy graph.
pub fn size_problem(len: u64) -> String {
    format!("{len} bytes; allowed at most {MAX_FILE_BYTES} (64 MiB) for a policy graph")
}

/// An ONNX file's bytes, its size checked before it is read; the error names the file.
pub fn read_file(path: &Path) -> Result<Vec<u8>, String> {
    match std::fs::metadata(path) {
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
        Ok(m) if !m.is_file() => return Err(format!("{} is not a file: name an .onnx file", path.display())),
        Ok(m) if m.len() > MAX_FILE_BYTES as u64 => {
            return Err(format!("{}: {}", path.display(), size_problem(m.len())));
        }
        Ok(_) => {}
    }
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Contract 2's wall observation: this many rays from the robot, the first towards its goal and
/// the rest evenly round counter-clockwise, each the distance (m) to the first wall along it,
/// at most [`RAY_RANGE`] (which stands for "nothing within range").
pub const RAYS: usize = 16;
pub const RAY_RANGE: f64 = 4.0;

/// The rays of contract 2 for a robot at `robot` among `walls`.
pub fn rays_of(robot: &super::FullState, walls: &crate::walls::Walls) -> Vec<f32> {
    let d = robot.goal - robot.position;
    let mut out = Vec::with_capacity(RAYS);
    walls.rays(robot.position, d.y.atan2(d.x), RAYS, RAY_RANGE, &mut out);
    out.into_iter().map(|x| x as f32).collect()
}

/// A graph's input: SAC's observation of the `m` nearest humans, then, for a graph that sees
/// walls (contract 2), the rays to them: both in the frame toward the robot's waypoint past the
/// walls (`walls::route`; its goal on the open floor), so contract 1 on the open floor is
/// unchanged. SAC's own observation and the Python env's `sac-walls` are this too.
pub fn contract_observation(
    robot: &super::FullState,
    humans: &[super::ObservableState],
    m: usize,
    walls: Option<(&crate::walls::Walls, bevy::math::DVec2)>,
) -> Vec<f32> {
    match walls {
        None => observation(robot, humans, m),
        Some((walls, waypoint)) => {
            let heading = super::FullState { goal: waypoint, ..*robot };
            let mut input = observation(&heading, humans, m);
            input.extend(rays_of(&heading, walls));
            input
        }
    }
}

/// A checked policy graph, the number of humans its input observes, and whether it sees walls
/// (contract 2).
#[derive(Clone, Debug)]
pub struct OnnxModel {
    pub graph: Arc<Runnable>,
    pub humans_observed: usize,
    pub sees_walls: bool,
}

impl OnnxModel {
    /// Checks a graph against the contract.
    pub fn new(graph: Runnable) -> Result<Self, String> {
        let width = graph.input_width;
        let humans = |w: usize| {
            (w >= ROBOT_STATE_DIM && (w - ROBOT_STATE_DIM).is_multiple_of(HUMAN_STATE_DIM))
                .then(|| (w - ROBOT_STATE_DIM) / HUMAN_STATE_DIM)
        };
        let (humans_observed, sees_walls) = match (humans(width), width.checked_sub(RAYS).and_then(humans)) {
            (Some(m), _) => (m, false),
            (None, Some(m)) => (m, true),
            (None, None) => {
                return Err(format!(
                    "the input is [batch, {width}]; a policy's is [batch, 5 + 7 m] ({ROBOT_STATE_DIM} robot \
                     numbers, {HUMAN_STATE_DIM} per observed human: 5, 12, 19, ...) or, seeing walls, \
                     [batch, 5 + 7 m + {RAYS}] (21, 28, 35, ...)"
                ));
            }
        };
        if graph.output_width != ACTION_DIM {
            return Err(format!(
                "the output is [batch, {}]; a policy's is [batch, {ACTION_DIM}] (vx, vy in units of v_pref)",
                graph.output_width
            ));
        }
        Ok(Self { humans_observed, sees_walls, graph: Arc::new(graph) })
    }

    /// Why this graph cannot drive a scene with walls (contract 1 observes none), if it cannot.
    pub fn problem_with_walls(&self, name: &str) -> Option<String> {
        (!self.sees_walls).then(|| {
            format!(
                "onnx:{name} observes no walls (its input is [batch, 5 + 7 m], contract 1): a scene with walls \
                 needs [batch, 5 + 7 m + {RAYS}] (contract 2, README \"Evaluate your own policy\")"
            )
        })
    }

    /// Reads, checks and loads an ONNX file; the error names the file and what is wrong.
    pub fn load(path: &Path) -> Result<Self, String> {
        let bytes = read_file(path)?;
        Self::from_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Checks and loads an ONNX file's bytes (the browser's file input and drop give bytes).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() > MAX_FILE_BYTES {
            return Err(size_problem(bytes.len() as u64));
        }
        Runnable::from_bytes(bytes).map_err(|e| e.to_string()).and_then(Self::new)
    }
}

/// The robot an ONNX graph drives.
#[derive(Clone, Debug)]
pub struct OnnxPolicy {
    pub name: crate::config::OnnxName,
    pub model: OnnxModel,
    /// Why the last action could not be used.
    failure: Option<String>,
}

impl OnnxPolicy {
    pub fn new(name: crate::config::OnnxName, model: OnnxModel) -> Self {
        Self { name, model, failure: None }
    }
}

impl RobotPolicy for OnnxPolicy {
    fn name(&self) -> &'static str {
        self.name.as_str()
    }

    fn act(&mut self, ob: &RobotObservation) -> DVec2 {
        let robot = ob.robot;
        if robot.at_goal() {
            return DVec2::ZERO;
        }
        if !self.model.sees_walls && !ob.walls.is_empty() {
            // Checked before runs start; a scene edited to have walls ends here, said plainly.
            self.failure = self.model.problem_with_walls(self.name.as_str());
            return DVec2::ZERO;
        }
        let walls = self.model.sees_walls.then_some((ob.walls, ob.waypoint));
        let input = contract_observation(&robot, ob.humans, self.model.humans_observed, walls);
        match self.model.graph.run(&input, 1) {
            // A huge finite action is scaled to v_pref, as the contract says.
            Ok((out, _)) if out.iter().all(|v| v.is_finite()) => velocity_of([out[0], out[1]], robot.v_pref),
            // A non-finite action (the graph's own arithmetic) is an error, never a quiet stop.
            Ok((out, _)) => {
                self.failure =
                    Some(format!("{} gave the action {out:?}: NaN or infinite", self.name.as_str()));
                DVec2::ZERO
            }
            Err(e) => {
                self.failure = Some(format!("{} failed: {e}", self.name.as_str()));
                DVec2::ZERO
            }
        }
    }

    fn reset(&mut self) {
        self.failure = None;
    }

    fn failure(&self) -> Option<String> {
        self.failure.clone()
    }
}

/// A graph with the contract's input `observation` `[batch, 5 + 7 m]` and output `action`
/// `[batch, 2]`, and no nodes yet.
pub fn contract_graph(humans_observed: usize) -> crate::onnx::model::Graph {
    contract_graph_of(humans_observed, false)
}

/// The input's width: contract 1, or 2 where the graph sees walls.
pub fn contract_width(humans_observed: usize, sees_walls: bool) -> usize {
    ROBOT_STATE_DIM + HUMAN_STATE_DIM * humans_observed + if sees_walls { RAYS } else { 0 }
}

/// [`contract_graph`], of contract 2 (`[batch, 5 + 7 m + 16]`) where `sees_walls`.
pub fn contract_graph_of(humans_observed: usize, sees_walls: bool) -> crate::onnx::model::Graph {
    use crate::onnx::model::{Dim, FLOAT, Graph, ValueInfo};
    let width = contract_width(humans_observed, sees_walls);
    let value = |name: &str, width: usize| ValueInfo {
        name: name.into(),
        elem_type: FLOAT,
        dims: vec![Dim::Symbolic("batch".into()), Dim::Fixed(width as i64)],
    };
    Graph {
        inputs: vec![value("observation", width)],
        outputs: vec![value("action", ACTION_DIM)],
        ..Default::default()
    }
}

/// A node with one output.
pub fn node(op: &str, inputs: Vec<String>, output: String) -> crate::onnx::model::Node {
    crate::onnx::model::Node { op_type: op.into(), inputs, outputs: vec![output], ..Default::default() }
}

/// The model file around a policy graph (as `export-onnx` writes it).
pub fn model_of(graph: crate::onnx::model::Graph) -> crate::onnx::Model {
    crate::onnx::Model { ir_version: 8, opset: 13, producer: "empowernav export-onnx".into(), graph }
}

/// The tiny example (`export-onnx --policy example`, shipped as [`EXAMPLE_FILE`]): one Gemm whose
/// weights are zero and whose bias is (0, 1), so it always asks for v_pref along +y, where
/// CrowdNav's scenarios put the robot's goal (it starts at (0, -4), its goal is (0, 4)). On those
/// scenes it drives as the Linear robot does; a file to try the contract with, not a good policy.
pub fn straight_example(humans_observed: usize) -> crate::onnx::Model {
    straight_example_of(humans_observed, false)
}

/// [`straight_example`] of contract 2 (it reads the rays and ignores them).
pub fn straight_example_of(humans_observed: usize, sees_walls: bool) -> crate::onnx::Model {
    use crate::onnx::model::Tensor;
    let width = contract_width(humans_observed, sees_walls);
    let mut graph = contract_graph_of(humans_observed, sees_walls);
    graph.initializers.push(Tensor {
        name: "w".into(),
        dims: vec![width as i64, 2],
        data: vec![0.0; width * 2],
    });
    graph.initializers.push(Tensor { name: "b".into(), dims: vec![2], data: vec![0.0, 1.0] });
    graph.nodes.push(node("Gemm", vec!["observation".into(), "w".into(), "b".into()], "action".into()));
    model_of(graph)
}

/// Where the example is shipped (its bytes are what [`straight_example`] of 5 humans writes).
pub const EXAMPLE_FILE: &str = "assets/models/onnx/straight-up.onnx";
