//! The tanh-squashed Gaussian policy: a sample per row of the actor's
//! output and its log-probability with the tanh correction.

/// 2 (ln 2 - u - softplus(-2u)) = log(1 - tanh(u)^2), stable for large |u|.
pub(super) fn log_one_minus_tanh_sq_f64(u: f64) -> f64 {
    let x = -2.0 * u;
    let softplus = x.max(0.0) + (-x.abs()).exp().ln_1p();
    2.0 * (2f64.ln() - u - softplus)
}

/// A squashed Gaussian sample for each row of the actor's output
/// (mean | log-std, log-std clamped): the pre-squash u, the action tanh(u),
/// log pi(a|s) with the tanh correction, and what the backward pass needs.
pub(super) struct Squashed {
    pub(super) actions: Vec<f32>,
    pub(super) logp: Vec<f64>,
    pub(super) u_tanh: Vec<f64>,
    pub(super) noise: Vec<f64>,
    pub(super) std: Vec<f64>,
    /// The log-std was inside its clamp (a gradient passes).
    pub(super) inside: Vec<bool>,
}

pub(super) fn squash(out: &[f32], ad: usize, min: f64, max: f64, noise: Vec<f64>) -> Squashed {
    let rows = out.len() / (2 * ad);
    let half_log_tau = 0.5 * std::f64::consts::TAU.ln();
    let mut s = Squashed {
        actions: Vec::with_capacity(rows * ad),
        logp: Vec::with_capacity(rows),
        u_tanh: Vec::with_capacity(rows * ad),
        std: Vec::with_capacity(rows * ad),
        inside: Vec::with_capacity(rows * ad),
        noise,
    };
    for i in 0..rows {
        let mut logp = 0.0;
        for j in 0..ad {
            let mean = out[i * 2 * ad + j] as f64;
            let raw = out[i * 2 * ad + ad + j] as f64;
            let log_std = raw.clamp(min, max);
            let std = log_std.exp();
            let eps = s.noise[i * ad + j];
            let u = mean + std * eps;
            logp += -0.5 * eps * eps - log_std - half_log_tau - log_one_minus_tanh_sq_f64(u);
            let t = u.tanh();
            s.actions.push(t as f32);
            s.u_tanh.push(t);
            s.std.push(std);
            s.inside.push((min..=max).contains(&raw));
        }
        s.logp.push(logp);
    }
    s
}
