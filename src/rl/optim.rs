//! Adam with explicit, checkpointable state, and global gradient-norm
//! clipping. (candle_nn's AdamW keeps its moments private, which would make
//! exact resume impossible.)

use std::collections::{BTreeMap, HashMap};

use candle_core::{backprop::GradStore, Result, Tensor, Var};

use super::nn::Params;

pub struct Adam {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub step: u64,
    names: Vec<String>,
    vars: Vec<Var>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
}

impl Adam {
    /// Adam over `params` (PyTorch defaults: betas 0.9, 0.999; eps 1e-8;
    /// CleanRL's PPO uses eps 1e-5).
    pub fn new(params: &Params, lr: f64, eps: f64) -> Result<Self> {
        let names: Vec<String> = params.vars.keys().cloned().collect();
        let vars: Vec<Var> = params.vars.values().cloned().collect();
        let m = vars
            .iter()
            .map(|v| v.as_tensor().zeros_like())
            .collect::<Result<Vec<_>>>()?;
        let v = vars
            .iter()
            .map(|v| v.as_tensor().zeros_like())
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps,
            step: 0,
            names,
            vars,
            m,
            v,
        })
    }

    /// The global L2 norm of the gradients of this optimiser's variables.
    pub fn grad_norm(&self, grads: &GradStore) -> Result<f64> {
        let mut sq = 0.0f64;
        for var in &self.vars {
            if let Some(g) = grads.get(var.as_tensor()) {
                sq += g.sqr()?.sum_all()?.to_scalar::<f32>()? as f64;
            }
        }
        Ok(sq.sqrt())
    }

    /// One Adam step; gradients scaled so that their global norm is at most
    /// `max_grad_norm` (if given). Returns the norm before clipping.
    pub fn step(&mut self, grads: &GradStore, max_grad_norm: Option<f64>) -> Result<f64> {
        let norm = self.grad_norm(grads)?;
        let scale = match max_grad_norm {
            Some(max) if norm > max => max / (norm + 1e-6),
            _ => 1.0,
        };
        self.step += 1;
        let t = self.step as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        for i in 0..self.vars.len() {
            let Some(g) = grads.get(self.vars[i].as_tensor()) else {
                continue;
            };
            let g = (g * scale)?;
            self.m[i] = ((&self.m[i] * self.beta1)? + (&g * (1.0 - self.beta1))?)?;
            self.v[i] = ((&self.v[i] * self.beta2)? + (g.sqr()? * (1.0 - self.beta2))?)?;
            let m_hat = (&self.m[i] / bc1)?;
            let v_hat = (&self.v[i] / bc2)?;
            let update = (m_hat / (v_hat.sqrt()? + self.eps)?)?;
            let new = (self.vars[i].as_tensor() - (update * self.lr)?)?;
            self.vars[i].set(&new)?;
        }
        Ok(norm)
    }

    /// Moments as named tensors, for the checkpoint.
    pub fn state_tensors(&self, prefix: &str) -> BTreeMap<String, Tensor> {
        let mut out = BTreeMap::new();
        for (i, name) in self.names.iter().enumerate() {
            out.insert(format!("{prefix}.{name}.m"), self.m[i].clone());
            out.insert(format!("{prefix}.{name}.v"), self.v[i].clone());
        }
        out
    }

    /// Restores moments saved by `state_tensors`; a missing or misshapen
    /// tensor is an error naming it.
    pub fn load_state(
        &mut self,
        prefix: &str,
        tensors: &HashMap<String, Tensor>,
        step: u64,
    ) -> std::result::Result<(), String> {
        for (i, name) in self.names.iter().enumerate() {
            for (slot, which) in [(&mut self.m[i], "m"), (&mut self.v[i], "v")] {
                let key = format!("{prefix}.{name}.{which}");
                let t = tensors
                    .get(&key)
                    .ok_or_else(|| format!("checkpoint lacks optimiser tensor '{key}'"))?;
                if t.dims() != slot.dims() {
                    return Err(format!(
                        "optimiser tensor '{key}' has shape {:?}, the config needs {:?}",
                        t.dims(),
                        slot.dims()
                    ));
                }
                *slot = t.clone();
            }
        }
        self.step = step;
        Ok(())
    }
}
