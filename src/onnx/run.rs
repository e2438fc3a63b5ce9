//! Running a policy graph: the operators an exported MLP policy is made of (PyTorch's and JAX's
//! exporters, and `empowernav export-onnx`), on float32 matrices. A graph that uses anything else
//! is refused up front, naming the operator, rather than run wrongly.

use std::collections::HashMap;

use super::model::{Dim, FLOAT, MAX_TENSOR_VALUES, Model, Node, Tensor};

/// Operators this runtime executes.
pub const SUPPORTED: &[&str] = &[
    "Gemm",
    "MatMul",
    "Add",
    "Sub",
    "Mul",
    "Div",
    "Relu",
    "Tanh",
    "Sigmoid",
    "Softplus",
    "LeakyRelu",
    "Elu",
    "Neg",
    "Identity",
    "Clip",
    "Flatten",
    "Concat",
    "Constant",
];

/// Why a graph cannot run, or a run failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OnnxError {
    #[error("not an ONNX model: {0}")]
    NotOnnx(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    Shape(String),
    #[error("{0}")]
    NotFinite(String),
}

/// A float32 array of rank 0, 1 or 2.
#[derive(Clone, Debug, PartialEq)]
struct Array {
    dims: Vec<usize>,
    data: Vec<f32>,
}

impl Array {
    fn of(t: &Tensor) -> Result<Self, OnnxError> {
        if t.dims.len() > 2 {
            return Err(OnnxError::Unsupported(format!(
                "tensor {:?} has rank {}; at most 2 is supported",
                t.name,
                t.dims.len()
            )));
        }
        Ok(Self { dims: t.dims.iter().map(|&d| d as usize).collect(), data: t.data.clone() })
    }

    /// (rows, cols) of a matrix; a vector is one row, a scalar 1 x 1.
    fn shape(&self) -> (usize, usize) {
        match self.dims[..] {
            [] => (1, 1),
            [n] => (1, n),
            [r, c] => (r, c),
            _ => unreachable!("rank at most 2"),
        }
    }

    fn map(&self, f: impl Fn(f32) -> f32) -> Self {
        Self { dims: self.dims.clone(), data: self.data.iter().map(|&x| f(x)).collect() }
    }
}

/// `rows x cols` values, where that is at most [`MAX_TENSOR_VALUES`]: checked before anything
/// is allocated, so a small file cannot ask for terabytes.
fn checked_size(rows: usize, cols: usize, name: &str) -> Result<usize, OnnxError> {
    rows.checked_mul(cols).filter(|&n| n <= MAX_TENSOR_VALUES).ok_or_else(|| {
        OnnxError::Shape(format!(
            "{name} would make a {rows} x {cols} tensor; at most {MAX_TENSOR_VALUES} values are allowed"
        ))
    })
}

/// How many inputs each operator takes (ONNX's schema): (least, most).
fn arity(op: &str) -> (usize, usize) {
    match op {
        "Gemm" => (2, 3),
        "MatMul" | "Add" | "Sub" | "Mul" | "Div" => (2, 2),
        "Clip" => (1, 3),
        "Concat" => (1, 1024),
        "Constant" => (0, 0),
        _ => (1, 1),
    }
}

/// `a op b` with numpy broadcasting over rows and columns.
fn broadcast(a: &Array, b: &Array, op: impl Fn(f32, f32) -> f32, name: &str) -> Result<Array, OnnxError> {
    let ((ar, ac), (br, bc)) = (a.shape(), b.shape());
    let rows = if ar == br || br == 1 {
        ar
    } else if ar == 1 {
        br
    } else {
        0
    };
    let cols = if ac == bc || bc == 1 {
        ac
    } else if ac == 1 {
        bc
    } else {
        0
    };
    if rows == 0 || cols == 0 {
        return Err(OnnxError::Shape(format!(
            "{name}: shapes {:?} and {:?} do not broadcast",
            a.dims, b.dims
        )));
    }
    let at = |x: &Array, (r, c): (usize, usize), i: usize, j: usize| x.data[(i % r) * c + (j % c)];
    let mut data = Vec::with_capacity(checked_size(rows, cols, name)?);
    for i in 0..rows {
        for j in 0..cols {
            data.push(op(at(a, (ar, ac), i, j), at(b, (br, bc), i, j)));
        }
    }
    let dims = if a.dims.len().max(b.dims.len()) == 2 { vec![rows, cols] } else { vec![cols] };
    Ok(Array { dims: if a.dims.is_empty() && b.dims.is_empty() { vec![] } else { dims }, data })
}

