//! Checkpoints that cannot lie: every file is checksummed and verified on
//! load, a crash between the two renames of a replace is recoverable,
//! stale temporaries are removed, SAC's replay buffer is streamed to its
//! own file and resumes exactly, and non-finite settings round-trip.

use std::path::{Path, PathBuf};

use gaitlab::rl::checkpoint;
use gaitlab::rl::learner::{self, Learner};
use gaitlab::rl::tasks::{Pendulum, PointMass};
use gaitlab::rl::{Ppo, PpoConfig, Sac, SacConfig};

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-ckpt-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn small_sac(seed: u64) -> (Sac, Pendulum) {
    let cfg = SacConfig {
        hidden: vec![16, 16],
        learning_starts: 50,
        batch_size: 16,
        buffer_size: 500,
        ..SacConfig::default()
    };
    let mut env = Pendulum::new(1);
    let mut sac = Sac::new(cfg, 3, 1, 1, seed).unwrap();
    sac.begin(&mut env, seed).unwrap();
    while sac.progress.global_step < 120 {
        Learner::advance(&mut sac, &mut env).unwrap();
    }
    (sac, env)
}

fn flip_byte(path: &Path, at: usize) {
    let mut bytes = std::fs::read(path).unwrap();
    let i = at.min(bytes.len() - 1);
    bytes[i] ^= 0x10;
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn flipped_bytes_in_any_file_are_refused_with_its_name() {
    let d = temp("flip");
    let (sac, _) = small_sac(1);
    let ckpt = d.join("checkpoint");
    sac.save(&ckpt, serde_json::json!({})).unwrap();
    assert!(
        ckpt.join("replay.f32").exists(),
        "the buffer has its own file"
    );
    assert!(checkpoint::verify(&ckpt).unwrap(), "a manifest is written");
    for file in ["weights.safetensors", "replay.f32", "state.json"] {
        let copy = d.join(format!("copy-{file}"));
        let _ = std::fs::remove_dir_all(&copy);
        std::fs::create_dir_all(&copy).unwrap();
        for entry in std::fs::read_dir(&ckpt).unwrap() {
            let e = entry.unwrap();
            std::fs::copy(e.path(), copy.join(e.file_name())).unwrap();
        }
        let len = std::fs::metadata(copy.join(file)).unwrap().len() as usize;
        flip_byte(&copy.join(file), len / 2);
        let err = learner::load(&copy, 1).err().unwrap().to_string();
        assert!(
            err.contains(file) && err.contains("corrupt"),
            "{file}: {err}"
        );
    }
    // A truncated buffer too.
    let bytes = std::fs::read(ckpt.join("replay.f32")).unwrap();
    std::fs::write(ckpt.join("replay.f32"), &bytes[..bytes.len() - 4]).unwrap();
    let err = learner::load(&ckpt, 1).err().unwrap().to_string();
    assert!(
        err.contains("replay.f32") && err.contains("corrupt"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sac_resumes_exactly_from_its_streamed_buffer() {
    let d = temp("stream");
    let (mut sac, mut env) = small_sac(2);
    let ckpt = d.join("checkpoint");
    sac.save(&ckpt, serde_json::json!({})).unwrap();
    let (mut resumed, _) = learner::load(&ckpt, 1).unwrap();
    // Both restart their environments from one seed, as a resumed job does.
    let mut env2 = Pendulum::new(1);
    Learner::begin(&mut sac, &mut env, 9).unwrap();
    resumed.begin(&mut env2, 9).unwrap();
    for _ in 0..40 {
        Learner::advance(&mut sac, &mut env).unwrap();
        resumed.advance(&mut env2).unwrap();
    }
    let obs = [0.3f32, -0.8, 0.1];
    assert_eq!(sac.act(&obs).unwrap(), resumed.act(&obs).unwrap());
    assert_eq!(sac.steps(), resumed.steps());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_crash_between_the_two_renames_is_recovered() {
    let d = temp("window");
    let (mut sac, mut env) = small_sac(3);
    let ckpt = d.join("checkpoint");
    sac.save(&ckpt, serde_json::json!({"at": "first"})).unwrap();
    for _ in 0..10 {
        Learner::advance(&mut sac, &mut env).unwrap();
    }
    // The second save, stopped after its first rename: the old checkpoint
    // moved aside, the new one complete in its temporary.
    let staged = d.join("staged");
    sac.save(&staged, serde_json::json!({"at": "second"}))
        .unwrap();
    std::fs::rename(&ckpt, d.join(".checkpoint.old4242")).unwrap();
    std::fs::rename(&staged, d.join(".checkpoint.tmp4242")).unwrap();
    let from = checkpoint::recover(&ckpt).unwrap().unwrap();
    assert!(from.ends_with(".checkpoint.tmp4242"));
    let (_, extra) = learner::load(&ckpt, 1).unwrap();
    assert_eq!(extra["at"], "second", "the newer, complete checkpoint");
    assert!(!d.join(".checkpoint.old4242").exists(), "leftovers removed");

    // Stopped before the temporary was complete (no manifest): the old one.
    std::fs::rename(&ckpt, d.join(".checkpoint.old77")).unwrap();
    sac.save(&staged, serde_json::json!({"at": "third"}))
        .unwrap();
    std::fs::remove_file(staged.join("manifest.json")).unwrap();
    std::fs::rename(&staged, d.join(".checkpoint.tmp77")).unwrap();
    checkpoint::recover(&ckpt).unwrap().unwrap();
    let (_, extra) = learner::load(&ckpt, 1).unwrap();
    assert_eq!(extra["at"], "second");
    assert!(!d.join(".checkpoint.tmp77").exists());

    // Nothing to do when the checkpoint is in place; a stale temporary of
    // an interrupted write is removed.
    std::fs::create_dir_all(d.join(".checkpoint.tmp5")).unwrap();
    assert_eq!(checkpoint::recover(&ckpt).unwrap(), None);
    assert!(!d.join(".checkpoint.tmp5").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_infinite_grad_norm_limit_survives_a_checkpoint() {
    let d = temp("inf");
    let cfg = PpoConfig {
        hidden: vec![8],
        num_steps: 32,
        minibatch_size: 32,
        update_epochs: 1,
        max_grad_norm: f64::INFINITY,
        obs_clip: f64::INFINITY,
        total_steps: 1000,
        ..PpoConfig::default()
    };
    let mut env = PointMass::new(1);
    let mut ppo = Ppo::new(cfg, 4, 2, 1, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    Learner::advance(&mut ppo, &mut env).unwrap();
    let ckpt = d.join("checkpoint");
    ppo.save(&ckpt, serde_json::json!({})).unwrap();
    let (loaded, _) = Ppo::load(&ckpt, 1).unwrap();
    assert_eq!(loaded.config.max_grad_norm, f64::INFINITY);
    assert_eq!(loaded.config.obs_clip, f64::INFINITY);
    let _ = std::fs::remove_dir_all(&d);
}
