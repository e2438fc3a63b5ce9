//! The part of ONNX's schema (onnx.proto3) a policy graph uses, read from and written to bytes.
//! Field numbers are the schema's; fields this crate does not use are skipped on reading.

use super::proto::{Reader, Value, WireError, Writer, floats, message, text, varints};

/// ONNX's element type for 32-bit floats.
pub const FLOAT: i64 = 1;

/// The most values any tensor of a policy graph may hold (read from a file, or made by a node):
/// 2^24 floats, 64 MiB, as large as the file cap. A policy MLP's largest is thousands.
pub const MAX_TENSOR_VALUES: usize = 1 << 24;

/// The number of values `dims` hold, where every dim is non-negative and the product is at most
/// [`MAX_TENSOR_VALUES`] (checked at every multiplication, so no product wraps).
pub fn element_count(dims: &[i64]) -> Option<usize> {
    dims.iter().try_fold(1usize, |n, &d| {
        let d = usize::try_from(d).ok()?;
        n.checked_mul(d).filter(|&n| n <= MAX_TENSOR_VALUES)
    })
}

/// A float tensor: an initializer or a constant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tensor {
    pub name: String,
    pub dims: Vec<i64>,
    pub data: Vec<f32>,
}

/// One dimension of a graph input or output.
#[derive(Clone, Debug, PartialEq)]
pub enum Dim {
    Fixed(i64),
    /// A named, symbolic size (`batch`), or none given.
    Symbolic(String),
}

/// A graph input or output: its name, element type and shape.
#[derive(Clone, Debug, PartialEq)]
pub struct ValueInfo {
    pub name: String,
    pub elem_type: i64,
    pub dims: Vec<Dim>,
}

/// A node attribute (the kinds ONNX policy graphs use).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attribute {
    pub name: String,
    pub f: Option<f32>,
    pub i: Option<i64>,
    pub ints: Vec<i64>,
    pub t: Option<Tensor>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Node {
    pub op_type: String,
    pub domain: String,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub attributes: Vec<Attribute>,
}

