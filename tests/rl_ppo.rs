//! PPO on a small control task, GAE and the clipped surrogate, and exact
//! checkpoint/resume.

mod reference;

use candle_core::{Device, Tensor, Var};
use gaitlab::rl::gae::gae;
use gaitlab::rl::tasks::PointMass;
use gaitlab::rl::{Ppo, PpoConfig, RlError, VecEnvironment};

fn point_mass_config() -> PpoConfig {
    PpoConfig {
        num_steps: 128,
        minibatch_size: 256,
        update_epochs: 4,
        total_steps: 60_000,
        ..PpoConfig::default()
    }
}

fn mean_return(episodes: &[(f64, usize)]) -> f64 {
    episodes.iter().map(|e| e.0).sum::<f64>() / episodes.len().max(1) as f64
}

#[test]
fn ppo_reaches_the_goal_on_point_mass() {
    // Random actions score about -30 (the goal is ~0.8 away and the point
    // wanders for 50 steps); reaching it directly scores about -3.
    let mut env = PointMass::new(8);
    let mut ppo = Ppo::new(point_mass_config(), env.obs_dim(), env.action_dim(), 8, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    let mut first = None;
    let mut last = Vec::new();
    while ppo.progress.global_step < 60_000 {
        let s = ppo.iterate(&mut env).unwrap();
        first.get_or_insert(mean_return(&s.episodes));
        last = s.episodes;
    }
    let (first, last) = (first.unwrap(), mean_return(&last));
    eprintln!("point mass PPO: first iteration {first:.2}, last {last:.2}");
    assert!(
        last > -8.0,
        "PPO return {last} after 60k steps (first iteration {first})"
    );
}

#[test]
fn gae_by_hand_with_a_termination_and_a_truncation() {
    // One env, 4 steps: step 1 ends in a fall, step 3 is cut by the time
    // limit with V(final obs) = 2; the last value 3 must not be used.
    let (adv, ret) = gae(
        1,
        &[1.0, 1.0, 1.0, 1.0],
        &[0.5, 0.5, 0.5, 0.5],
        &[false, true, false, false],
        &[false, false, false, true],
        &[0.0, 0.0, 0.0, 2.0],
        &[3.0],
        0.9,
        0.8,
    );
    let expected = [0.95 + 0.72 * 0.5, 0.5, 0.95 + 0.72 * 2.3, 2.3];
    for k in 0..4 {
        assert!(
            (adv[k] as f64 - expected[k]).abs() < 1e-6,
            "step {k}: {} vs {}",
            adv[k],
            expected[k]
        );
        assert!((ret[k] as f64 - expected[k] - 0.5).abs() < 1e-6);
    }
    // Without the cut, the bootstrap comes from the last value.
    let (adv, _) = gae(
        1,
        &[1.0],
        &[0.5],
        &[false],
        &[false],
        &[0.0],
        &[3.0],
        0.9,
        0.8,
    );
    assert!((adv[0] as f64 - (1.0 + 2.7 - 0.5)).abs() < 1e-6);
}

fn surrogate_grad(ratio: f64, adv: f32) -> f32 {
    let logp = Var::new(&[ratio.ln() as f32], &Device::Cpu).unwrap();
    let old = Tensor::new(&[0f32], &Device::Cpu).unwrap();
    let a = Tensor::new(&[adv], &Device::Cpu).unwrap();
    let loss = reference::clipped_surrogate_loss(logp.as_tensor(), &old, &a, 0.2).unwrap();
    let grads = loss.backward().unwrap();
    grads
        .get(logp.as_tensor())
        .unwrap()
        .to_vec1::<f32>()
        .unwrap()[0]
}

#[test]
fn the_clip_stops_the_gradient_beyond_the_clip() {
    // Positive advantage: pushing the ratio past 1 + eps gains nothing.
    assert_eq!(surrogate_grad(1.5, 1.0), 0.0);
    assert!(
        (surrogate_grad(1.1, 1.0) + 1.1).abs() < 1e-5,
        "inside the clip: d(-A r)/dlogp = -A r"
    );
    // Negative advantage: pushing the ratio below 1 - eps gains nothing...
    assert_eq!(surrogate_grad(0.5, -1.0), 0.0);
    // ...but a ratio grown the wrong way keeps its (pessimistic) gradient.
    assert!((surrogate_grad(1.5, -1.0) - 1.5).abs() < 1e-5);
}

/// Runs `iterations` PPO iterations; at `boundary` saves a checkpoint and
/// restarts the environments from the boundary seed (the runner's protocol).
fn run_with_boundary(
    iterations: u64,
    boundary: u64,
    dir: &std::path::Path,
) -> (Vec<f32>, Vec<f64>) {
    let cfg = PpoConfig {
        num_steps: 32,
        minibatch_size: 64,
        update_epochs: 2,
        total_steps: 10_000,
        ..PpoConfig::default()
    };
    let mut env = PointMass::new(4);
    let mut ppo = Ppo::new(cfg, 4, 2, 4, 9).unwrap();
    ppo.begin(&mut env, 9).unwrap();
    let mut losses = vec![];
    while ppo.progress.iteration < iterations {
        losses.push(ppo.iterate(&mut env).unwrap().value_loss);
        if ppo.progress.iteration == boundary {
            ppo.save(dir, serde_json::json!({"note": "test"})).unwrap();
            ppo.begin(&mut env, 1000 + boundary).unwrap();
        }
    }
    (ppo.param_vector(), losses)
}

#[test]
fn resume_continues_exactly() {
    let dir = std::env::temp_dir().join(format!("gaitlab-ppo-ckpt-{}", std::process::id()));
    let (full_params, full_losses) = run_with_boundary(6, 3, &dir);
    // Resume from the checkpoint written at iteration 3.
    let (mut ppo, extra) = Ppo::load(&dir, 4).unwrap();
    assert_eq!(extra["note"], "test");
    assert_eq!(ppo.progress.iteration, 3);
    let mut env = PointMass::new(4);
    ppo.begin(&mut env, 1003).unwrap();
    let mut losses = vec![];
    while ppo.progress.iteration < 6 {
        losses.push(ppo.iterate(&mut env).unwrap().value_loss);
    }
    assert_eq!(losses, full_losses[3..].to_vec(), "losses after resume");
    assert_eq!(ppo.param_vector(), full_params, "parameters after resume");
    // A checkpoint that does not match: wrong environment count, missing tensor.
    let err = Ppo::load(&dir, 5).err().unwrap();
    assert!(matches!(err, RlError::Checkpoint { .. }), "{err:?}");
    assert!(err.to_string().contains("4 environments"), "{err}");
    let weights = dir.join("weights.safetensors");
    let mut tensors = candle_core::safetensors::load(&weights, &Device::Cpu).unwrap();
    tensors.remove("critic.0.weight");
    candle_core::safetensors::save(&tensors, &weights).unwrap();
    let err = Ppo::load(&dir, 4).err().unwrap();
    assert!(
        err.to_string().contains("corrupt"),
        "the manifest catches the edit: {err}"
    );
    // Without a manifest it does not load at all; as an older checkpoint
    // (loaded as `gaitlab rescore` does), the missing tensor is named.
    std::fs::remove_file(dir.join("manifest.json")).unwrap();
    let err = Ppo::load(&dir, 4).err().unwrap();
    assert!(err.to_string().contains("no manifest.json"), "{err}");
    let err = gaitlab::rl::checkpoint::allowing_unsealed(|| Ppo::load(&dir, 4))
        .err()
        .unwrap();
    assert!(err.to_string().contains("critic.0.weight"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn same_numbers_whatever_the_thread_count() {
    let run = |threads: &str| {
        std::env::set_var("RAYON_NUM_THREADS", threads);
        let cfg = PpoConfig {
            hidden: vec![256, 256],
            num_steps: 64,
            minibatch_size: 128,
            update_epochs: 2,
            ..PpoConfig::default()
        };
        let mut env = PointMass::new(4);
        let mut ppo = Ppo::new(cfg, 4, 2, 4, 3).unwrap();
        ppo.begin(&mut env, 3).unwrap();
        for _ in 0..2 {
            ppo.iterate(&mut env).unwrap();
        }
        ppo.param_vector()
    };
    let one = run("1");
    let two = run("2");
    std::env::remove_var("RAYON_NUM_THREADS");
    assert_eq!(one, two);
}

#[test]
fn the_last_iteration_still_learns_when_the_budget_is_not_a_whole_batch() {
    // 2 envs x 64 steps = 128 per iteration; 1000 steps take 8 iterations
    // (the runner stops at the first that reaches the budget). Annealed as
    // CleanRL anneals, the learning rate falls to 1/8 of its start on the
    // last one, not to 0.
    let cfg = PpoConfig {
        num_steps: 64,
        minibatch_size: 64,
        update_epochs: 1,
        total_steps: 1000,
        ..PpoConfig::default()
    };
    let lr = cfg.learning_rate;
    let mut env = PointMass::new(2);
    let mut ppo = Ppo::new(cfg, env.obs_dim(), env.action_dim(), 2, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    let mut rates = Vec::new();
    while ppo.progress.global_step < 1000 {
        rates.push(ppo.iterate(&mut env).unwrap().learning_rate);
    }
    assert_eq!(rates.len(), 8);
    assert_eq!(rates[0], lr);
    assert!(
        (rates[7] - lr / 8.0).abs() < 1e-12,
        "last iteration at {}",
        rates[7]
    );
}

#[test]
fn an_external_episode_joins_the_next_update_once() {
    use gaitlab::rl::storage::ExternalEpisode;
    use rand::SeedableRng;
    let cfg = PpoConfig {
        num_steps: 32,
        minibatch_size: 32,
        update_epochs: 1,
        total_steps: 10_000,
        ..PpoConfig::default()
    };
    let mut env = PointMass::new(2);
    let (od, ad) = (env.obs_dim(), env.action_dim());
    let mut ppo = Ppo::new(cfg, od, ad, 2, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    // An episode of 7 steps sampled from the current policy elsewhere.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let obs: Vec<Vec<f32>> = (0..7).map(|k| vec![0.1 * k as f32; od]).collect();
    let actions: Vec<Vec<f32>> = obs
        .iter()
        .map(|o| ppo.sample_action(o, &mut rng).unwrap())
        .collect();
    ppo.add_external_episode(&ExternalEpisode {
        obs,
        actions,
        rewards: vec![1.0; 7],
        terminated: false,
        final_obs: vec![0.7; od],
    })
    .unwrap();
    assert_eq!(ppo.pending_transitions(), 7);
    let s = ppo.iterate(&mut env).unwrap();
    assert_eq!(s.external_transitions, 7, "in the batch of the next update");
    assert_eq!(ppo.pending_transitions(), 0);
    assert_eq!(
        ppo.iterate(&mut env).unwrap().external_transitions,
        0,
        "once"
    );
    // A malformed episode is an error, not a silent truncation.
    assert!(ppo
        .add_external_episode(&ExternalEpisode {
            obs: vec![vec![0.0; od]; 2],
            actions: vec![vec![0.0; ad]; 3],
            rewards: vec![0.0; 2],
            terminated: true,
            final_obs: vec![],
        })
        .is_err());
}

#[test]
fn a_diverged_update_is_an_error_naming_the_update() {
    use gaitlab::rl::storage::ExternalEpisode;
    let cfg = PpoConfig {
        num_steps: 16,
        minibatch_size: 64,
        update_epochs: 1,
        total_steps: 1000,
        ..PpoConfig::default()
    };
    let mut env = PointMass::new(2);
    let (od, ad) = (env.obs_dim(), env.action_dim());
    let mut ppo = Ppo::new(cfg, od, ad, 2, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    let before = ppo.param_vector();
    // A NaN reward poisons the advantages of the next update.
    ppo.add_external_episode(&ExternalEpisode {
        obs: vec![vec![0.1; od]; 3],
        actions: vec![vec![0.0; ad]; 3],
        rewards: vec![0.0, f32::NAN, 0.0],
        terminated: true,
        final_obs: vec![0.0; od],
    })
    .unwrap();
    let err = ppo.iterate(&mut env).unwrap_err();
    assert!(
        matches!(err, RlError::Diverged { update: 1, .. }),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("PPO diverged at update 1"),
        "{err}"
    );
    assert!(err.to_string().contains("ppo.learning_rate"), "{err}");
    assert_eq!(ppo.param_vector(), before, "no NaN reached the weights");

    // A finite loss but a step that overflows the weights (a learning rate
    // beyond f32): caught right after the step, naming the key.
    let cfg = PpoConfig {
        num_steps: 16,
        minibatch_size: 64,
        update_epochs: 1,
        total_steps: 1000,
        learning_rate: 1e39,
        anneal_lr: false,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, od, ad, 2, 1).unwrap();
    ppo.begin(&mut env, 1).unwrap();
    let err = ppo.iterate(&mut env).unwrap_err().to_string();
    assert!(
        err.contains("PPO diverged at update 1")
            && err.contains("a parameter became non-finite")
            && err.contains("ppo.learning_rate ("),
        "{err}"
    );
}

/// Issue 26's critic refit: value-only passes on rollouts of the current
/// policy. The policy is left exactly as it was (the actor, its log-std,
/// the observation and return statistics), no learner step is counted,
/// the critic moves, and its loss on the refit's data falls.
#[test]
fn a_critic_refit_moves_the_critic_alone_and_counts_no_learner_step() {
    let mut env = PointMass::new(4);
    let cfg = PpoConfig {
        num_steps: 64,
        minibatch_size: 64,
        update_epochs: 4,
        ..point_mass_config()
    };
    let mut ppo = Ppo::new(cfg, env.obs_dim(), env.action_dim(), 4, 5).unwrap();
    ppo.begin(&mut env, 5).unwrap();
    ppo.iterate(&mut env).unwrap();
    let before = ppo.params().clone();
    let (steps, iteration) = (ppo.progress.global_step, ppo.progress.iteration);
    let stats = |p: &Ppo| {
        (
            p.progress.obs_stats.clone(),
            p.progress.return_stats.clone(),
        )
    };
    let stats_before = stats(&ppo);
    let refit = ppo.refit_critic(&mut env, 2).unwrap();
    assert_eq!(refit.env_steps, 2 * 64 * 4);
    assert_eq!(ppo.progress.global_step, steps, "no learner step counted");
    assert_eq!(ppo.progress.iteration, iteration);
    assert_eq!(stats(&ppo), stats_before, "the normalising statistics");
    let after = ppo.params();
    for e in &before.entries {
        let (old, new) = (&before.data[e.range()], &after.data[e.range()]);
        if e.name.starts_with("critic.") {
            assert_ne!(old, new, "{} did not move", e.name);
        } else {
            assert_eq!(old, new, "{} moved", e.name);
        }
    }
    // Over the first rollout's passes: between its first pass and its
    // last (the loss falls pass by pass here).
    assert!(
        refit.first_rollout_value_loss < refit.first_value_loss
            && refit.first_rollout_value_loss > refit.last_value_loss,
        "{refit:?}"
    );
    assert!(
        refit.last_value_loss < refit.first_value_loss,
        "value loss {} -> {}",
        refit.first_value_loss,
        refit.last_value_loss
    );
}
