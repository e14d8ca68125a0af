//! The policy network as an ONNX model (`gaitlab export --format onnx`):
//! protobuf written by hand (ONNX's onnx.proto3 field numbers, opset 17),
//! one graph from the raw observation to the action:
//!
//! obs (N x 49, float32) -> Cast to double -> (x - mean) / sqrt(var + 1e-8)
//! -> Clip(-clip, clip) -> Cast to float -> Gemm (W^T, b) and the
//! activation per hidden layer -> Gemm -> the first 12 outputs (Slice) ->
//! Tanh for SAC -> action (N x 12). The normaliser runs in double as
//! gaitlab's does; the layers in float.

use crate::rl::export::{PolicyExport, VAR_EPS};
use crate::rl::nn::Activation;

/// A protobuf message being written: fields in order.
#[derive(Default)]
struct Message(Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        loop {
            let byte = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.0.push(byte);
                return;
            }
            self.0.push(byte | 0x80);
        }
    }

    fn key(&mut self, field: u32, wire: u8) {
        self.varint(((field as u64) << 3) | wire as u64);
    }

    fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.key(field, 0);
        self.varint(v as u64);
        self
    }

    fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, 2);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }

    fn text(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }

    fn message(&mut self, field: u32, m: &Message) -> &mut Self {
        self.bytes(field, &m.0)
    }
}

// TensorProto.DataType.
const FLOAT: i64 = 1;
const INT64: i64 = 7;
const DOUBLE: i64 = 11;

