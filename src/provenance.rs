//! What made an output: gaitlab's version and commit (and whether the
//! tree was dirty when the binary was built), the binary's checksum, the
//! host's CPU and the thread count. `gaitlab --version` prints the first
//! two; every job's `final.json` and the experiment's `experiment.yaml`
//! record all of it.

use serde::{Deserialize, Serialize};

/// The version and commit, as `gaitlab --version` prints them.
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("GAITLAB_COMMIT"),
    ", dirty: ",
    env!("GAITLAB_DIRTY"),
    ")"
);

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub version: String,
    pub commit: String,
    /// Whether tracked files differed from the commit when the binary was
    /// built ("true", "false", or "unknown" outside a git checkout).
    pub dirty: String,
    /// FNV-1a 64 of the running executable.
    pub binary_fnv1a64: String,
    /// /proc/cpuinfo's model name, and the logical CPUs.
    pub cpu: String,
    /// Threads the job ran on.
    pub threads: usize,
}

impl Provenance {
    /// This process's, for a job on `threads` threads.
    pub fn current(threads: usize) -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").into(),
            commit: env!("GAITLAB_COMMIT").into(),
            dirty: env!("GAITLAB_DIRTY").into(),
            binary_fnv1a64: binary_digest().clone(),
            cpu: cpu(),
            threads,
        }
    }

    /// One line for a file's header.
    pub fn line(&self) -> String {
        format!(
            "gaitlab {} (commit {}, dirty: {}), binary fnv1a64 {}, {}, {} threads",
            self.version, self.commit, self.dirty, self.binary_fnv1a64, self.cpu, self.threads
        )
    }
}

fn binary_digest() -> &'static String {
    static DIGEST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    DIGEST.get_or_init(|| {
        let Ok(bytes) = std::env::current_exe().and_then(std::fs::read) else {
            return "unknown".into();
        };
        let mut h = crate::rl::checkpoint::Fnv1a64::default();
        h.update(&bytes);
        h.hex()
    })
}

fn cpu() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name")
                .and_then(|r| r.split(':').nth(1))
        })
        .map_or("unknown CPU".to_string(), |m| m.trim().to_string());
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{model} x {cpus}")
}
