//! Running mean and variance (parallel Welford), for observations and for
//! reward scaling, in f64.

use serde::{Deserialize, Serialize};

/// The variance floor inside the normaliser's square root (gym's
/// NormalizeObservation: 1e-8).
pub const VAR_EPS: f64 = 1e-8;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningStats {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    pub count: f64,
}

impl RunningStats {
    pub fn new(dim: usize) -> Self {
        // gym's RunningMeanStd starts with a tiny count.
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
        }
    }

    /// Adds a batch of rows (row-major, `dim` wide).
    pub fn update(&mut self, rows: &[f32]) {
        let dim = self.mean.len();
        let n = rows.len() / dim;
        if n == 0 {
            return;
        }
        for j in 0..dim {
            let batch_mean = (0..n).map(|i| rows[i * dim + j] as f64).sum::<f64>() / n as f64;
            let batch_var = (0..n)
                .map(|i| (rows[i * dim + j] as f64 - batch_mean).powi(2))
                .sum::<f64>()
                / n as f64;
            let delta = batch_mean - self.mean[j];
            let total = self.count + n as f64;
            let m_a = self.var[j] * self.count;
            let m_b = batch_var * n as f64;
            self.mean[j] += delta * n as f64 / total;
            self.var[j] = (m_a + m_b + delta * delta * self.count * n as f64 / total) / total;
        }
        self.count += n as f64;
    }

    /// (x - mean) / sqrt(var + 1e-8), clipped to +-clip, in place.
    pub fn normalize(&self, rows: &mut [f32], clip: f64) {
        let dim = self.mean.len();
        for (k, x) in rows.iter_mut().enumerate() {
            let j = k % dim;
            let z = (*x as f64 - self.mean[j]) / (self.var[j] + VAR_EPS).sqrt();
            *x = z.clamp(-clip, clip) as f32;
        }
    }
}
