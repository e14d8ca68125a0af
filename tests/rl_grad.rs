//! The hand-written backward passes against candle's autograd (the same
//! losses built from candle ops, on the same weights) and against finite
//! differences: the MLP alone for each activation, PPO's whole loss, and
//! SAC's critic and actor losses.

mod reference;

use candle_core::{Device, Tensor, Var};
use gaitlab::rl::mlp::{Mlp, ParamSet, Tape};
use gaitlab::rl::nn::Activation;
use gaitlab::rl::storage::Rollout;
use gaitlab::rl::{Ppo, PpoConfig, Sac, SacConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use reference::{clipped_surrogate_loss, gaussian_log_prob, squashed_log_prob, Params};

fn uniform(rng: &mut ChaCha8Rng, n: usize, scale: f32) -> Vec<f32> {
    (0..n).map(|_| rng.gen_range(-scale..scale)).collect()
}

fn tensor(v: &[f32], rows: usize) -> Tensor {
    Tensor::from_slice(v, (rows, v.len() / rows), &Device::Cpu).unwrap()
}

fn flat(t: &Tensor) -> Vec<f32> {
    t.flatten_all().unwrap().to_vec1::<f32>().unwrap()
}

/// A candle network holding the values of `set` (entries `{name}.*`).
fn candle_mlp(set: &ParamSet, name: &str, net: &Mlp) -> (Params, reference::Mlp) {
    let mut params = Params::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mlp =
        reference::Mlp::new(&mut params, name, &net.sizes, net.activation, 1.0, &mut rng).unwrap();
    for (key, var) in &params.vars {
        let entry = set.entries.iter().find(|e| &e.name == key).unwrap();
        let t = Tensor::from_slice(
            &set.data[entry.range()],
            entry.shape.as_slice(),
            &Device::Cpu,
        )
        .unwrap();
        var.set(&t).unwrap();
    }
    (params, mlp)
}

/// Asserts that `ours` (laid out as `set`) matches candle's gradients of
/// the variables of `params`, entry by entry.
fn assert_grads_match(
    set: &ParamSet,
    ours: &[f32],
    params: &Params,
    grads: &candle_core::backprop::GradStore,
    what: &str,
) {
    let mut checked = 0;
    for (key, var) in &params.vars {
        let entry = set.entries.iter().find(|e| &e.name == key).unwrap();
        let reference = grads
            .get(var.as_tensor())
            .map(flat)
            .unwrap_or_else(|| vec![0.0; entry.len()]);
        let scale = reference.iter().fold(0f32, |m, x| m.max(x.abs())).max(1e-3);
        for (k, (a, b)) in ours[entry.range()].iter().zip(&reference).enumerate() {
            assert!(
                (a - b).abs() <= 2e-4 * scale,
                "{what}: {key}[{k}]: ours {a}, candle {b} (largest {scale})"
            );
            checked += 1;
        }
    }
    assert!(checked > 0, "{what}: nothing compared");
}

#[test]
fn mlp_backward_matches_candle_autograd_for_each_activation() {
    for activation in [Activation::Tanh, Activation::Relu, Activation::Elu] {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut set = ParamSet::default();
        let net = Mlp::new(&mut set, "net", &[7, 16, 16, 3], activation, 1.0, &mut rng);
        // Non-zero biases, so that their gradients and the fused bias add count.
        for e in set.entries.clone() {
            if e.name.ends_with("bias") {
                let v = uniform(&mut rng, e.len(), 0.5);
                set.data[e.range()].copy_from_slice(&v);
            }
        }
        let rows = 5;
        let x = uniform(&mut rng, rows * 7, 1.5);
        let weights = uniform(&mut rng, rows * 3, 1.0);
        let mut tape = Tape::default();
        net.forward(&set.data, &x, rows, &mut tape);
        let mut grads = vec![0f32; set.len()];
        let mut dx = vec![0f32; rows * 7];
        net.backward(
            &set.data,
            &mut tape,
            &weights,
            Some(&mut grads),
            Some(&mut dx),
        );

        let (params, reference) = candle_mlp(&set, "net", &net);
        let xv = Var::from_tensor(&tensor(&x, rows)).unwrap();
        let out = reference.forward(xv.as_tensor()).unwrap();
        let ours_out = tape.output().to_vec();
        for (a, b) in ours_out.iter().zip(flat(&out)) {
            assert!((a - b).abs() < 1e-5, "{activation:?} forward: {a} vs {b}");
        }
        let loss = (out * tensor(&weights, rows)).unwrap().sum_all().unwrap();
        let g = loss.backward().unwrap();
        assert_grads_match(&set, &grads, &params, &g, &format!("{activation:?}"));
        let dx_ref = flat(g.get(xv.as_tensor()).unwrap());
        for (a, b) in dx.iter().zip(dx_ref) {
            assert!(
                (a - b).abs() < 1e-5,
                "{activation:?} input gradient: {a} vs {b}"
            );
        }
    }
}

#[test]
fn mlp_backward_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut set = ParamSet::default();
    let net = Mlp::new(
        &mut set,
        "net",
        &[4, 8, 8, 2],
        Activation::Tanh,
        1.0,
        &mut rng,
    );
    let rows = 3;
    let x = uniform(&mut rng, rows * 4, 1.0);
    let weights = uniform(&mut rng, rows * 2, 1.0);
    let loss = |data: &[f32]| -> f64 {
        net.infer(data, &x, rows)
            .iter()
            .zip(&weights)
            .map(|(&o, &w)| o as f64 * w as f64)
            .sum()
    };
    let mut tape = Tape::default();
    net.forward(&set.data, &x, rows, &mut tape);
    let mut grads = vec![0f32; set.len()];
    net.backward(&set.data, &mut tape, &weights, Some(&mut grads), None);
    let h = 1e-2f32;
    for k in 0..set.len() {
        let mut plus = set.data.clone();
        plus[k] += h;
        let mut minus = set.data.clone();
        minus[k] -= h;
        let numeric = (loss(&plus) - loss(&minus)) / (2.0 * h as f64);
        assert!(
            (numeric - grads[k] as f64).abs() < 2e-3,
            "parameter {k}: backward {}, finite difference {numeric}",
            grads[k]
        );
    }
}

