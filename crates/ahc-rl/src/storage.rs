//! The rollout buffer of one PPO iteration: `T` steps of `N` envs, time-major.
//!
//! # Shapes
//! - `obs`: `[T, N, D_obs]` (what the actor saw: proprioception, or history ++ obs, as the
//!   algorithm flattens it), `critic_obs`: `[T, N, D_critic]`
//! - `actions`, `action_mean`: `[T, N, A]`; `log_probs`: `[T, N]`; `action_std`: `[A]` per step
//!   is not stored (the actor's std is a parameter)
//! - `rewards`, `values`, `bootstrap`: `[T, N, G]` (one column per reward group / critic)
//! - `terminated`, `truncated`: `[T, N]`

/// One iteration's transitions.
pub struct RolloutStorage {
    pub t_len: usize,
    pub n: usize,
    pub obs_dim: usize,
    pub critic_dim: usize,
    pub action_dim: usize,
    pub groups: usize,
    pub obs: Vec<f32>,
    pub critic_obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub action_mean: Vec<f32>,
    pub log_probs: Vec<f32>,
    pub rewards: Vec<f32>,
    pub values: Vec<f32>,
    pub bootstrap: Vec<f32>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    step: usize,
}

/// One step of all envs, as slices of the shapes above without the `T`.
pub struct Transition<'a> {
    pub obs: &'a [f32],
    pub critic_obs: &'a [f32],
    pub actions: &'a [f32],
    pub action_mean: &'a [f32],
    pub log_probs: &'a [f32],
    pub rewards: &'a [f32],
    pub values: &'a [f32],
    pub terminated: &'a [bool],
    pub truncated: &'a [bool],
}

impl RolloutStorage {
    pub fn new(
        t_len: usize,
        n: usize,
        obs_dim: usize,
        critic_dim: usize,
        action_dim: usize,
        groups: usize,
    ) -> Self {
        let tn = t_len * n;
        Self {
            t_len,
            n,
            obs_dim,
            critic_dim,
            action_dim,
            groups,
            obs: vec![0.0; tn * obs_dim],
            critic_obs: vec![0.0; tn * critic_dim],
            actions: vec![0.0; tn * action_dim],
            action_mean: vec![0.0; tn * action_dim],
            log_probs: vec![0.0; tn],
            rewards: vec![0.0; tn * groups],
            values: vec![0.0; tn * groups],
            bootstrap: vec![0.0; tn * groups],
            terminated: vec![false; tn],
            truncated: vec![false; tn],
            step: 0,
        }
    }

    pub fn is_full(&self) -> bool {
        self.step == self.t_len
    }

    pub fn clear(&mut self) {
        self.step = 0;
    }

    /// Appends one step. Time-outs are bootstrapped with the step's own value estimate
    /// (rsl_rl's approximation of the cut-off state's value).
    pub fn push(&mut self, tr: &Transition<'_>) {
        assert!(
            self.step < self.t_len,
            "storage full: clear() after the update"
        );
        let (t, n) = (self.step, self.n);
        let put = |dst: &mut Vec<f32>, src: &[f32], width: usize| {
            assert_eq!(
                src.len(),
                n * width,
                "transition slice of {} values, expected {}",
                src.len(),
                n * width
            );
            dst[t * n * width..(t + 1) * n * width].copy_from_slice(src);
        };
        put(&mut self.obs, tr.obs, self.obs_dim);
        put(&mut self.critic_obs, tr.critic_obs, self.critic_dim);
        put(&mut self.actions, tr.actions, self.action_dim);
        put(&mut self.action_mean, tr.action_mean, self.action_dim);
        put(&mut self.log_probs, tr.log_probs, 1);
        put(&mut self.rewards, tr.rewards, self.groups);
        put(&mut self.values, tr.values, self.groups);
        put(&mut self.bootstrap, tr.values, self.groups);
        self.terminated[t * n..(t + 1) * n].copy_from_slice(tr.terminated);
        self.truncated[t * n..(t + 1) * n].copy_from_slice(tr.truncated);
        self.step += 1;
    }

    /// Column `g` of a `[T, N, G]` array as `[T, N]`.
    pub fn group_column(&self, data: &[f32], g: usize) -> Vec<f32> {
        data.chunks_exact(self.groups).map(|row| row[g]).collect()
    }
}

/// Rows `idx` of `x` (`[_, width]`, row-major), in that order: `[idx.len(), width]` (a
/// minibatch's samples, or the states one teacher labels).
pub fn gather_rows(x: &[f32], width: usize, idx: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(idx.len() * width);
    for &i in idx {
        out.extend_from_slice(&x[i * width..(i + 1) * width]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_lays_out_time_major_and_columns_split() {
        let mut s = RolloutStorage::new(2, 2, 1, 1, 1, 2);
        for t in 0..2 {
            let v = t as f32;
            s.push(&Transition {
                obs: &[v, v + 0.5],
                critic_obs: &[0.0, 0.0],
                actions: &[0.0, 0.0],
                action_mean: &[0.0, 0.0],
                log_probs: &[0.0, 0.0],
                rewards: &[1.0 + v, 2.0 + v, 3.0 + v, 4.0 + v],
                values: &[0.0; 4],
                terminated: &[false, t == 1],
                truncated: &[false, false],
            });
        }
        assert!(s.is_full());
        assert_eq!(s.obs, vec![0.0, 0.5, 1.0, 1.5]);
        // rewards [T=2, N=2, G=2]; group 1 column: [2, 4, 3, 5].
        assert_eq!(s.group_column(&s.rewards, 1), vec![2.0, 4.0, 3.0, 5.0]);
        assert_eq!(s.terminated, vec![false, false, false, true]);
    }
}
