//! The learners' networks: small dense MLPs with a hand-written backward
//! pass over flat f32 buffers. For the fixed, small networks of this paper
//! (49 -> 256 -> 256 -> 12) a general autograd spends most of its time on
//! per-op overhead (allocation, graph building); here each layer is one
//! matrix product (bluss's `matrixmultiply`) with the bias and the
//! activation fused around it, the buffers are reused, and a backward pass
//! is three loops per layer. Gradients are tested against candle's autograd
//! (tests/reference: the same MLP, the same initialisation) and against
//! finite differences; checkpoints stay safetensors under the same tensor
//! names as before.

use std::ops::Range;
use std::path::Path;

use rand_chacha::ChaCha8Rng;

use super::kernels;
use super::nn::{orthogonal, Activation};
use super::tensors::{Array, Tensors};
use super::{RlError, R};

/// One named tensor of a [`ParamSet`]: where it sits in the flat buffer.
#[derive(Debug, Clone)]
pub struct Entry {
    pub name: String,
    pub offset: usize,
    pub shape: Vec<usize>,
}

impl Entry {
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn range(&self) -> Range<usize> {
        self.offset..self.offset + self.len()
    }
}

/// Named parameters in one flat buffer, in creation order (the unit an
/// optimiser steps and a checkpoint saves).
#[derive(Debug, Clone, Default)]
pub struct ParamSet {
    pub data: Vec<f32>,
    pub entries: Vec<Entry>,
}

impl ParamSet {
    /// Appends a tensor; returns its range in the buffer.
    pub fn add(&mut self, name: &str, shape: &[usize], values: Vec<f32>) -> Range<usize> {
        let entry = Entry {
            name: name.to_string(),
            offset: self.data.len(),
            shape: shape.to_vec(),
        };
        assert_eq!(values.len(), entry.len(), "parameter '{name}'");
        self.data.extend(values);
        let range = entry.range();
        self.entries.push(entry);
        range
    }

    pub fn len(&self) -> usize {
        self.data.len()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn get(&self, name: &str) -> Option<&[f32]> {
        self.entries
            .iter()
            .find(|e| e.name == name)
            .map(|e| &self.data[e.range()])
    }

    /// Each entry as an array named `prefix` + name (for safetensors),
    /// from `values` laid out as this set (its own data, or an optimiser
    /// moment).
    pub fn tensors(&self, values: &[f32], prefix: &str, suffix: &str) -> Tensors {
        self.tensors_where(values, prefix, suffix, &|_| true)
    }

    /// `tensors` of the entries whose names `keep` accepts.
    pub fn tensors_where(
        &self,
        values: &[f32],
        prefix: &str,
        suffix: &str,
        keep: &dyn Fn(&str) -> bool,
    ) -> Tensors {
        self.entries
            .iter()
            .filter(|e| keep(&e.name))
            .map(|e| {
                let t = Array::new(&e.shape, &values[e.range()]);
                (format!("{prefix}{}{suffix}", e.name), t)
            })
            .collect()
    }

    /// Reads every entry from `tensors` (named `prefix` + name + `suffix`)
    /// into `values`; a missing tensor or a shape the config does not give
    /// is an error naming it and the checkpoint.
    pub fn restore(
        &self,
        values: &mut [f32],
        tensors: &Tensors,
        prefix: &str,
        suffix: &str,
        dir: &Path,
    ) -> R<()> {
        self.restore_where(values, tensors, prefix, suffix, dir, &|_| true)
    }

    /// `restore` of the entries whose names `keep` accepts (the others are
    /// left as they are).
    pub fn restore_where(
        &self,
        values: &mut [f32],
        tensors: &Tensors,
        prefix: &str,
        suffix: &str,
        dir: &Path,
        keep: &dyn Fn(&str) -> bool,
    ) -> R<()> {
        for e in self.entries.iter().filter(|e| keep(&e.name)) {
            let key = format!("{prefix}{}{suffix}", e.name);
            let t = tensors.get(&key).ok_or_else(|| {
                RlError::checkpoint(
                    dir,
                    format!("missing tensor '{key}' (does it match the config?)"),
                )
            })?;
            if t.shape != e.shape {
                return Err(RlError::checkpoint(
                    dir,
                    format!(
                        "tensor '{key}' has shape {:?}, the config needs {:?}",
                        t.shape, e.shape
                    ),
                ));
            }
            values[e.range()].copy_from_slice(&t.data);
        }
        Ok(())
    }
}

/// Where one layer's weight (outputs x inputs, row-major as PyTorch's) and
/// bias sit, relative to the start of its network's span.
#[derive(Debug, Clone)]
struct LayerAt {
    weight: usize,
    bias: usize,
    inputs: usize,
    outputs: usize,
}

/// An MLP: hidden layers with an activation, a linear output. Its
/// parameters are one contiguous span of a [`ParamSet`]; forward and
/// backward take that span (`&set.data[net.span()]`), so that two
/// networks of one set can run on two threads.
#[derive(Debug, Clone)]
pub struct Mlp {
    pub sizes: Vec<usize>,
    pub activation: Activation,
    layers: Vec<LayerAt>,
    span: Range<usize>,
}

/// The activations of one forward pass, kept for the backward pass; reused
/// across calls so that the hot loop allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Tape {
    rows: usize,
    input: Vec<f32>,
    /// Each layer's output (after the activation for hidden layers).
    outputs: Vec<Vec<f32>>,
    /// Scratch for the gradient flowing back.
    grad: Vec<f32>,
    grad_next: Vec<f32>,
}

