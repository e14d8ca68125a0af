//! Adam over a flat parameter buffer with explicit, checkpointable moments,
//! and global gradient-norm clipping (PyTorch's `clip_grad_norm_`).

use std::path::Path;

use super::kernels::{self, AdamConstants};
use super::mlp::ParamSet;
use super::tensors::Tensors;
use super::R;

#[derive(Debug, Clone)]
pub struct Adam {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub step: u64,
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    /// Adam over `params` (PyTorch defaults: betas 0.9, 0.999; eps 1e-8;
    /// CleanRL's PPO uses eps 1e-5).
    pub fn new(params: &ParamSet, lr: f64, eps: f64) -> Self {
        Self::of_len(params.len(), lr, eps)
    }

    /// Adam over `len` parameters from zero moments (a part of a
    /// `ParamSet`, stepped on its span of the buffer).
    pub fn of_len(len: usize, lr: f64, eps: f64) -> Self {
        Self {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps,
            step: 0,
            m: vec![0.0; len],
            v: vec![0.0; len],
        }
    }

    /// One Adam step on `params` with gradients `grads` (same layout);
    /// gradients scaled so that their global norm is at most
    /// `max_grad_norm` (if given). Returns the norm before clipping; a
    /// non-finite norm leaves parameters and moments as they were (the
    /// caller reports the divergence).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32], max_grad_norm: Option<f64>) -> f64 {
        assert_eq!(params.len(), self.m.len(), "optimiser size");
        assert_eq!(grads.len(), self.m.len(), "gradient size");
        let norm = kernels::sum_squares(grads).sqrt();
        if !norm.is_finite() {
            return norm;
        }
        let scale = match max_grad_norm {
            Some(max) if norm > max => max / (norm + 1e-6),
            _ => 1.0,
        };
        self.step += 1;
        let t = self.step as i32;
        let k = AdamConstants {
            lr: self.lr as f32,
            beta1: self.beta1 as f32,
            beta2: self.beta2 as f32,
            eps: self.eps as f32,
            bias_correction1: (1.0 - self.beta1.powi(t)) as f32,
            bias_correction2: (1.0 - self.beta2.powi(t)) as f32,
            grad_scale: scale as f32,
        };
        kernels::adam_update(params, grads, &mut self.m, &mut self.v, k);
        norm
    }

    /// Moments as named tensors (`{prefix}.{name}.m|v`), for the checkpoint.
    pub fn state_tensors(&self, params: &ParamSet, prefix: &str) -> Tensors {
        let mut out = params.tensors(&self.m, &format!("{prefix}."), ".m");
        out.extend(params.tensors(&self.v, &format!("{prefix}."), ".v"));
        out
    }

    /// Restores moments saved by `state_tensors`; a missing or misshapen
    /// tensor is an error naming it.
    pub fn load_state(
        &mut self,
        params: &ParamSet,
        prefix: &str,
        tensors: &Tensors,
        step: u64,
        dir: &Path,
    ) -> R<()> {
        params.restore(&mut self.m, tensors, &format!("{prefix}."), ".m", dir)?;
        params.restore(&mut self.v, tensors, &format!("{prefix}."), ".v", dir)?;
        self.step = step;
        Ok(())
    }
}
