//! A fine-tuning task's environment: the AMP-wrapped task, with its reward groups either kept
//! (one critic each) or summed with weights into one column (the shared-critic ablation, where
//! one critic serves both tasks and so both must give it one reward).

use crate::error::{Result, TrainError};
use ahc_rl::env::VecEnvironment;

use crate::amp::AmpEnv;

pub struct TaskEnv {
    pub amp_env: AmpEnv,
    /// Group weights when summing, None to keep the groups.
    sum: Option<Vec<f32>>,
    summed: Vec<f32>,
}

impl TaskEnv {
    pub fn new(amp_env: AmpEnv, sum: Option<Vec<f32>>) -> Result<Self> {
        let g = amp_env.group_names().len();
        if let Some(w) = &sum
            && w.len() != g
        {
            return Err(TrainError::Shape(format!(
                "{} weights for {g} reward groups ({})",
                w.len(),
                amp_env.group_names().join(", ")
            )));
        }
        let mut e = Self {
            amp_env,
            sum,
            summed: Vec::new(),
        };
        e.refresh();
        Ok(e)
    }

    fn refresh(&mut self) {
        if let Some(w) = &self.sum {
            let g = w.len();
            self.summed = self
                .amp_env
                .rewards()
                .chunks_exact(g)
                .map(|r| r.iter().zip(w).map(|(a, b)| a * b).sum())
                .collect();
        }
    }
}

impl VecEnvironment for TaskEnv {
    fn num_envs(&self) -> usize {
        self.amp_env.num_envs()
    }
    fn actor_obs_dim(&self) -> usize {
        self.amp_env.actor_obs_dim()
    }
    fn critic_obs_dim(&self) -> usize {
        self.amp_env.critic_obs_dim()
    }
    fn action_dim(&self) -> usize {
        self.amp_env.action_dim()
    }
    fn group_names(&self) -> Vec<String> {
        match self.sum {
            Some(_) => vec!["total".into()],
            None => self.amp_env.group_names(),
        }
    }
    fn reset(&mut self) {
        self.amp_env.reset();
        self.refresh();
    }
    fn step(&mut self, actions: &[f32]) -> std::result::Result<(), String> {
        self.amp_env.step(actions)?;
        self.refresh();
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        self.amp_env.actor_obs()
    }
    fn critic_obs(&self) -> &[f32] {
        self.amp_env.critic_obs()
    }
    fn rewards(&self) -> &[f32] {
        match self.sum {
            Some(_) => &self.summed,
            None => self.amp_env.rewards(),
        }
    }
    fn terminated(&self) -> &[bool] {
        self.amp_env.terminated()
    }
    fn truncated(&self) -> &[bool] {
        self.amp_env.truncated()
    }
}