impl Tape {
    /// The last forward pass's output (rows x outputs).
    pub fn output(&self) -> &[f32] {
        self.outputs.last().map_or(&[], |v| v.as_slice())
    }

    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// C = A B + beta * C for row-major A (m x k, or its transpose when
/// `a_t`), B (k x n, or transposed when `b_t`), C (m x n).
///
/// A large product is split by rows of C into two halves run side by side
/// (rayon::join) when rayon has more than one thread. The split changes no
/// bit: every element of C is the same chain of multiply-adds over k in
/// either half (the kernel blocks k the same way whatever m is, and a
/// partial tile's masked path adds exactly as a full tile's), so results
/// do not depend on the thread count (tested).
#[allow(clippy::too_many_arguments)]
pub fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    a_t: bool,
    b: &[f32],
    b_t: bool,
    beta: f32,
    c: &mut [f32],
) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    let split = rayon::current_num_threads() > 1 && m * k * n >= SPLIT_MIN_MACS && m >= 2 * 16;
    // Strides of the logical (m x k) and (k x n) matrices; a transposed A
    // is stored k x m, so its row stride is 1 and its column stride m.
    let (rsa, csa) = if a_t {
        (1, m as isize)
    } else {
        (k as isize, 1)
    };
    if split {
        // The first half's rows, a multiple of 16 (the kernel's tile
        // height: not needed for the bits, only for tidy tiles).
        let top = (m / 2).div_ceil(16) * 16;
        let (c_top, c_bottom) = c[..m * n].split_at_mut(top * n);
        // SAFETY (both halves): the logical A rows 0..top and top..m sit at
        // these offsets with the strides above; the slices were asserted.
        let a_bottom = if a_t { &a[top..] } else { &a[top * k..] };
        rayon::join(
            || unsafe { sgemm(top, k, n, a, rsa, csa, b, b_t, beta, c_top) },
            || unsafe { sgemm(m - top, k, n, a_bottom, rsa, csa, b, b_t, beta, c_bottom) },
        );
    } else {
        // SAFETY: as above, for all m rows.
        unsafe { sgemm(m, k, n, a, rsa, csa, b, b_t, beta, c) }
    }
}

/// Products of at least this many multiply-adds are split on two threads
/// (below it, the join costs more than half the product; 256 x 61 x 256,
/// SAC's first layer at batch 256, is about 4 M).
const SPLIT_MIN_MACS: usize = 1 << 21;

/// matrixmultiply's sgemm of an m-row block: A's rows with strides
/// (rsa, csa) from `a`'s start, B (k x n, transposed when `b_t`), C rows
/// contiguous (n wide).
///
/// # Safety
/// `a` must hold the m x k block the strides describe, `b` k x n, `c` m x n.
#[allow(clippy::too_many_arguments)]
unsafe fn sgemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    rsa: isize,
    csa: isize,
    b: &[f32],
    b_t: bool,
    beta: f32,
    c: &mut [f32],
) {
    let (rsb, csb) = if b_t {
        (1, k as isize)
    } else {
        (n as isize, 1)
    };
    matrixmultiply::sgemm(
        m,
        k,
        n,
        1.0,
        a.as_ptr(),
        rsa,
        csa,
        b.as_ptr(),
        rsb,
        csb,
        beta,
        c.as_mut_ptr(),
        n as isize,
        1,
    );
}