impl Node {
    pub fn attribute(&self, name: &str) -> Option<&Attribute> {
        self.attributes.iter().find(|a| a.name == name)
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Graph {
    pub nodes: Vec<Node>,
    pub initializers: Vec<Tensor>,
    pub inputs: Vec<ValueInfo>,
    pub outputs: Vec<ValueInfo>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    pub ir_version: i64,
    /// The default domain's opset version.
    pub opset: i64,
    pub producer: String,
    pub graph: Graph,
}

type Result<T> = std::result::Result<T, WireError>;

fn int(v: Value<'_>) -> Result<i64> {
    match v {
        Value::Varint(v) => Ok(v as i64),
        _ => Err(WireError("expected an integer".into())),
    }
}

fn each<'a>(bytes: &'a [u8], mut f: impl FnMut(u32, Value<'a>) -> Result<()>) -> Result<()> {
    let mut r = Reader::new(bytes);
    while let Some((field, value)) = r.next_field()? {
        f(field, value)?;
    }
    Ok(())
}

fn tensor(bytes: &[u8]) -> Result<Tensor> {
    let mut t = Tensor::default();
    let mut data_type = FLOAT;
    let mut raw: Option<&[u8]> = None;
    each(bytes, |field, v| {
        match field {
            1 => t.dims.extend(varints(v)?.into_iter().map(|d| d as i64)),
            2 => data_type = int(v)?,
            4 => t.data.extend(floats(v)?),
            8 => t.name = text(v)?,
            9 => raw = Some(message(v)?),
            // External data, other element types' fields: not supported (checked below).
            13 => return Err(WireError("tensors stored outside the file are not supported".into())),
            _ => {}
        }
        Ok(())
    })?;
    if data_type != FLOAT {
        return Err(WireError(format!(
            "tensor {:?} has element type {data_type}; only float32 (1) is supported",
            t.name
        )));
    }
    if let Some(raw) = raw {
        if raw.len() % 4 != 0 {
            return Err(WireError(format!(
                "tensor {:?}: raw data of {} bytes is not float32s",
                t.name,
                raw.len()
            )));
        }
        t.data = raw.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect();
    }
    // Checked: dims such as [2^62, 12] wrap to 0 in a plain product and would pass.
    let count = element_count(&t.dims).ok_or_else(|| {
        WireError(format!(
            "tensor {:?}: dims {:?} are negative or hold more than {MAX_TENSOR_VALUES} values",
            t.name, t.dims
        ))
    })?;
    if count != t.data.len() {
        return Err(WireError(format!(
            "tensor {:?}: dims {:?} do not hold its {} values",
            t.name,
            t.dims,
            t.data.len()
        )));
    }
    Ok(t)
}

fn value_info(bytes: &[u8]) -> Result<ValueInfo> {
    let mut info = ValueInfo { name: String::new(), elem_type: 0, dims: Vec::new() };
    each(bytes, |field, v| {
        match field {
            1 => info.name = text(v)?,
            // TypeProto { tensor_type = 1: { elem_type = 1, shape = 2: { dim = 1: { value 1 | param 2 } } } }
            2 => each(message(v)?, |f, v| {
                if f == 1 {
                    each(message(v)?, |f, v| {
                        match f {
                            1 => info.elem_type = int(v)?,
                            2 => each(message(v)?, |f, v| {
                                if f == 1 {
                                    let mut dim = Dim::Symbolic(String::new());
                                    each(message(v)?, |f, v| {
                                        match f {
                                            1 => dim = Dim::Fixed(int(v)?),
                                            2 => dim = Dim::Symbolic(text(v)?),
                                            _ => {}
                                        }
                                        Ok(())
                                    })?;
                                    info.dims.push(dim);
                                }
                                Ok(())
                            })?,
                            _ => {}
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?,
            _ => {}
        }
        Ok(())
    })?;
    Ok(info)
}

fn attribute(bytes: &[u8]) -> Result<Attribute> {
    let mut a = Attribute::default();
    each(bytes, |field, v| {
        match field {
            1 => a.name = text(v)?,
            2 => a.f = floats(v)?.first().copied(),
            3 => a.i = Some(int(v)?),
            5 => a.t = Some(tensor(message(v)?)?),
            8 => a.ints.extend(varints(v)?.into_iter().map(|x| x as i64)),
            _ => {}
        }
        Ok(())
    })?;
    Ok(a)
}

fn node(bytes: &[u8]) -> Result<Node> {
    let mut n = Node::default();
    each(bytes, |field, v| {
        match field {
            1 => n.inputs.push(text(v)?),
            2 => n.outputs.push(text(v)?),
            4 => n.op_type = text(v)?,
            5 => n.attributes.push(attribute(message(v)?)?),
            7 => n.domain = text(v)?,
            _ => {}
        }
        Ok(())
    })?;
    Ok(n)
}

fn graph(bytes: &[u8]) -> Result<Graph> {
    let mut g = Graph::default();
    each(bytes, |field, v| {
        match field {
            1 => g.nodes.push(node(message(v)?)?),
            5 => g.initializers.push(tensor(message(v)?)?),
            11 => g.inputs.push(value_info(message(v)?)?),
            12 => g.outputs.push(value_info(message(v)?)?),
            _ => {}
        }
        Ok(())
    })?;
    Ok(g)
}

impl Model {
    /// Reads an ONNX file's bytes.
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        let mut m = Model::default();
        let mut graphs = 0;
        each(bytes, |field, v| {
            match field {
                1 => m.ir_version = int(v)?,
                2 => m.producer = text(v)?,
                7 => {
                    m.graph = graph(message(v)?)?;
                    graphs += 1;
                }
                8 => {
                    let (mut domain, mut version) = (String::new(), 0);
                    each(message(v)?, |f, v| {
                        match f {
                            1 => domain = text(v)?,
                            2 => version = int(v)?,
                            _ => {}
                        }
                        Ok(())
                    })?;
                    if domain.is_empty() || domain == "ai.onnx" {
                        m.opset = version;
                    }
                }
                _ => {}
            }
            Ok(())
        })?;
        if graphs != 1 || m.ir_version <= 0 {
            return Err(WireError(format!(
                "an ONNX model has an IR version and one graph (found IR version {}, {graphs} graphs)",
                m.ir_version
            )));
        }
        Ok(m)
    }

    /// The model as an ONNX file's bytes.
    pub fn encode(&self) -> Vec<u8> {
        fn tensor(t: &Tensor) -> Vec<u8> {
            let mut w = Writer::default();
            w.packed_ints(1, &t.dims).int(2, FLOAT).text(8, &t.name);
            let raw: Vec<u8> = t.data.iter().flat_map(|v| v.to_le_bytes()).collect();
            w.bytes(9, &raw);
            w.0
        }
        fn value_info(v: &ValueInfo) -> Vec<u8> {
            let mut shape = Writer::default();
            for d in &v.dims {
                let mut dim = Writer::default();
                match d {
                    Dim::Fixed(n) => dim.int(1, *n),
                    Dim::Symbolic(s) => dim.text(2, s),
                };
                shape.bytes(1, &dim.0);
            }
            let mut tensor_type = Writer::default();
            tensor_type.int(1, v.elem_type).bytes(2, &shape.0);
            let mut type_proto = Writer::default();
            type_proto.bytes(1, &tensor_type.0);
            let mut w = Writer::default();
            w.text(1, &v.name).bytes(2, &type_proto.0);
            w.0
        }
        let mut g = Writer::default();
        for n in &self.graph.nodes {
            let mut w = Writer::default();
            for i in &n.inputs {
                w.text(1, i);
            }
            for o in &n.outputs {
                w.text(2, o);
            }
            w.text(4, &n.op_type);
            for a in &n.attributes {
                let mut aw = Writer::default();
                aw.text(1, &a.name);
                // AttributeProto.type: FLOAT 1, INT 2, TENSOR 4, INTS 7.
                if let Some(f) = a.f {
                    aw.float(2, f).int(20, 1);
                } else if let Some(i) = a.i {
                    aw.int(3, i).int(20, 2);
                } else if let Some(t) = &a.t {
                    aw.bytes(5, &tensor(t)).int(20, 4);
                } else {
                    aw.packed_ints(8, &a.ints).int(20, 7);
                }
                w.bytes(5, &aw.0);
            }
            if !n.domain.is_empty() {
                w.text(7, &n.domain);
            }
            g.bytes(1, &w.0);
        }
        g.text(2, "policy");
        for t in &self.graph.initializers {
            g.bytes(5, &tensor(t));
        }
        for v in &self.graph.inputs {
            g.bytes(11, &value_info(v));
        }
        for v in &self.graph.outputs {
            g.bytes(12, &value_info(v));
        }
        let mut opset = Writer::default();
        opset.text(1, "").int(2, self.opset);
        let mut m = Writer::default();
        m.int(1, self.ir_version).text(2, &self.producer).bytes(7, &g.0).bytes(8, &opset.0);
        m.0
    }
}
