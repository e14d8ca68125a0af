//! SAC on pendulum swing-up, the squashed log-probability, the soft target
//! update, the replay buffer's size, and exact checkpoint/resume.

mod reference;

use candle_core::{Device, Tensor};
use gaitlab::rl::storage::ReplayBuffer;
use gaitlab::rl::tasks::Pendulum;
use gaitlab::rl::{Sac, SacConfig};
use reference::squashed_log_prob;

#[test]
fn squashed_log_prob_matches_a_numerical_density() {
    // a = tanh(u), u ~ N(mean, std): the density of a, by integrating the
    // Gaussian over the u-interval that maps to [a - h, a + h].
    let (mean, log_std) = (0.3f64, -0.4f64);
    let std = log_std.exp();
    let gauss = |u: f64| {
        (-(u - mean).powi(2) / (2.0 * std * std)).exp() / (std * std::f64::consts::TAU.sqrt())
    };
    for a in [-0.9f64, -0.3, 0.0, 0.5, 0.95] {
        let h = 1e-4f64;
        let (lo, hi) = ((a - h).atanh(), (a + h).atanh());
        let steps = 200;
        let w = (hi - lo) / steps as f64;
        let integral: f64 = (0..steps)
            .map(|k| gauss(lo + (k as f64 + 0.5) * w) * w)
            .sum();
        let numeric = (integral / (2.0 * h)).ln();
        let u = Tensor::new(&[[a.atanh() as f32]], &Device::Cpu).unwrap();
        let m = Tensor::new(&[[mean as f32]], &Device::Cpu).unwrap();
        let ls = Tensor::new(&[[log_std as f32]], &Device::Cpu).unwrap();
        let analytic = squashed_log_prob(&u, &m, &ls)
            .unwrap()
            .to_vec1::<f32>()
            .unwrap()[0] as f64;
        assert!(
            (analytic - numeric).abs() < 1e-3,
            "a = {a}: analytic {analytic}, numeric {numeric}"
        );
    }
}

#[test]
fn a_million_gait_transitions_fit_in_a_gib() {
    let b = ReplayBuffer::new(49, 12, 1_000_000);
    assert!(b.full_bytes() < 1 << 30, "{} bytes", b.full_bytes());
}

fn small_config() -> SacConfig {
    SacConfig {
        hidden: vec![64, 64],
        learning_starts: 1_000,
        batch_size: 128,

        ..SacConfig::default()
    }
}

#[test]
fn sac_swings_the_pendulum_up() {
    // A random policy scores about -1200 per 200-step episode; a swing-up
    // that holds the pendulum upright scores above -400.
    let mut env = Pendulum::new(1);
    let mut sac = Sac::new(small_config(), 3, 1, 1, 2).unwrap();
    sac.begin(&mut env, 2).unwrap();
    let mut episodes = vec![];
    while sac.progress.global_step < 12_000 {
        episodes.extend(sac.step(&mut env).unwrap().episodes);
    }
    let last: Vec<f64> = episodes.iter().rev().take(10).map(|e| e.0).collect();
    let mean = last.iter().sum::<f64>() / last.len() as f64;
    eprintln!(
        "pendulum SAC: first {:.0}, last ten {:?}",
        episodes[0].0, last
    );
    assert!(
        mean > -400.0,
        "SAC mean return of the last ten episodes {mean}"
    );
}

#[test]
fn soft_target_update_moves_by_tau() {
    let cfg = SacConfig {
        hidden: vec![8],
        learning_starts: 0,
        batch_size: 4,
        tau: 0.1,
        ..SacConfig::default()
    };
    let mut env = Pendulum::new(1);
    let mut sac = Sac::new(cfg, 3, 1, 1, 0).unwrap();
    sac.begin(&mut env, 0).unwrap();
    for _ in 0..4 {
        sac.step(&mut env).unwrap(); // fills the buffer; updates start at batch size
    }
    let (_, target_before) = sac.critic_vectors();
    sac.update().unwrap();
    let (online, target_after) = sac.critic_vectors();
    for k in 0..online.len() {
        let expected = 0.1 * online[k] + 0.9 * target_before[k];
        assert!((target_after[k] - expected).abs() < 1e-6, "parameter {k}");
    }
}

#[test]
fn resume_continues_exactly() {
    let cfg = SacConfig {
        hidden: vec![16, 16],
        learning_starts: 50,
        batch_size: 32,
        buffer_size: 300,
        ..SacConfig::default()
    };
    let dir = std::env::temp_dir().join(format!("gaitlab-sac-ckpt-{}", std::process::id()));
    let mut env = Pendulum::new(2);
    let mut sac = Sac::new(cfg, 3, 1, 2, 4).unwrap();
    sac.begin(&mut env, 4).unwrap();
    while sac.progress.global_step < 400 {
        sac.step(&mut env).unwrap();
        if sac.progress.global_step == 200 {
            sac.save(&dir, serde_json::Value::Null).unwrap();
            sac.begin(&mut env, 77).unwrap();
        }
    }
    let full = sac.param_vector();
    let (mut resumed, _) = Sac::load(&dir, 2).unwrap();
    let mut env = Pendulum::new(2);
    resumed.begin(&mut env, 77).unwrap();
    while resumed.progress.global_step < 400 {
        resumed.step(&mut env).unwrap();
    }
    assert_eq!(resumed.param_vector(), full);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_step_that_overflows_the_weights_is_a_divergence_naming_the_key() {
    let cfg = SacConfig {
        hidden: vec![16, 16],
        learning_starts: 0,
        batch_size: 16,
        buffer_size: 100,
        learning_rate: 1e39,
        ..SacConfig::default()
    };
    let mut sac = Sac::new(cfg, 3, 1, 1, 0).unwrap();
    for i in 0..32 {
        let x = i as f32 / 32.0;
        sac.buffer
            .push(&[x, -x, 0.5], &[0.1], 0.2, &[x, x, 0.4], false);
    }
    let err = sac.update().unwrap_err().to_string();
    assert!(
        err.contains("SAC diverged at update 1")
            && err.contains("critic parameters")
            && err.contains("sac.learning_rate ("),
        "{err}"
    );
}
