//! The environment interface the trainers program against. The G1 tasks implement it through
//! ahc-train's `TeacherEnv` (the adaptor over `ahc_env::VecEnv` that decides what the actor and
//! the critics see); a user task implements it directly (see `examples/point_mass/`).
//!
//! # Shapes (row-major f32, `N = num_envs`)
//! - `actor_obs`: `[N, actor_obs_dim]`, `critic_obs`: `[N, critic_obs_dim]`
//! - actions: `[N, action_dim]`
//! - `rewards`: `[N, num_groups]` (one column per reward group; one critic each)
//! - `terminated`, `truncated`: `[N]`: failure vs time-out, never a bare "done"
//!
//! After `step`, envs whose episode ended have been reset and their observations are the new
//! episode's first ones.

/// A batch of environments.
pub trait VecEnvironment {
    fn num_envs(&self) -> usize;
    fn actor_obs_dim(&self) -> usize;
    fn critic_obs_dim(&self) -> usize;
    fn action_dim(&self) -> usize;
    /// Reward groups (critics).
    fn group_names(&self) -> Vec<String>;
    /// New episodes everywhere.
    fn reset(&mut self);
    /// One step of every env.
    fn step(&mut self, actions: &[f32]) -> Result<(), String>;
    fn actor_obs(&self) -> &[f32];
    fn critic_obs(&self) -> &[f32];
    fn rewards(&self) -> &[f32];
    fn terminated(&self) -> &[bool];
    fn truncated(&self) -> &[bool];
    /// The left-right mirror maps of the actor rows, critic rows and actions, for
    /// `ppo.symmetry` ([`crate::mirror`]); `None` (the default): the task has none.
    fn mirror(&self) -> Option<crate::mirror::Mirror> {
        None
    }
}
