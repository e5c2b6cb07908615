//! The G1 tasks as a [`VecEnvironment`] for the stage-1 teachers: the actor sees the 10-step
//! proprioception history, the current proprioception and the privileged observation; the
//! critics see the proprioception and the privileged observation.
//!
//! # Shapes
//! - actor obs: `[N, H*69 + 69 + 51]` = history (oldest first) ++ proprioception ++ privileged
//! - critic obs: `[N, 69 + 51]`

use ahc_env::VecEnv;

use ahc_rl::env::VecEnvironment;
use ahc_robot::rows::write_rows;

/// A `VecEnv` seen by a privileged teacher.
pub struct TeacherEnv {
    pub env: VecEnv,
    actor_obs: Vec<f32>,
    critic_obs: Vec<f32>,
}

impl TeacherEnv {
    pub fn new(env: VecEnv) -> Self {
        let n = env.num_envs();
        let (h, d, p) = (env.history_len(), env.obs_dim(), env.privileged_dim());
        let mut s = Self {
            env,
            actor_obs: vec![0.0; n * (h * d + d + p)],
            critic_obs: vec![0.0; n * (d + p)],
        };
        s.gather();
        s
    }

    /// Puts back a saved env state ([`VecEnv::snapshot`]) and gathers its observations.
    pub fn restore(&mut self, s: ahc_env::vec_env::EnvSnapshot) -> Result<(), String> {
        self.env.restore(s).map_err(|e| e.to_string())?;
        self.gather();
        Ok(())
    }

    /// Length of the history part of the actor observation.
    pub fn history_dim(&self) -> usize {
        self.env.history_len() * self.env.obs_dim()
    }

    fn gather(&mut self) {
        let n = self.env.num_envs();
        write_actor_rows(
            &self.env.history,
            &self.env.obs,
            &self.env.privileged,
            n,
            &mut self.actor_obs,
        );
        let (obs, privileged) = (&self.env.obs, &self.env.privileged);
        write_rows(&[obs, privileged], n, &mut self.critic_obs);
    }
}

/// The teacher's actor rows `[n, H*D + D + P]` (history ++ proprioception ++ privileged) from
/// an env's `history [n, H*D]`, `obs [n, D]` and `privileged [n, P]`, written into `out`
/// (resized to fit).
pub fn write_actor_rows(
    history: &[f32],
    obs: &[f32],
    privileged: &[f32],
    n: usize,
    out: &mut Vec<f32>,
) {
    write_rows(&[history, obs, privileged], n, out);
}

impl VecEnvironment for TeacherEnv {
    fn num_envs(&self) -> usize {
        self.env.num_envs()
    }
    fn actor_obs_dim(&self) -> usize {
        self.history_dim() + self.env.obs_dim() + self.env.privileged_dim()
    }
    fn critic_obs_dim(&self) -> usize {
        self.env.obs_dim() + self.env.privileged_dim()
    }
    fn action_dim(&self) -> usize {
        ahc_sim::NUM_JOINTS
    }
    fn group_names(&self) -> Vec<String> {
        self.env
            .group_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }
    fn reset(&mut self) {
        self.env.reset_all();
        self.gather();
    }
    fn step(&mut self, actions: &[f32]) -> Result<(), String> {
        self.env.step(actions).map_err(|e| e.to_string())?;
        self.gather();
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        &self.actor_obs
    }
    fn critic_obs(&self) -> &[f32] {
        &self.critic_obs
    }
    fn rewards(&self) -> &[f32] {
        &self.env.rewards
    }
    fn terminated(&self) -> &[bool] {
        &self.env.terminated
    }
    fn truncated(&self) -> &[bool] {
        &self.env.truncated
    }
    fn mirror(&self) -> Option<ahc_rl::mirror::Mirror> {
        use ahc_env::mirror::{action_mirror, rows_mirror};
        Some(ahc_rl::mirror::Mirror {
            actor_obs: rows_mirror(self.env.history_len() + 1, true),
            critic_obs: rows_mirror(1, true),
            actions: action_mirror(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ahc_env::EnvConfig;

    #[test]
    fn layout_of_actor_and_critic_observations() {
        let env = VecEnv::new(EnvConfig::recover(), 2, 1, 0).unwrap();
        let t = TeacherEnv::new(env);
        assert_eq!(t.actor_obs_dim(), 10 * 69 + 69 + 51);
        assert_eq!(t.critic_obs_dim(), 69 + 51);
        assert_eq!(
            t.group_names(),
            ["task", "style", "regularization", "post_task"]
        );
        let a = t.actor_obs_dim();
        // Env 1's current proprioception sits right after its history, and equals the env's obs.
        let row = &t.actor_obs()[a..2 * a];
        assert_eq!(&row[690..759], &t.env.obs[69..138]);
        assert_eq!(&row[759..], &t.env.privileged[51..102]);
        assert_eq!(&t.critic_obs()[120..189], &t.env.obs[69..138]);
    }

    /// The mirror maps against MuJoCo: two G1s start in the (mirror-symmetric) default pose
    /// on the plane, no randomization, no noise, zero command; robot 1 gets the mirror image
    /// of robot 0's actions. Each of robot 1's actor and critic rows must then be the mirror
    /// image of robot 0's: a wrong partner, a wrong sign or a wrong slot breaks it. Measured:
    /// the rows agree to 3e-4 after one and two policy steps and 5e-3 after three, where a row
    /// differs from its own image by 1.4-1.6; later the two motions drift apart (0.08 after
    /// nine steps: the model's left and right links are not exact mirror images and contacts
    /// are solved in their own order), so the check stops at three.
    #[test]
    fn mirrored_actions_give_mirrored_observations() {
        let mut cfg = EnvConfig::for_task(ahc_env::TaskKind::Walk);
        cfg.randomization.set_all(false);
        cfg.obs_noise.enabled = false;
        cfg.command = ahc_env::command::CommandConfig::zero();
        cfg.random_initial_episode_length = false;
        let mut t = TeacherEnv::new(VecEnv::new(cfg, 2, 1, 3).unwrap());
        let m = t.mirror().unwrap();
        m.validate(t.actor_obs_dim(), t.critic_obs_dim(), t.action_dim())
            .unwrap();
        let image = |map: &ahc_rl::mirror::Entries, row: &[f32]| -> Vec<f32> {
            map.iter().map(|&(j, s)| s * row[j]).collect()
        };
        let gap = |x: &[f32], y: &[f32]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0f32, f32::max)
        };
        let (a, ad, cd) = (t.action_dim(), t.actor_obs_dim(), t.critic_obs_dim());
        for step in 0..3 {
            // An asymmetric motion: every joint on its own phase.
            let mine: Vec<f32> = (0..a)
                .map(|k| 0.8 * (0.3 * step as f32 + k as f32).sin())
                .collect();
            let mut actions = mine.clone();
            actions.extend(image(&m.actions, &mine));
            t.step(&actions).unwrap();
            let (a0, a1) = (&t.actor_obs()[..ad], &t.actor_obs()[ad..2 * ad]);
            let (c0, c1) = (&t.critic_obs()[..cd], &t.critic_obs()[cd..2 * cd]);
            assert!(
                gap(a0, &image(&m.actor_obs, a0)) > 1.0,
                "the motion is asymmetric, so the test can tell a mirror from the identity"
            );
            let (ga, gc) = (
                gap(a1, &image(&m.actor_obs, a0)),
                gap(c1, &image(&m.critic_obs, c0)),
            );
            assert!(
                ga < 1e-2 && gc < 1e-2,
                "step {step}: actor rows differ from the mirror image by {ga}, critic rows by {gc}"
            );
        }
    }
}
