//! The networks' initialisation (CleanRL's orthogonal scheme from a seeded
//! RNG; candle's own random init is not seedable), and the same MLP on
//! candle's autograd: the reference the learners' hand-written backward
//! passes (`mlp`) are checked against in tests/rl_grad.rs.

use std::collections::BTreeMap;

use candle_core::{DType, Device, Result, Tensor, Var};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Hidden-layer activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    Tanh,
    Relu,
    Elu,
}

impl Activation {
    pub fn apply(&self, x: &Tensor) -> Result<Tensor> {
        match self {
            Activation::Tanh => x.tanh(),
            Activation::Relu => x.relu(),
            Activation::Elu => x.elu(1.0),
        }
    }
}

/// Named candle variables (the autograd reference's parameters).
#[derive(Default)]
pub struct Params {
    pub vars: BTreeMap<String, Var>,
}

impl Params {
    pub fn add(&mut self, name: &str, tensor: Tensor) -> Result<Var> {
        let var = Var::from_tensor(&tensor)?;
        self.vars.insert(name.to_string(), var.clone());
        Ok(var)
    }
}

/// A Gaussian matrix's QR factor: an orthogonal init (Saxe et al.), scaled.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let (n, m) = if rows >= cols {
        (rows, cols)
    } else {
        (cols, rows)
    };
    let normal = rand_distr_normal(rng, n * m);
    let a = nalgebra::DMatrix::from_vec(n, m, normal);
    let qr = a.qr();
    let mut q = qr.q();
    let r = qr.r();
    for j in 0..m {
        if r[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let mut out = vec![0.0f32; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            let v = if rows >= cols { q[(i, j)] } else { q[(j, i)] };
            out[i * cols + j] = (gain * v) as f32;
        }
    }
    out
}

/// Standard normal samples (Box-Muller) from a seeded RNG.
pub fn rand_distr_normal(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let u1: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
            let u2: f64 = rng.gen();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        })
        .collect()
}

/// A fully connected layer y = x W^T + b.
pub struct Linear {
    pub weight: Var,
    pub bias: Var,
}

impl Linear {
    pub fn new(
        params: &mut Params,
        name: &str,
        inputs: usize,
        outputs: usize,
        gain: f64,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let w = Tensor::from_vec(
            orthogonal(outputs, inputs, gain, rng),
            (outputs, inputs),
            &Device::Cpu,
        )?;
        let b = Tensor::zeros(outputs, DType::F32, &Device::Cpu)?;
        Ok(Self {
            weight: params.add(&format!("{name}.weight"), w)?,
            bias: params.add(&format!("{name}.bias"), b)?,
        })
    }

    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        x.matmul(&self.weight.as_tensor().t()?)?
            .broadcast_add(self.bias.as_tensor())
    }
}

/// An MLP: hidden layers with an activation, a linear output.
pub struct Mlp {
    pub layers: Vec<Linear>,
    pub activation: Activation,
}

impl Mlp {
    /// `sizes` = [inputs, hidden..., outputs]; hidden gain sqrt(2), output
    /// gain `out_gain` (CleanRL: 0.01 for a policy mean, 1 for a value).
    pub fn new(
        params: &mut Params,
        name: &str,
        sizes: &[usize],
        activation: Activation,
        out_gain: f64,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let gain = if i + 1 == n { out_gain } else { 2f64.sqrt() };
                Linear::new(
                    params,
                    &format!("{name}.{i}"),
                    sizes[i],
                    sizes[i + 1],
                    gain,
                    rng,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { layers, activation })
    }

    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        let mut h = x.clone();
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(&h)?;
            if i + 1 < self.layers.len() {
                h = self.activation.apply(&h)?;
            }
        }
        Ok(h)
    }
}
