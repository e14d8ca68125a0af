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
    at_least("es.starts", c.starts, 1)?;
    if c.starts > 64 {
        return Err(format!("es.starts must be <= 64, got {}", c.starts));
    }
    within("es.sigma", c.sigma, 0.0, 10.0)?;
    within("es.sigma_decay", c.sigma_decay, 0.0, 1.0)?;
    within("es.sigma_min", c.sigma_min, 0.0, 10.0)?;
    within("es.pibb_h", c.pibb_h, 0.0, 1e3)
}

/// What one environment (a Bullet world with the A1) holds, measured.
pub const ENV_BYTES: u64 = 14 << 20;

/// Memory one job needs at its peak, roughly: its worlds, a full replay
/// buffer for the SAC arms (saved and loaded in place, docs/bench/memory.md)
/// and its networks with their Adam moments.
pub fn job_bytes(cfg: &super::ExperimentConfig, algorithm: super::Algorithm) -> u64 {
    let (od, ad) = (crate::env::OBS_DIM as u64, 12u64);
    let envs = cfg.num_envs as u64 * ENV_BYTES;
    let mlp = |hidden: &[usize], inputs: u64, outputs: u64| {
        let mut sizes = vec![inputs];
        sizes.extend(hidden.iter().map(|&h| h as u64));
        sizes.push(outputs);
        sizes.windows(2).map(|w| (w[0] + 1) * w[1]).sum::<u64>()
    };
    // Weights, gradients and two Adam moments, f32.
    let params = |n: u64| 16 * n;
    if algorithm.is_sac() {
        let row = 2 * od + ad + 2;
        let buffer = 4 * row * cfg.sac.buffer_size as u64;
        let actor = mlp(&cfg.sac.hidden, od, 2 * ad);
        let critics = 2 * mlp(&cfg.sac.hidden, od + ad, 1);
        envs + buffer + params(actor + 2 * critics)
    } else {
        let nets = mlp(&cfg.ppo.hidden, od, ad) + mlp(&cfg.ppo.hidden, od, 1);
        let rollout = 4 * (od + ad + 4) * (cfg.ppo.num_steps * cfg.num_envs) as u64;
        envs + rollout + params(nets)
    }
}

/// Refuses settings whose jobs, `workers` at a time, need more memory than
/// `available` bytes (the machine's MemAvailable), naming what to lower.
pub fn fits_memory(
    cfg: &super::ExperimentConfig,
    jobs: &[super::Job],
    workers: usize,
    available: u64,
) -> Result<(), String> {
    let mut per_job: Vec<u64> = jobs.iter().map(|j| job_bytes(cfg, j.algorithm)).collect();
    per_job.sort_unstable_by(|a, b| b.cmp(a));
    let needed: u64 = per_job.iter().take(workers.max(1)).sum();
    if needed > available {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        return Err(format!(
            "{} job(s) at once need about {:.1} GiB ({} environments per job at ~14 MB, \
             sac.buffer_size {} rows at {} bytes for the SAC arms), but {:.1} GiB is available; \
             lower parallel_jobs, num_envs or sac.buffer_size",
            workers.max(1).min(jobs.len()),
            gib(needed),
            cfg.num_envs,
            cfg.sac.buffer_size,
            4 * (2 * crate::env::OBS_DIM + 12 + 2),
            gib(available)
        ));
    }
    Ok(())
}

/// This machine's available memory (/proc/meminfo MemAvailable), if known.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_is_checked_against_what_the_machine_has() {
        let cfg: super::super::ExperimentConfig = serde_yaml_ng::from_str(
            "name: m\nalgorithms: [sac, ppo]\nseeds: [1, 2]\ntotal_steps: 1000\neval_every: 500\ncheckpoint_every: 500\nnum_envs: 2\nsac: {buffer_size: 1000000}\n",
        )
        .unwrap();
        let jobs = cfg.jobs();
        let sac = job_bytes(&cfg, super::super::Algorithm::Sac);
        // 2 worlds and a 1e6-row buffer of 112 floats: 28 MB + 448 MB + nets.
        assert!(sac > 476_000_000 && sac < 490_000_000, "{sac}");
        assert!(fits_memory(&cfg, &jobs, 2, 4 << 30).is_ok());
        let err = fits_memory(&cfg, &jobs, 2, 512 << 20).unwrap_err();
        assert!(
            err.contains("sac.buffer_size") && err.contains("parallel_jobs"),
            "{err}"
        );
        // One at a time fits where two do not.
        assert!(fits_memory(&cfg, &jobs, 1, 600 << 20).is_ok());
    }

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
