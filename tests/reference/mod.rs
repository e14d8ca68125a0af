//! candle's autograd, the reference the learners' hand-written backward
//! passes are checked against (tests/rl_grad.rs): the same MLP (the same
//! orthogonal initialisation, `gaitlab::rl::nn`), PPO's clipped surrogate
//! (eq. 17) and Gaussian log-density, and SAC's squashed log-probability,
//! all from candle ops. candle is a test dependency only; gaitlab itself
//! reads and writes safetensors with the `safetensors` crate.

#![allow(dead_code)]

use std::collections::BTreeMap;

use candle_core::{DType, Device, Result, Tensor, Var, D};
use gaitlab::rl::nn::{orthogonal, Activation};
use rand_chacha::ChaCha8Rng;

/// `activation` of `x`, in candle ops.
pub fn apply(activation: Activation, x: &Tensor) -> Result<Tensor> {
    match activation {
        Activation::Tanh => x.tanh(),
        Activation::Relu => x.relu(),
        Activation::Elu => x.elu(1.0),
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
                h = apply(self.activation, &h)?;
            }
        }
        Ok(h)
    }
}

/// The clipped surrogate objective (eq. 17), as a loss to minimise:
/// mean(max(-A r, -A clip(r, 1 - c, 1 + c))), r = exp(logp_new - logp_old).
pub fn clipped_surrogate_loss(
    logp_new: &Tensor,
    logp_old: &Tensor,
    adv: &Tensor,
    clip: f64,
) -> Result<Tensor> {
    let ratio = (logp_new - logp_old)?.exp()?;
    let unclipped = (adv.neg()? * &ratio)?;
    let clipped = (adv.neg()? * ratio.clamp(1.0 - clip, 1.0 + clip)?)?;
    unclipped.maximum(&clipped)?.mean_all()
}

/// Log-density of a diagonal Gaussian, per dimension.
pub fn gaussian_log_prob_per_dim(x: &Tensor, mean: &Tensor, log_std: &Tensor) -> Result<Tensor> {
    let std = log_std.exp()?;
    let z = x.broadcast_sub(mean)?.broadcast_div(&std)?;
    (z.sqr()? * -0.5)?.broadcast_sub(log_std)? - 0.5 * (std::f64::consts::TAU).ln()
}

/// Log-density of a diagonal Gaussian, summed over the last dimension.
pub fn gaussian_log_prob(x: &Tensor, mean: &Tensor, log_std: &Tensor) -> Result<Tensor> {
    gaussian_log_prob_per_dim(x, mean, log_std)?.sum(D::Minus1)
}

/// log(1 - tanh(u)^2), computed stably as 2 (ln 2 - u - softplus(-2u)).
pub fn log_one_minus_tanh_sq(u: &Tensor) -> Result<Tensor> {
    let x = (u * -2.0)?;
    let softplus = (x.relu()? + ((x.abs()?.neg()?.exp()? + 1.0)?.log()?))?;
    ((u.neg()? - softplus)? + 2f64.ln())? * 2.0
}

/// Log-probability of the squashed action tanh(u) when u ~ N(mean, std):
/// sum over dimensions of log N(u) - log(1 - tanh(u)^2).
pub fn squashed_log_prob(u: &Tensor, mean: &Tensor, log_std: &Tensor) -> Result<Tensor> {
    let gauss = gaussian_log_prob_per_dim(u, mean, log_std)?;
    (gauss - log_one_minus_tanh_sq(u)?)?.sum(D::Minus1)
}