#[test]
fn ppo_loss_gradient_matches_candle_autograd() {
    let (od, ad, batch) = (5, 3, 24);
    let config = PpoConfig {
        hidden: vec![16, 16],
        norm_adv: false,
        ent_coef: 0.01,
        init_log_std: -0.3,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(config.clone(), od, ad, 1, 5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let obs = uniform(&mut rng, batch * od, 1.0);
    let actions = uniform(&mut rng, batch * ad, 1.0);
    // Old log-probabilities around the policy's own, so that some ratios
    // fall inside the clip and some beyond it.
    let mean = ppo.act_deterministic(&obs).unwrap();
    let logp_now: Vec<f32> = (0..batch)
        .map(|i| {
            (0..ad)
                .map(|j| {
                    let z = (actions[i * ad + j] - mean[i * ad + j]) / (-0.3f32).exp();
                    -0.5 * z * z + 0.3 - 0.5 * std::f32::consts::TAU.ln()
                })
                .sum()
        })
        .collect();
    let rollout = Rollout {
        logp: logp_now
            .iter()
            .map(|l| l + rng.gen_range(-0.4f32..0.4))
            .collect(),
        values: uniform(&mut rng, batch, 1.0),
        advantages: uniform(&mut rng, batch, 2.0),
        returns: uniform(&mut rng, batch, 1.0),
        obs: obs.clone(),
        actions: actions.clone(),
    };
    let index: Vec<u32> = (0..batch as u32).collect();
    let (loss, grads) = ppo.loss_gradient(&rollout, &index);

    // The same loss from candle ops (the reference the fast path replaced).
    let set = ppo.params();
    let actor_net = Mlp::new(
        &mut ParamSet::default(),
        "actor",
        &[od, 16, 16, ad],
        Activation::Tanh,
        1.0,
        &mut rng,
    );
    let critic_net = Mlp::new(
        &mut ParamSet::default(),
        "critic",
        &[od, 16, 16, 1],
        Activation::Tanh,
        1.0,
        &mut rng,
    );
    let (mut actor_p, actor) = candle_mlp(set, "actor", &actor_net);
    let (critic_p, critic) = candle_mlp(set, "critic", &critic_net);
    let log_std = actor_p
        .add(
            "actor.log_std",
            Tensor::from_slice(set.get("actor.log_std").unwrap(), ad, &Device::Cpu).unwrap(),
        )
        .unwrap();
    let o = tensor(&obs, batch);
    let a = tensor(&actions, batch);
    let v1 = |v: &[f32]| Tensor::from_slice(v, v.len(), &Device::Cpu).unwrap();
    let new_logp = gaussian_log_prob(&a, &actor.forward(&o).unwrap(), log_std.as_tensor()).unwrap();
    let c = config.clip_coef;
    let pg =
        clipped_surrogate_loss(&new_logp, &v1(&rollout.logp), &v1(&rollout.advantages), c).unwrap();
    let new_v = critic.forward(&o).unwrap().flatten_all().unwrap();
    let (ret, old_v) = (v1(&rollout.returns), v1(&rollout.values));
    let unclipped = (&new_v - &ret).unwrap().sqr().unwrap();
    let clipped_v = (&old_v + (&new_v - &old_v).unwrap().clamp(-c, c).unwrap()).unwrap();
    let clipped = (clipped_v - &ret).unwrap().sqr().unwrap();
    let v_loss = (unclipped.maximum(&clipped).unwrap().mean_all().unwrap() * 0.5).unwrap();
    let entropy = (log_std.as_tensor().sum_all().unwrap()
        + 0.5 * (1.0 + std::f64::consts::TAU.ln()) * ad as f64)
        .unwrap();
    let total = ((pg - (entropy * config.ent_coef).unwrap()).unwrap()
        + (v_loss * config.vf_coef).unwrap())
    .unwrap();
    let reference = total.to_scalar::<f32>().unwrap() as f64;
    assert!(
        (loss - reference).abs() < 1e-5 * reference.abs().max(1.0),
        "loss {loss} vs {reference}"
    );
    let g = total.backward().unwrap();
    assert_grads_match(set, &grads, &actor_p, &g, "PPO actor");
    assert_grads_match(set, &grads, &critic_p, &g, "PPO critic");
}

#[test]
fn sac_critic_and_actor_gradients_match_candle_autograd() {
    let (od, ad, b) = (4, 2, 16);
    let config = SacConfig {
        hidden: vec![16, 16],
        batch_size: b,
        learning_starts: 0,
        ..SacConfig::default()
    };
    let mut sac = Sac::new(config.clone(), od, ad, 1, 2).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let w = sac.buffer.row_width();
    let rows: Vec<f32> = (0..b)
        .flat_map(|i| {
            let mut r = uniform(&mut rng, w, 1.0);
            r[w - 1] = (i % 3 == 0) as u8 as f32; // some terminal rows
            r
        })
        .collect();
    let noise = |rng: &mut ChaCha8Rng| -> Vec<f64> {
        (0..b * ad).map(|_| rng.gen_range(-2.0..2.0)).collect()
    };
    let (next_noise, actor_noise) = (noise(&mut rng), noise(&mut rng));
    let critic_loss = sac.critic_gradient(&rows, next_noise.clone());
    let (actor_loss, _) = sac.actor_gradient(
        &rows
            .chunks_exact(w)
            .flat_map(|r| r[..od].to_vec())
            .collect::<Vec<_>>(),
        actor_noise.clone(),
    );
    let (q_grads, actor_grads) = sac.gradients();
    let (actor_set, q_set, target_set) = sac.params();

    let relu = Activation::Relu;
    let shape = |i: usize, o: usize| vec![i, 16, 16, o];
    let mut scratch = ChaCha8Rng::seed_from_u64(0);
    let mut net = |sizes: Vec<usize>| {
        Mlp::new(
            &mut ParamSet::default(),
            "x",
            &sizes,
            relu,
            1.0,
            &mut scratch,
        )
    };
    let (actor_net, q_net) = (net(shape(od, 2 * ad)), net(shape(od + ad, 1)));
    let (actor_p, actor) = candle_mlp(actor_set, "actor", &actor_net);
    let (q1_p, q1) = candle_mlp(q_set, "q1", &q_net);
    let (q2_p, q2) = candle_mlp(q_set, "q2", &q_net);
    let (_, q1t) = candle_mlp(target_set, "q1", &q_net);
    let (_, q2t) = candle_mlp(target_set, "q2", &q_net);
    let all = tensor(&rows, b);
    let col = |from: usize, width: usize| all.narrow(1, from, width).unwrap();
    let (obs, act, rew, next, done) = (
        col(0, od),
        col(od, ad),
        col(od + ad, 1).flatten_all().unwrap(),
        col(od + ad + 1, od),
        col(2 * od + ad + 1, 1).flatten_all().unwrap(),
    );
    let alpha = config.alpha;
    let policy = |x: &Tensor, eps: &[f64]| {
        let out = actor.forward(x).unwrap();
        let mean = out.narrow(1, 0, ad).unwrap();
        let ls = out
            .narrow(1, ad, ad)
            .unwrap()
            .clamp(config.log_std_min, config.log_std_max)
            .unwrap();
        let eps: Vec<f32> = eps.iter().map(|&e| e as f32).collect();
        let eps = tensor(&eps, b);
        let u = (&mean + (ls.exp().unwrap() * eps).unwrap()).unwrap();
        let logp = squashed_log_prob(&u, &mean, &ls).unwrap();
        (u.tanh().unwrap(), logp)
    };
    let q = |net: &reference::Mlp, o: &Tensor, a: &Tensor| {
        net.forward(&Tensor::cat(&[o, a], 1).unwrap())
            .unwrap()
            .flatten_all()
            .unwrap()
    };
    let (na, nlogp) = policy(&next, &next_noise);
    let soft = (q(&q1t, &next, &na).minimum(&q(&q2t, &next, &na)).unwrap()
        - (nlogp * alpha).unwrap())
    .unwrap();
    let y = (rew + ((done.neg().unwrap() + 1.0).unwrap() * soft).unwrap() * config.gamma)
        .unwrap()
        .detach();
    let mse = |v: Tensor| (v - &y).unwrap().sqr().unwrap().mean_all().unwrap();
    let critic = (mse(q(&q1, &obs, &act)) + mse(q(&q2, &obs, &act))).unwrap();
    let reference = critic.to_scalar::<f32>().unwrap() as f64;
    assert!(
        (critic_loss - reference).abs() < 1e-4 * reference.max(1.0),
        "critic loss"
    );
    let g = critic.backward().unwrap();
    assert_grads_match(q_set, q_grads, &q1_p, &g, "SAC q1");
    assert_grads_match(q_set, q_grads, &q2_p, &g, "SAC q2");

    let (pa, logp) = policy(&obs, &actor_noise);
    let min_q = q(&q1, &obs, &pa).minimum(&q(&q2, &obs, &pa)).unwrap();
    let actor_obj = ((logp * alpha).unwrap() - min_q)
        .unwrap()
        .mean_all()
        .unwrap();
    let reference = actor_obj.to_scalar::<f32>().unwrap() as f64;
    assert!(
        (actor_loss - reference).abs() < 1e-4 * reference.abs().max(1.0),
        "actor loss"
    );
    let g = actor_obj.backward().unwrap();
    assert_grads_match(actor_set, actor_grads, &actor_p, &g, "SAC actor");
}

#[test]
fn flops_per_row_counts_forward_weight_and_input_gradients() {
    // 2 -> 3 -> 4: forward 6 + 12 multiply-adds, dW the same, dX only for
    // the second layer (12): 48 multiply-adds, 96 operations.
    assert_eq!(gaitlab::rl::mlp::flops_per_row(&[2, 3, 4]), 96.0);
}