fn matmul(a: &Array, b: &Array, trans_a: bool, trans_b: bool, name: &str) -> Result<Array, OnnxError> {
    let (ar, ac) = a.shape();
    let (br, bc) = b.shape();
    let (m, k) = if trans_a { (ac, ar) } else { (ar, ac) };
    let (k2, n) = if trans_b { (bc, br) } else { (br, bc) };
    if k != k2 {
        return Err(OnnxError::Shape(format!("{name}: cannot multiply {:?} by {:?}", a.dims, b.dims)));
    }
    let get_a = |i: usize, p: usize| if trans_a { a.data[p * ac + i] } else { a.data[i * ac + p] };
    let mut data = vec![0.0f32; checked_size(m, n, name)?];
    for i in 0..m {
        let row = &mut data[i * n..(i + 1) * n];
        // Row i of the product accumulates a_ip * (row p of B), p in order: the sums of the
        // textbook loop, in a form the compiler vectorises (a policy's step is mostly this).
        for p in 0..k {
            let x = get_a(i, p);
            if x == 0.0 {
                continue;
            }
            if trans_b {
                for (j, r) in row.iter_mut().enumerate() {
                    *r += x * b.data[j * bc + p];
                }
            } else {
                for (r, y) in row.iter_mut().zip(&b.data[p * bc..p * bc + n]) {
                    *r += x * y;
                }
            }
        }
    }
    Ok(Array { dims: vec![m, n], data })
}

/// A graph checked and ready to run: one float32 input `[batch, width]`, one output.
#[derive(Clone, Debug)]
pub struct Runnable {
    nodes: Vec<Node>,
    constants: HashMap<String, Array>,
    input: String,
    output: String,
    /// The input's second dimension.
    pub input_width: usize,
    /// The output's second dimension (found by a trial run).
    pub output_width: usize,
}

/// A node's arity (one output, as many inputs as its operator takes) and its float attributes
/// (finite: a NaN Clip bound or Gemm alpha would run to NaN, or panic in `f32::clamp`).
fn check_node(n: &Node) -> Result<(), OnnxError> {
    let op = n.op_type.as_str();
    let (least, most) = arity(op);
    let given = n.inputs.len();
    if given < least || given > most || n.inputs.iter().take(least.min(1)).any(String::is_empty) {
        return Err(OnnxError::Shape(format!(
            "a {op} node has {given} inputs; {op} takes {least}..={most}, the first named"
        )));
    }
    if n.outputs.len() != 1 || n.outputs[0].is_empty() {
        return Err(OnnxError::Shape(format!(
            "a {op} node has {} outputs; this runtime's operators have one, named",
            n.outputs.len()
        )));
    }
    for a in &n.attributes {
        let tensor_ok = a.t.as_ref().is_none_or(|t| t.data.iter().all(|v| v.is_finite()));
        if a.f.is_some_and(|f| !f.is_finite()) || !tensor_ok {
            return Err(OnnxError::NotFinite(format!(
                "{op} attribute {:?} is NaN or infinite; allowed: finite numbers",
                a.name
            )));
        }
    }
    Ok(())
}

fn float_attr(n: &Node, name: &str, default: f32) -> f32 {
    n.attribute(name).and_then(|a| a.f).unwrap_or(default)
}

fn int_attr(n: &Node, name: &str, default: i64) -> i64 {
    n.attribute(name).and_then(|a| a.i).unwrap_or(default)
}

