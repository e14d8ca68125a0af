//! Generalised advantage estimation that bootstraps on truncation (the
//! time limit) and not on termination (a fall).

/// Advantages and returns for a rollout of `t` steps of `n` environments,
/// time-major (index = step * n + env).
///
/// - `values[k]`: V(s_k) of the observation the action was taken in;
/// - `last_values[i]`: V of the observation after the last step;
/// - `terminated[k]`: the episode ended in a terminal state: no bootstrap;
/// - `truncated[k]`: the episode was cut (time limit): bootstrap from
///   `truncation_values[k]` = V(final observation of that episode);
/// - in both cases the advantage does not flow across the episode boundary.
#[allow(clippy::too_many_arguments)]
pub fn gae(
    n: usize,
    rewards: &[f32],
    values: &[f32],
    terminated: &[bool],
    truncated: &[bool],
    truncation_values: &[f32],
    last_values: &[f32],
    gamma: f64,
    lambda: f64,
) -> (Vec<f32>, Vec<f32>) {
    let len = rewards.len();
    let t = len / n;
    let mut adv = vec![0f32; len];
    #[allow(clippy::needless_range_loop)]
    for i in 0..n {
        let mut running = 0.0f64;
        for s in (0..t).rev() {
            let k = s * n + i;
            let (next_value, carry) = if terminated[k] {
                (0.0, 0.0)
            } else if truncated[k] {
                (truncation_values[k] as f64, 0.0)
            } else if s + 1 == t {
                (last_values[i] as f64, 1.0)
            } else {
                (values[k + n] as f64, 1.0)
            };
            let delta = rewards[k] as f64 + gamma * next_value - values[k] as f64;
            running = delta + gamma * lambda * carry * running;
            adv[k] = running as f32;
        }
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}
