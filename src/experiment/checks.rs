//! Checks of the learner and ES settings of an experiment file, run before
//! any work starts; each error names the key and the accepted range.

use crate::ftg::es::EsConfig;
use crate::rl::{PpoConfig, SacConfig};

/// At most this many environments per job: each world holds about 14 MB.
pub const MAX_ENVS: usize = 256;
/// At most this many gradient updates per environment step.
pub const MAX_UPDATES_PER_STEP: f64 = 64.0;

fn at_least(key: &str, v: usize, min: usize) -> Result<(), String> {
    if v < min {
        return Err(format!("{key} must be >= {min}, got {v}"));
    }
    Ok(())
}

/// A finite value in [lo, hi] (inclusive).
fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(format!(
            "{key} must be a finite number in [{lo}, {hi}], got {v}"
        ));
    }
    Ok(())
}

/// A positive value; infinity allowed where it means "no limit".
fn positive_or_inf(key: &str, v: f64) -> Result<(), String> {
    if v.is_nan() || v <= 0.0 {
        return Err(format!("{key} must be > 0 (.inf for no limit), got {v}"));
    }
    Ok(())
}

fn hidden(key: &str, sizes: &[usize]) -> Result<(), String> {
    if sizes.is_empty() || sizes.iter().any(|&n| n == 0 || n > 4096) {
        return Err(format!(
            "{key} must list 1 or more layer sizes in 1..=4096, got {sizes:?}"
        ));
    }
    Ok(())
}

pub fn ppo(c: &PpoConfig) -> Result<(), String> {
    hidden("ppo.hidden", &c.hidden)?;
    at_least("ppo.num_steps", c.num_steps, 1)?;
    at_least("ppo.minibatch_size", c.minibatch_size, 1)?;
    at_least("ppo.update_epochs", c.update_epochs, 1)?;
    within("ppo.learning_rate", c.learning_rate, f64::MIN_POSITIVE, 1.0)?;
    within("ppo.gamma", c.gamma, 0.0, 1.0)?;
    within("ppo.gae_lambda", c.gae_lambda, 0.0, 1.0)?;
    within("ppo.clip_coef", c.clip_coef, f64::MIN_POSITIVE, 10.0)?;
    within("ppo.ent_coef", c.ent_coef, -1e3, 1e3)?;
    within("ppo.vf_coef", c.vf_coef, 0.0, 1e3)?;
    positive_or_inf("ppo.max_grad_norm", c.max_grad_norm)?;
    positive_or_inf("ppo.obs_clip", c.obs_clip)?;
    within("ppo.init_log_std", c.init_log_std, -20.0, 5.0)?;
    within("ppo.adam_eps", c.adam_eps, f64::MIN_POSITIVE, 1.0)
}

pub fn sac(c: &SacConfig) -> Result<(), String> {
    hidden("sac.hidden", &c.hidden)?;
    within("sac.learning_rate", c.learning_rate, f64::MIN_POSITIVE, 1.0)?;
    within("sac.gamma", c.gamma, 0.0, 1.0)?;
    within("sac.tau", c.tau, f64::MIN_POSITIVE, 1.0)?;
    within("sac.alpha", c.alpha, 0.0, 1e3)?;
    at_least("sac.batch_size", c.batch_size, 1)?;
    at_least("sac.buffer_size", c.buffer_size, c.batch_size.max(1))?;
    within(
        "sac.updates_per_step",
        c.updates_per_step,
        0.0,
        MAX_UPDATES_PER_STEP,
    )?;
    within("sac.log_std_min", c.log_std_min, -100.0, 100.0)?;
    within("sac.log_std_max", c.log_std_max, c.log_std_min, 100.0)
}

pub fn es(c: &EsConfig) -> Result<(), String> {
    at_least("es.population", c.population, 1)?;
    at_least("es.episode_steps", c.episode_steps, 1)?;
    at_least("es.threads", c.threads, 1)?;
    within("es.sigma", c.sigma, 0.0, 10.0)?;
    within("es.sigma_decay", c.sigma_decay, 0.0, 1.0)?;
    within("es.sigma_min", c.sigma_min, 0.0, 10.0)?;
    within("es.pibb_h", c.pibb_h, 0.0, 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_bad_values_name_their_key() {
        assert!(ppo(&PpoConfig::default()).is_ok());
        assert!(sac(&SacConfig::default()).is_ok());
        assert!(es(&EsConfig::default()).is_ok());
        let bad = PpoConfig {
            num_steps: 0,
            ..PpoConfig::default()
        };
        assert!(ppo(&bad).unwrap_err().contains("ppo.num_steps"));
        let no_limit = PpoConfig {
            max_grad_norm: f64::INFINITY,
            ..PpoConfig::default()
        };
        assert!(ppo(&no_limit).is_ok(), "inf means no clip");
        let nan = PpoConfig {
            gamma: f64::NAN,
            ..PpoConfig::default()
        };
        assert!(ppo(&nan).unwrap_err().contains("ppo.gamma"));
        let tiny_buffer = SacConfig {
            buffer_size: 0,
            ..SacConfig::default()
        };
        assert!(sac(&tiny_buffer).unwrap_err().contains("sac.buffer_size"));
        let hang = SacConfig {
            updates_per_step: 1e30,
            ..SacConfig::default()
        };
        assert!(sac(&hang).unwrap_err().contains("sac.updates_per_step"));
        let no_samples = EsConfig {
            episode_steps: 0,
            ..EsConfig::default()
        };
        assert!(es(&no_samples).unwrap_err().contains("es.episode_steps"));
    }
}