/// Floating-point operations of one forward and backward pass of one row
/// through `sizes` (2 per multiply-add: the forward product, dW, and dX of
/// every layer but the first, whose input gradient is not needed).
pub fn flops_per_row(sizes: &[usize]) -> f64 {
    let macs: Vec<f64> = sizes.windows(2).map(|w| (w[0] * w[1]) as f64).collect();
    let total: f64 = macs.iter().sum();
    2.0 * (3.0 * total - macs.first().copied().unwrap_or(0.0))
}

impl Mlp {
    /// `sizes` = [inputs, hidden..., outputs]; initialised as `nn::Mlp`
    /// (orthogonal, hidden gain sqrt(2), output gain `out_gain`, zero
    /// biases; the same draws in the same order, so both give the same
    /// weights from one seed). Tensors named `{name}.{i}.weight|bias`.
    pub fn new(
        params: &mut ParamSet,
        name: &str,
        sizes: &[usize],
        activation: Activation,
        out_gain: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let start = params.len();
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let (inputs, outputs) = (sizes[i], sizes[i + 1]);
                let gain = if i + 1 == n { out_gain } else { 2f64.sqrt() };
                let w = params.add(
                    &format!("{name}.{i}.weight"),
                    &[outputs, inputs],
                    orthogonal(outputs, inputs, gain, rng),
                );
                let b = params.add(&format!("{name}.{i}.bias"), &[outputs], vec![0.0; outputs]);
                LayerAt {
                    weight: w.start - start,
                    bias: b.start - start,
                    inputs,
                    outputs,
                }
            })
            .collect();
        Self {
            sizes: sizes.to_vec(),
            activation,
            layers,
            span: start..params.len(),
        }
    }

    /// Each layer's weight (outputs x inputs) and bias, from this
    /// network's span of parameters (`&set.data[net.span()]`).
    pub fn layer_arrays(&self, params: &[f32]) -> Vec<(Array, Array)> {
        self.layers
            .iter()
            .map(|l| {
                let w = &params[l.weight..l.weight + l.outputs * l.inputs];
                let b = &params[l.bias..l.bias + l.outputs];
                (
                    Array::new(&[l.outputs, l.inputs], w),
                    Array::new(&[l.outputs], b),
                )
            })
            .collect()
    }

    /// This network's parameters within its set's flat buffer.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    pub fn outputs(&self) -> usize {
        *self.sizes.last().unwrap_or(&0)
    }

    /// Forward pass of `rows` rows of `x` (row-major); the output is
    /// `tape.output()`.
    pub fn forward(&self, params: &[f32], x: &[f32], rows: usize, tape: &mut Tape) {
        assert_eq!(params.len(), self.span.len(), "parameter span");
        assert_eq!(x.len(), rows * self.inputs(), "input size");
        tape.rows = rows;
        tape.input.clear();
        tape.input.extend_from_slice(x);
        tape.outputs.resize_with(self.layers.len(), Vec::new);
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            let (done, rest) = tape.outputs.split_at_mut(i);
            let input = if i == 0 { &tape.input } else { &done[i - 1] };
            let out = &mut rest[0];
            out.resize(rows * l.outputs, 0.0);
            // Rows start as the bias; the product adds on top (beta = 1).
            let bias = &params[l.bias..l.bias + l.outputs];
            for row in out.chunks_exact_mut(l.outputs) {
                row.copy_from_slice(bias);
            }
            let w = &params[l.weight..l.weight + l.outputs * l.inputs];
            gemm(rows, l.inputs, l.outputs, input, false, w, true, 1.0, out);
            if i < last {
                match self.activation {
                    Activation::Tanh => kernels::tanh_in_place(out),
                    Activation::Relu => kernels::relu_in_place(out),
                    Activation::Elu => kernels::elu_in_place(out),
                }
            }
        }
    }

    /// The output for `rows` rows of `x`, with a tape of its own (inference).
    pub fn infer(&self, params: &[f32], x: &[f32], rows: usize) -> Vec<f32> {
        let mut tape = Tape::default();
        self.forward(params, x, rows, &mut tape);
        tape.outputs.pop().unwrap_or_default()
    }

    /// Backward pass of the tape's forward pass for the output gradient
    /// `d_out` (rows x outputs): adds the parameter gradients into `grads`
    /// (this network's span) when given, and writes the input gradient into
    /// `d_input` (rows x inputs) when given.
    pub fn backward(
        &self,
        params: &[f32],
        tape: &mut Tape,
        d_out: &[f32],
        mut grads: Option<&mut [f32]>,
        d_input: Option<&mut [f32]>,
    ) {
        let rows = tape.rows;
        assert_eq!(d_out.len(), rows * self.outputs(), "output gradient size");
        if let Some(g) = grads.as_deref() {
            assert_eq!(g.len(), self.span.len(), "gradient span");
        }
        let mut grad = std::mem::take(&mut tape.grad);
        let mut grad_next = std::mem::take(&mut tape.grad_next);
        grad.clear();
        grad.extend_from_slice(d_out);
        for i in (0..self.layers.len()).rev() {
            let l = &self.layers[i];
            let input = if i == 0 {
                &tape.input
            } else {
                &tape.outputs[i - 1]
            };
            if let Some(g) = grads.as_deref_mut() {
                // dW += dY^T X; db += column sums of dY.
                let dw = &mut g[l.weight..l.weight + l.outputs * l.inputs];
                gemm(
                    l.outputs, rows, l.inputs, &grad, true, input, false, 1.0, dw,
                );
                let db = &mut g[l.bias..l.bias + l.outputs];
                for row in grad.chunks_exact(l.outputs) {
                    for (d, &r) in db.iter_mut().zip(row) {
                        *d += r;
                    }
                }
            }
            if i == 0 && d_input.is_none() {
                break;
            }
            // dX = dY W, then through the previous layer's activation.
            grad_next.resize(rows * l.inputs, 0.0);
            let w = &params[l.weight..l.weight + l.outputs * l.inputs];
            gemm(
                rows,
                l.outputs,
                l.inputs,
                &grad,
                false,
                w,
                false,
                0.0,
                &mut grad_next,
            );
            if i > 0 {
                let y = &tape.outputs[i - 1];
                match self.activation {
                    Activation::Tanh => kernels::tanh_backward(&mut grad_next, y),
                    Activation::Relu => kernels::relu_backward(&mut grad_next, y),
                    Activation::Elu => kernels::elu_backward(&mut grad_next, y),
                }
            }
            std::mem::swap(&mut grad, &mut grad_next);
        }
        if let Some(dx) = d_input {
            if !self.layers.is_empty() {
                dx.copy_from_slice(&grad[..rows * self.inputs()]);
            }
        }
        tape.grad = grad;
        tape.grad_next = grad_next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Splitting a product's rows onto two threads gives the bits of the
    /// whole product, for every transpose and for row counts that are not
    /// a multiple of the kernel's tile.
    #[test]
    fn a_split_product_has_the_bits_of_the_whole() {
        let pool = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
        };
        let (one, two) = (pool(1), pool(2));
        let values = |len: usize, seed: u32| -> Vec<f32> {
            (0..len)
                .map(|i| {
                    ((i as u32).wrapping_mul(2_654_435_761) ^ seed) as f32 / u32::MAX as f32 - 0.5
                })
                .collect()
        };
        for (m, k, n) in [
            (256, 61, 256),
            (257, 49, 256),
            (300, 100, 70),
            (61, 700, 256),
        ] {
            for (a_t, b_t) in [(false, false), (false, true), (true, false), (true, true)] {
                let (a, b) = (values(m * k, 7), values(k * n, 11));
                let start = values(m * n, 13);
                let run = |pool: &rayon::ThreadPool| {
                    let mut c = start.clone();
                    pool.install(|| gemm(m, k, n, &a, a_t, &b, b_t, 1.0, &mut c));
                    c
                };
                // Every shape here is above the split's threshold.
                assert!(m * k * n >= SPLIT_MIN_MACS && m >= 32);
                let (whole, halves) = (run(&one), run(&two));
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&whole),
                    bits(&halves),
                    "{m} x {k} x {n}, a_t {a_t}, b_t {b_t}"
                );
                // And the product is the product (not, say, one half twice).
                let (i, j) = (m - 1, n / 2);
                let at = |r: usize, p: usize| if a_t { a[p * m + r] } else { a[r * k + p] };
                let bt = |p: usize, q: usize| if b_t { b[q * k + p] } else { b[p * n + q] };
                let exact: f64 = (0..k)
                    .map(|p| at(i, p) as f64 * bt(p, j) as f64)
                    .sum::<f64>()
                    + start[i * n + j] as f64;
                assert!(
                    (halves[i * n + j] as f64 - exact).abs() < 1e-3,
                    "element ({i}, {j})"
                );
            }
        }
    }
}
