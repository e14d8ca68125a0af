//! The learners behind one trait: checkpoints are loaded by the learner
//! they name; a compact final policy acts exactly as the learner that wrote
//! it, holds the actor only, and refuses to train.

use std::path::{Path, PathBuf};

use gaitlab::rl::learner::{self, Learner};
use gaitlab::rl::tasks::{Pendulum, PointMass};
use gaitlab::rl::{Ppo, PpoConfig, Sac, SacConfig, VecEnvironment};

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-learner-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The tensor names of a safetensors file (its JSON header).
fn tensor_names(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let mut names: Vec<String> = header
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| *k != "__metadata__")
        .cloned()
        .collect();
    names.sort();
    names
}

/// Edits state.json as an older gaitlab wrote it: without a manifest.
fn set_state_key(dir: &Path, key: &str, value: Option<serde_json::Value>) {
    let _ = std::fs::remove_file(dir.join("manifest.json"));
    let path = dir.join("state.json");
    let mut state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    match value {
        Some(v) => state[key] = v,
        None => {
            state.as_object_mut().unwrap().remove(key);
        }
    }
    std::fs::write(&path, serde_json::to_string(&state).unwrap()).unwrap();
}

/// Saves `trained` both ways and checks what the registry loads back.
fn check_round_trip(
    trained: &dyn Learner,
    env: &mut dyn VecEnvironment,
    observations: &[Vec<f32>],
    tag: &str,
) {
    let full = temp(&format!("{tag}-full"));
    let compact = temp(&format!("{tag}-policy"));
    trained.save(&full, serde_json::json!({"n": 1})).unwrap();
    trained
        .save_policy(&compact, serde_json::json!({"n": 2}))
        .unwrap();
    let kind = trained.kind();

    let (policy, extra) = learner::load(&compact, 1).unwrap();
    assert_eq!(policy.kind(), kind);
    assert_eq!(extra["n"], 2);
    assert_eq!(policy.steps(), trained.steps());
    for obs in observations {
        assert_eq!(
            policy.act(obs).unwrap(),
            trained.act(obs).unwrap(),
            "{kind}: the compact policy acts as the learner"
        );
    }
    let names = tensor_names(&compact.join("weights.safetensors"));
    assert!(
        names
            .iter()
            .all(|n| n.starts_with("actor.") || n.starts_with("actor/")),
        "{kind}: the compact policy holds the actor only: {names:?}"
    );
    let size = |d: &Path| {
        std::fs::metadata(d.join("weights.safetensors"))
            .unwrap()
            .len()
    };
    assert!(
        3 * size(&compact) < size(&full),
        "{kind}: {} bytes against the checkpoint's {}",
        size(&compact),
        size(&full)
    );
    let mut policy = policy;
    let err = policy.advance(env).unwrap_err().to_string();
    assert!(err.contains(kind) && err.contains("not supported"), "{err}");

    // The full checkpoint loads as the same learner and acts the same.
    let (resumed, _) = learner::load(&full, 1).unwrap();
    assert_eq!(resumed.kind(), kind);
    assert_eq!(
        resumed.act(&observations[0]).unwrap(),
        trained.act(&observations[0]).unwrap()
    );

    // Checkpoints from before the "learner" key (and so before manifests:
    // loadable as `gaitlab rescore` loads them, to seal them) are read by
    // their tensors; a learner gaitlab does not have is named.
    set_state_key(&full, "learner", None);
    let unsealed =
        |dir: &Path| gaitlab::rl::checkpoint::allowing_unsealed(|| learner::load(dir, 1));
    let err = learner::load(&full, 1).err().unwrap().to_string();
    assert!(err.contains("no manifest.json"), "{err}");
    assert_eq!(unsealed(&full).unwrap().0.kind(), kind);
    set_state_key(&full, "learner", Some("td3".into()));
    let err = unsealed(&full).err().unwrap().to_string();
    assert!(
        err.contains("'td3'")
            && err.contains("ppo, sac")
            && err.contains(&full.display().to_string()),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&full);
    let _ = std::fs::remove_dir_all(&compact);
}

#[test]
fn ppo_checkpoints_and_compact_policies() {
    let cfg = PpoConfig {
        hidden: vec![32, 32],
        num_steps: 64,
        minibatch_size: 64,
        update_epochs: 2,
        total_steps: 10_000,
        ..PpoConfig::default()
    };
    let mut env = PointMass::new(1);
    let mut ppo = Ppo::new(cfg, 4, 2, 1, 5).unwrap();
    ppo.begin(&mut env, 5).unwrap();
    for _ in 0..3 {
        Learner::advance(&mut ppo, &mut env).unwrap();
    }
    // Observations away from zero, so that the normaliser matters.
    let obs: Vec<Vec<f32>> = (0..5)
        .map(|i| (0..4).map(|j| 0.3 * i as f32 - 0.2 * j as f32).collect())
        .collect();
    check_round_trip(&ppo, &mut env, &obs, "ppo");
}

#[test]
fn sac_checkpoints_and_compact_policies() {
    let cfg = SacConfig {
        hidden: vec![32, 32],
        learning_starts: 100,
        batch_size: 32,
        buffer_size: 1000,
        ..SacConfig::default()
    };
    let mut env = Pendulum::new(1);
    let mut sac = Sac::new(cfg, 3, 1, 1, 6).unwrap();
    sac.begin(&mut env, 6).unwrap();
    while sac.progress.global_step < 300 {
        Learner::advance(&mut sac, &mut env).unwrap();
    }
    let obs: Vec<Vec<f32>> = (0..5)
        .map(|i| vec![0.2 * i as f32, 1.0 - 0.1 * i as f32, -0.5])
        .collect();
    check_round_trip(&sac, &mut env, &obs, "sac");
}

#[test]
fn ppos_budget_is_kept_by_its_checkpoint_and_by_no_config_file() {
    let cfg = PpoConfig {
        hidden: vec![8],
        num_steps: 16,
        minibatch_size: 16,
        update_epochs: 1,
        total_steps: 4321,
        ..PpoConfig::default()
    };
    // Not in the config's written form: a file has one budget.
    let written = serde_json::to_value(&cfg).unwrap();
    assert!(written.get("total_steps").is_none(), "{written}");
    // Files written before carry it and are read as they were.
    let mut old = written.clone();
    old["total_steps"] = 777.into();
    let read: PpoConfig = serde_json::from_value(old).unwrap();
    assert_eq!(read.total_steps, 777);
    // The checkpoint keeps it, so a resumed run decays on the same horizon.
    let ppo = Ppo::new(cfg, 3, 2, 1, 0).unwrap();
    let dir = std::env::temp_dir().join(format!("gaitlab_budget_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    ppo.save(&dir, serde_json::Value::Null).unwrap();
    let (loaded, _) = Ppo::load(&dir, 1).unwrap();
    assert_eq!(loaded.config.total_steps, 4321);
    let _ = std::fs::remove_dir_all(&dir);
}