/// An initializer: dims (1), data_type (2), name (8), raw_data (9).
fn tensor(name: &str, dims: &[usize], data_type: i64, raw: Vec<u8>) -> Message {
    let mut t = Message::default();
    for &d in dims {
        t.int(1, d as i64);
    }
    t.int(2, data_type).text(8, name).bytes(9, &raw);
    t
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn f64s(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A node: input (1), output (2), name (3), op_type (4), attribute (5).
fn node(op: &str, inputs: &[&str], output: &str, attributes: &[Message]) -> Message {
    let mut n = Message::default();
    for i in inputs {
        n.text(1, i);
    }
    n.text(2, output).text(3, output).text(4, op);
    for a in attributes {
        n.message(5, a);
    }
    n
}

/// An integer attribute: name (1), i (3), type (20: INT = 2).
fn int_attribute(name: &str, v: i64) -> Message {
    let mut a = Message::default();
    a.text(1, name).int(3, v).int(20, 2);
    a
}

/// An input or output: a float tensor of shape [N, width] (N symbolic).
fn value_info(name: &str, width: usize) -> Message {
    let mut batch = Message::default();
    batch.text(2, "N");
    let mut features = Message::default();
    features.int(1, width as i64);
    let mut shape = Message::default();
    shape.message(1, &batch).message(1, &features);
    let mut tensor_type = Message::default();
    tensor_type.int(1, FLOAT).message(2, &shape);
    let mut ty = Message::default();
    ty.message(1, &tensor_type);
    let mut v = Message::default();
    v.text(1, name).message(2, &ty);
    v
}

/// The model's bytes.
pub fn model(policy: &PolicyExport, obs_dim: usize) -> Vec<u8> {
    let mut nodes = Vec::new();
    let mut inits = Vec::new();
    let mut x = "obs".to_string();
    if let Some(n) = &policy.normalizer {
        normalizer(n, obs_dim, &mut nodes, &mut inits);
        x = "z".into();
    }
    let last = policy.layers.len() - 1;
    for (i, (w, b)) in policy.layers.iter().enumerate() {
        let (wn, bn, out) = (format!("w{i}"), format!("b{i}"), format!("h{i}"));
        inits.push(tensor(&wn, &w.shape, FLOAT, f32s(&w.data)));
        inits.push(tensor(&bn, &b.shape, FLOAT, f32s(&b.data)));
        let gemm = node("Gemm", &[&x, &wn, &bn], &out, &[int_attribute("transB", 1)]);
        nodes.push(gemm);
        x = out;
        if i < last {
            let (op, act) = match policy.activation {
                Activation::Tanh => ("Tanh", format!("a{i}")),
                Activation::Relu => ("Relu", format!("a{i}")),
                Activation::Elu => ("Elu", format!("a{i}")),
            };
            nodes.push(node(op, &[&x], &act, &[]));
            x = act;
        }
    }
    let outputs = policy.layers[last].1.data.len();
    if outputs != policy.action_dim {
        let i64s = |v: i64| v.to_le_bytes().to_vec();
        inits.push(tensor("slice_start", &[1], INT64, i64s(0)));
        inits.push(tensor(
            "slice_end",
            &[1],
            INT64,
            i64s(policy.action_dim as i64),
        ));
        inits.push(tensor("slice_axis", &[1], INT64, i64s(1)));
        let inputs = [x.as_str(), "slice_start", "slice_end", "slice_axis"];
        nodes.push(node("Slice", &inputs, "mean", &[]));
        x = "mean".into();
    }
    if policy.squash {
        nodes.push(node("Tanh", &[&x], "squashed", &[]));
        x = "squashed".into();
    }
    nodes.push(node("Identity", &[&x], "action", &[]));
    wrap(policy, obs_dim, &nodes, &inits)
}

/// The observation normaliser as nodes: cast to f64, centre, scale, clip,
/// cast back to f32 as `z`.
fn normalizer(
    n: &crate::rl::export::Normalizer,
    obs_dim: usize,
    nodes: &mut Vec<Message>,
    inits: &mut Vec<Message>,
) {
    let std: Vec<f64> = n.var.iter().map(|v| (v + VAR_EPS).sqrt()).collect();
    inits.push(tensor("obs_mean", &[obs_dim], DOUBLE, f64s(&n.mean)));
    inits.push(tensor("obs_std", &[obs_dim], DOUBLE, f64s(&std)));
    inits.push(tensor("clip_low", &[], DOUBLE, f64s(&[-n.clip])));
    inits.push(tensor("clip_high", &[], DOUBLE, f64s(&[n.clip])));
    nodes.push(node(
        "Cast",
        &["obs"],
        "obs_f64",
        &[int_attribute("to", DOUBLE)],
    ));
    nodes.push(node("Sub", &["obs_f64", "obs_mean"], "centred", &[]));
    nodes.push(node("Div", &["centred", "obs_std"], "scaled", &[]));
    nodes.push(node(
        "Clip",
        &["scaled", "clip_low", "clip_high"],
        "clipped",
        &[],
    ));
    nodes.push(node(
        "Cast",
        &["clipped"],
        "z",
        &[int_attribute("to", FLOAT)],
    ));
}

/// The graph, its inputs and outputs, in an ONNX model (IR 8, opset 17).
fn wrap(policy: &PolicyExport, obs_dim: usize, nodes: &[Message], inits: &[Message]) -> Vec<u8> {
    let mut graph = Message::default();
    for n in nodes {
        graph.message(1, n);
    }
    graph.text(2, &format!("gaitlab_{}_policy", policy.learner));
    for t in inits {
        graph.message(5, t);
    }
    graph
        .message(11, &value_info("obs", obs_dim))
        .message(12, &value_info("action", policy.action_dim));
    let mut opset = Message::default();
    opset.text(1, "").int(2, 17);
    let mut model = Message::default();
    model
        .int(1, 8) // IR version 8 (ONNX 1.13+)
        .text(2, "gaitlab")
        .text(3, env!("CARGO_PKG_VERSION"))
        .message(7, &graph)
        .message(8, &opset);
    model.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_keys_are_protobufs() {
        let mut m = Message::default();
        m.int(1, 300);
        assert_eq!(m.0, [0x08, 0xAC, 0x02]);
        let mut s = Message::default();
        s.text(2, "ab");
        assert_eq!(s.0, [0x12, 2, b'a', b'b']);
    }
}