impl Runnable {
    /// Reads and checks an ONNX file's bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, OnnxError> {
        let model = Model::decode(bytes).map_err(|e| OnnxError::NotOnnx(e.to_string()))?;
        Self::new(&model)
    }

    pub fn new(model: &Model) -> Result<Self, OnnxError> {
        let g = &model.graph;
        let mut constants = HashMap::new();
        for t in &g.initializers {
            if t.data.iter().any(|v| !v.is_finite()) {
                return Err(OnnxError::NotFinite(format!(
                    "weight {:?} holds NaN or infinite values",
                    t.name
                )));
            }
            // ONNX names are unique in a graph: "the last one wins" would run a graph the file
            // does not describe.
            if constants.insert(t.name.clone(), Array::of(t)?).is_some() {
                return Err(OnnxError::Shape(format!(
                    "two initializers are named {:?}; names are unique",
                    t.name
                )));
            }
        }
        // Older exporters list initializers among the inputs too.
        let inputs: Vec<_> = g.inputs.iter().filter(|i| !constants.contains_key(&i.name)).collect();
        let [input] = inputs[..] else {
            return Err(OnnxError::Shape(format!(
                "the graph has {} inputs; a policy has one, [batch, 5 + 7 m]",
                inputs.len()
            )));
        };
        let [output] = &g.outputs[..] else {
            return Err(OnnxError::Shape(format!(
                "the graph has {} outputs; a policy has one, [batch, 2]",
                g.outputs.len()
            )));
        };
        if input.elem_type != FLOAT {
            return Err(OnnxError::Shape(format!(
                "input {:?} has element type {}; float32 (1) expected",
                input.name, input.elem_type
            )));
        }
        let input_width = match &input.dims[..] {
            [batch, Dim::Fixed(w)]
                if (1..=MAX_TENSOR_VALUES as i64).contains(w)
                    && matches!(batch, Dim::Symbolic(_) | Dim::Fixed(1)) =>
            {
                *w as usize
            }
            dims => {
                return Err(OnnxError::Shape(format!(
                    "input {:?} has shape {dims:?}; [batch, width] expected (batch 1 or symbolic, \
                     width 1..={MAX_TENSOR_VALUES})",
                    input.name
                )));
            }
        };
        for n in &g.nodes {
            if !(n.domain.is_empty() || n.domain == "ai.onnx") || !SUPPORTED.contains(&n.op_type.as_str()) {
                return Err(OnnxError::Unsupported(format!(
                    "operator {:?} (domain {:?}) is not supported; supported: {}",
                    n.op_type,
                    n.domain,
                    SUPPORTED.join(", ")
                )));
            }
            check_node(n)?;
            if n.op_type == "Constant" {
                let t = n.attribute("value").and_then(|a| a.t.as_ref()).ok_or_else(|| {
                    OnnxError::Unsupported(
                        "a Constant without a float tensor `value` is not supported".into(),
                    )
                })?;
                if t.data.iter().any(|v| !v.is_finite()) {
                    return Err(OnnxError::NotFinite(format!(
                        "constant {:?} holds NaN or infinite values",
                        n.outputs.first()
                    )));
                }
            }
        }
        let mut runnable = Self {
            nodes: g.nodes.clone(),
            constants,
            input: input.name.clone(),
            output: output.name.clone(),
            input_width,
            output_width: 0,
        };
        // Every value is written once: by the input, an initializer or one node.
        let mut written: std::collections::HashSet<&str> =
            runnable.constants.keys().map(String::as_str).collect();
        for name in std::iter::once(input.name.as_str())
            .chain(g.nodes.iter().flat_map(|n| n.outputs.iter().map(String::as_str)))
        {
            if !written.insert(name) {
                return Err(OnnxError::Shape(format!(
                    "{name:?} is written twice; each value has one writer"
                )));
            }
        }
        let (out, width) = runnable.run(&vec![0.0; input_width], 1)?;
        if out.iter().any(|v| !v.is_finite()) {
            return Err(OnnxError::NotFinite(format!(
                "on an all-zero observation the graph's output is {out:?}: NaN or infinite"
            )));
        }
        runnable.output_width = width;
        Ok(runnable)
    }

    /// Runs `batch` rows of `input` (row-major, `batch x input_width`); the output's rows and its width.
    pub fn run(&self, input: &[f32], batch: usize) -> Result<(Vec<f32>, usize), OnnxError> {
        if Some(input.len()) != batch.checked_mul(self.input_width) {
            return Err(OnnxError::Shape(format!(
                "{} input values for {batch} rows of {}",
                input.len(),
                self.input_width
            )));
        }
        let mut values: HashMap<&str, Array> = HashMap::new();
        values.insert(&self.input, Array { dims: vec![batch, self.input_width], data: input.to_vec() });
        for n in &self.nodes {
            let get = |i: usize| -> Result<&Array, OnnxError> {
                let name = n
                    .inputs
                    .get(i)
                    .filter(|s| !s.is_empty())
                    .ok_or_else(|| OnnxError::Shape(format!("{} is missing its input {i}", n.op_type)))?;
                values.get(name.as_str()).or_else(|| self.constants.get(name)).ok_or_else(|| {
                    OnnxError::Shape(format!("{} reads {name:?} before anything writes it", n.op_type))
                })
            };
            let optional = |i: usize| n.inputs.get(i).filter(|s| !s.is_empty()).map(|_| get(i)).transpose();
            let op = n.op_type.as_str();
            let out = match op {
                "Gemm" => {
                    let (alpha, beta) = (float_attr(n, "alpha", 1.0), float_attr(n, "beta", 1.0));
                    let (ta, tb) = (int_attr(n, "transA", 0) != 0, int_attr(n, "transB", 0) != 0);
                    let mut ab = matmul(get(0)?, get(1)?, ta, tb, op)?;
                    if alpha != 1.0 {
                        ab = ab.map(|x| x * alpha);
                    }
                    match optional(2)? {
                        Some(c) => broadcast(&ab, c, |x, y| x + beta * y, op)?,
                        None => ab,
                    }
                }
                "MatMul" => matmul(get(0)?, get(1)?, false, false, op)?,
                "Add" => broadcast(get(0)?, get(1)?, |x, y| x + y, op)?,
                "Sub" => broadcast(get(0)?, get(1)?, |x, y| x - y, op)?,
                "Mul" => broadcast(get(0)?, get(1)?, |x, y| x * y, op)?,
                "Div" => broadcast(get(0)?, get(1)?, |x, y| x / y, op)?,
                "Relu" => get(0)?.map(|x| x.max(0.0)),
                "Tanh" => get(0)?.map(f32::tanh),
                "Sigmoid" => get(0)?.map(|x| 1.0 / (1.0 + (-x).exp())),
                "Softplus" => get(0)?.map(|x| if x > 20.0 { x } else { x.exp().ln_1p() }),
                "LeakyRelu" => {
                    let alpha = float_attr(n, "alpha", 0.01);
                    get(0)?.map(|x| if x >= 0.0 { x } else { alpha * x })
                }
                "Elu" => {
                    let alpha = float_attr(n, "alpha", 1.0);
                    get(0)?.map(|x| if x >= 0.0 { x } else { alpha * (x.exp() - 1.0) })
                }
                "Neg" => get(0)?.map(|x| -x),
                "Identity" | "Flatten" => get(0)?.clone(),
                "Clip" => {
                    let bound = |i: usize, attr: &str, default: f32| -> Result<f32, OnnxError> {
                        Ok(match optional(i)? {
                            Some(a) => *a.data.first().unwrap_or(&default),
                            None => float_attr(n, attr, default),
                        })
                    };
                    let (lo, hi) = (bound(1, "min", f32::NEG_INFINITY)?, bound(2, "max", f32::INFINITY)?);
                    if lo.is_nan() || hi.is_nan() {
                        return Err(OnnxError::NotFinite("Clip: a NaN bound".into()));
                    }
                    // ONNX's definition, min(max(x, lo), hi): where lo > hi, every value is hi.
                    get(0)?.map(|x| x.max(lo).min(hi))
                }
                "Concat" => {
                    let axis = int_attr(n, "axis", 1);
                    if !(axis == 1 || axis == -1) {
                        return Err(OnnxError::Unsupported(format!(
                            "Concat along axis {axis}; only the feature axis (1) is supported"
                        )));
                    }
                    let parts: Vec<&Array> = (0..n.inputs.len()).map(get).collect::<Result<_, _>>()?;
                    let rows = parts[0].shape().0;
                    if parts.iter().any(|p| p.shape().0 != rows) {
                        return Err(OnnxError::Shape("Concat: inputs with different numbers of rows".into()));
                    }
                    let cols = parts
                        .iter()
                        .try_fold(0usize, |n, p| n.checked_add(p.shape().1))
                        .unwrap_or(usize::MAX);
                    let mut data = Vec::with_capacity(checked_size(rows, cols, op)?);
                    for r in 0..rows {
                        for p in &parts {
                            let c = p.shape().1;
                            data.extend_from_slice(&p.data[r * c..(r + 1) * c]);
                        }
                    }
                    Array { dims: vec![rows, cols], data }
                }
                "Constant" => {
                    Array::of(n.attribute("value").and_then(|a| a.t.as_ref()).expect("checked in new"))?
                }
                other => unreachable!("{other} was checked in new"),
            };
            let name = n.outputs.first().ok_or_else(|| OnnxError::Shape(format!("{op} has no output")))?;
            values.insert(name, out);
        }
        let out = values
            .remove(self.output.as_str())
            .ok_or_else(|| OnnxError::Shape(format!("nothing writes the output {:?}", self.output)))?;
        let (rows, cols) = out.shape();
        if rows != batch {
            return Err(OnnxError::Shape(format!("the output has {rows} rows for {batch} input rows")));
        }
        Ok((out.data, cols))
    }
}
