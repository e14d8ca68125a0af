//! Checks of the ES settings and of the memory an experiment needs, run
//! before any work starts; each error names the key and the accepted range
//! (each learner checks its own section: `rl::learner::Hyperparameters`).

use super::error::{ExperimentError, Result};
use crate::check::{at_least, within, ConfigError};
use crate::ftg::es::EsConfig;

/// At most this many environments per job: each world holds about 14 MB.
pub const MAX_ENVS: usize = 256;

pub fn es(c: &EsConfig) -> Result<(), ConfigError> {
    at_least("es.population", c.population, 1)?;
    at_least("es.episode_steps", c.episode_steps, 1)?;
    at_least("es.threads", c.threads, 1)?;
    at_least("es.starts", c.starts, 1)?;
    if c.starts > 64 {
        return Err(ConfigError::new(
            "es.starts",
            format!("es.starts must be <= 64, got {}", c.starts),
        ));
    }
    within("es.sigma", c.sigma, 0.0, 10.0)?;
    within("es.sigma_decay", c.sigma_decay, 0.0, 1.0)?;
    within("es.sigma_min", c.sigma_min, 0.0, 10.0)?;
    within("es.margin", c.margin, 0.0, 10.0)?;
    within("es.pibb_h", c.pibb_h, 0.0, 1e3)
}

/// What one environment (a Bullet world with the A1) holds, measured.
pub const ENV_BYTES: u64 = 14 << 20;

/// Memory one job needs at its peak, roughly: its worlds, and what its
/// learner holds (`Registration::memory_bytes`: networks with their Adam
/// moments, a rollout or a full replay buffer).
pub fn job_bytes(cfg: &super::ExperimentConfig, algorithm: super::Algorithm) -> u64 {
    let learner = algorithm.learner();
    cfg.num_envs as u64 * ENV_BYTES
        + (learner.memory_bytes)(
            cfg.learner_section(learner.kind),
            cfg.learner_shape(algorithm, 0),
        )
}

/// Refuses settings whose jobs, `workers` at a time, need more memory than
/// `available` bytes (the machine's MemAvailable), naming what to lower.
pub fn fits_memory(
    cfg: &super::ExperimentConfig,
    jobs: &[super::Job],
    workers: usize,
    available: u64,
) -> Result<()> {
    let mut per_job: Vec<u64> = jobs.iter().map(|j| job_bytes(cfg, j.algorithm)).collect();
    per_job.sort_unstable_by(|a, b| b.cmp(a));
    let needed: u64 = per_job.iter().take(workers.max(1)).sum();
    if needed > available {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        // The learners' own keys that set their memory (sac.buffer_size).
        let mut keys: Vec<&str> = jobs
            .iter()
            .map(|j| j.algorithm.learner().memory_key)
            .filter(|k| !k.is_empty())
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let mut lower = vec!["parallel_jobs", "num_envs"];
        lower.extend(&keys);
        return Err(ExperimentError::Invalid(format!(
            "{} job(s) at once need about {:.1} GiB ({} environments per job at ~14 MB, and each \
             learner's networks and buffers{}), but {:.1} GiB is available; lower {}",
            workers.max(1).min(jobs.len()),
            gib(needed),
            cfg.num_envs,
            keys.iter()
                .map(|k| format!(", {k} {}", setting(cfg, k)))
                .collect::<String>(),
            gib(available),
            lower.join(", ")
        )));
    }
    Ok(())
}

/// A learner section's value at a dotted key (`sac.buffer_size`), as written.
fn setting(cfg: &super::ExperimentConfig, key: &str) -> String {
    let Some((kind, field)) = key.split_once('.') else {
        return String::new();
    };
    cfg.learner_section(kind)
        .get(field)
        .and_then(|v| serde_yaml_ng::to_string(v).ok())
        .map(|t| t.trim().to_string())
        .unwrap_or_default()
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
        let sac = job_bytes(&cfg, super::super::Algorithm::named("sac").unwrap());
        // 2 worlds and a 1e6-row buffer of 112 floats: 28 MB + 448 MB + nets.
        assert!(sac > 476_000_000 && sac < 490_000_000, "{sac}");
        assert!(fits_memory(&cfg, &jobs, 2, 4 << 30).is_ok());
        let ExperimentError::Invalid(err) = fits_memory(&cfg, &jobs, 2, 512 << 20).unwrap_err()
        else {
            panic!("a refused setting");
        };
        assert!(
            err.contains("sac.buffer_size") && err.contains("parallel_jobs"),
            "{err}"
        );
        // One at a time fits where two do not.
        assert!(fits_memory(&cfg, &jobs, 1, 600 << 20).is_ok());
    }

    #[test]
    fn the_defaults_pass_and_bad_values_name_their_key() {
        use crate::rl::learner::Hyperparameters;
        use crate::rl::{PpoConfig, SacConfig};
        let ppo = |c: &PpoConfig| c.check();
        let sac = |c: &SacConfig| c.check();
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
