//! Generalized advantage estimation (Schulman et al. 2016), one reward group at a time.
//!
//! # Shapes
//! `rewards`, `values`, `terminated`, `truncated`, `bootstrap`: `[T, N]` row-major (time-major);
//! `last_values`: `[N]`, the critic's value of the observation after the last step.
//!
//! Episode ends: a termination (fall) is final, its successor's value is 0. A truncation
//! (time-out) is not: the env was reset, so the stored next observation belongs to a new
//! episode, and the reward is credited with `gamma * bootstrap[t]` (the value of the state the
//! episode was cut at; rsl_rl uses `V(s_t)` as that estimate) before the trace is cut.
//!
//! `delta_t = r_t + gamma * V_{t+1} * (1 - done_t) - V_t`,
//! `A_t = delta_t + gamma * lambda * (1 - done_t) * A_{t+1}`, `R_t = A_t + V_t`.

/// Advantages and returns of one group.
pub struct Gae {
    /// `[T, N]`.
    pub advantages: Vec<f32>,
    /// `[T, N]`, the critic's regression targets.
    pub returns: Vec<f32>,
}

#[allow(clippy::too_many_arguments)]
/// GAE over `[T, N]` (see the module doc).
pub fn gae(
    t_len: usize,
    n: usize,
    rewards: &[f32],
    values: &[f32],
    terminated: &[bool],
    truncated: &[bool],
    bootstrap: &[f32],
    last_values: &[f32],
    gamma: f32,
    lambda: f32,
) -> Gae {
    assert_eq!(rewards.len(), t_len * n);
    assert_eq!(values.len(), t_len * n);
    assert_eq!(last_values.len(), n);
    let mut advantages = vec![0.0f32; t_len * n];
    let mut returns = vec![0.0f32; t_len * n];
    for e in 0..n {
        let mut next_adv = 0.0f32;
        let mut next_value = last_values[e];
        for t in (0..t_len).rev() {
            let k = t * n + e;
            let done = terminated[k] || truncated[k];
            let reward = if truncated[k] && !terminated[k] {
                rewards[k] + gamma * bootstrap[k]
            } else {
                rewards[k]
            };
            let cont = if done { 0.0 } else { 1.0 };
            let delta = reward + gamma * next_value * cont - values[k];
            let adv = delta + gamma * lambda * cont * next_adv;
            advantages[k] = adv;
            returns[k] = adv + values[k];
            next_adv = adv;
            next_value = values[k];
        }
    }
    Gae {
        advantages,
        returns,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_worked_three_steps_one_env() {
        // gamma 0.9, lambda 0.5; rewards 1, 2, 3; values 0.5, 1.0, 1.5; V(s_3) = 2; no ends.
        // delta_2 = 3 + 0.9*2   - 1.5 = 3.3        A_2 = 3.3
        // delta_1 = 2 + 0.9*1.5 - 1.0 = 2.35       A_1 = 2.35 + 0.45*3.3   = 3.835
        // delta_0 = 1 + 0.9*1.0 - 0.5 = 1.4        A_0 = 1.4  + 0.45*3.835 = 3.12575
        let g = gae(
            3,
            1,
            &[1.0, 2.0, 3.0],
            &[0.5, 1.0, 1.5],
            &[false; 3],
            &[false; 3],
            &[0.0; 3],
            &[2.0],
            0.9,
            0.5,
        );
        let expect = [3.12575, 3.835, 3.3];
        for t in 0..3 {
            assert!(
                (g.advantages[t] - expect[t]).abs() < 1e-5,
                "t={t}: {}",
                g.advantages[t]
            );
        }
        assert!((g.returns[0] - 3.62575).abs() < 1e-5);
    }

    #[test]
    fn termination_cuts_and_time_out_bootstraps() {
        // One step, V(s_0) = 1, reward 1, V(next) = 10 (a new episode's value: must not leak).
        // terminated: A = 1 - 1 = 0.
        let term = gae(
            1,
            1,
            &[1.0],
            &[1.0],
            &[true],
            &[false],
            &[4.0],
            &[10.0],
            0.9,
            0.95,
        );
        assert!(term.advantages[0].abs() < 1e-6);
        // truncated with bootstrap 4: A = 1 + 0.9*4 - 1 = 3.6.
        let trunc = gae(
            1,
            1,
            &[1.0],
            &[1.0],
            &[false],
            &[true],
            &[4.0],
            &[10.0],
            0.9,
            0.95,
        );
        assert!((trunc.advantages[0] - 3.6).abs() < 1e-6);
    }

    #[test]
    fn envs_are_independent() {
        // Two envs, time-major layout [t0e0, t0e1, t1e0, t1e1]; env 1 terminates at t0.
        let g = gae(
            2,
            2,
            &[1.0, 1.0, 1.0, 1.0],
            &[0.0; 4],
            &[false, true, false, false],
            &[false; 4],
            &[0.0; 4],
            &[0.0, 0.0],
            1.0,
            1.0,
        );
        // env 0: A_1 = 1, A_0 = 1 + 1 = 2; env 1: A_0 = 1 (cut), A_1 = 1.
        assert_eq!(g.advantages, vec![2.0, 1.0, 1.0, 1.0]);
    }
}
