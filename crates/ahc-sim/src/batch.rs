//! N robots stepped in parallel over a thread pool. Each env owns its `MjData` (and may own a
//! model copy); envs never share mutable state, so results do not depend on the thread count.
//! With one thread the envs are stepped on the calling thread: handing each step to a pool
//! worker and waking it costs as much as a physics step on a virtual machine.
//!
//! # Shapes
//! - actions: `[num_envs * 20]` f32, row-major `[env][joint]`, paper joint order.
//! - states: one [`RobotState`] per env.

use rayon::prelude::*;

use crate::config::SimConfig;
use crate::divergence::DivergenceEvent;
use crate::error::SimError;
use crate::model::G1Model;
use crate::robot::NUM_JOINTS;
use crate::robot_sim::RobotSim;
use crate::state::{ResetState, RobotState};

/// A batch of simulated G1s.
pub struct BatchSim {
    g1: G1Model,
    cfg: SimConfig,
    envs: Vec<RobotSim>,
    /// None for one thread (step inline).
    pool: Option<rayon::ThreadPool>,
    steps: u64,
    events: Vec<DivergenceEvent>,
    total_divergences: u64,
}

impl BatchSim {
    /// `num_envs` robots standing at `origins` (one per env, world frame [m]; the world origin
    /// for all when empty), stepped by `threads` threads (0 = one per core).
    pub fn new(
        g1: G1Model,
        cfg: SimConfig,
        num_envs: usize,
        origins: &[[f64; 3]],
        threads: usize,
    ) -> Result<Self, SimError> {
        cfg.validate()?;
        if num_envs == 0 {
            return Err(SimError::Argument("num_envs must be >= 1".into()));
        }
        if !origins.is_empty() && origins.len() != num_envs {
            return Err(SimError::Argument(format!(
                "{} origins given for {num_envs} envs",
                origins.len()
            )));
        }
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            threads
        };
        let pool = if threads == 1 {
            None
        } else {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("ahc-sim-{i}"))
                    .build()
                    .map_err(|e| {
                        SimError::Argument(format!("cannot start {threads} threads: {e}"))
                    })?,
            )
        };
        let mut sim = Self {
            g1,
            cfg,
            envs: Vec::new(),
            pool,
            steps: 0,
            events: Vec::new(),
            total_divergences: 0,
        };
        let (g1, cfg) = (&sim.g1, &sim.cfg);
        let make = |i: usize| RobotSim::new(g1, cfg, origins.get(i).copied().unwrap_or([0.0; 3]));
        sim.envs = match &sim.pool {
            Some(pool) => pool.install(|| (0..num_envs).into_par_iter().map(make).collect()),
            None => (0..num_envs).map(make).collect(),
        };
        Ok(sim)
    }

    /// Calls `f(env index, env)` for every env: in the pool, or on this thread without one.
    fn for_each_env(&mut self, f: impl Fn(usize, &mut RobotSim) + Send + Sync) {
        match &self.pool {
            Some(pool) => pool.install(|| {
                self.envs
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(i, e)| f(i, e))
            }),
            None => self.envs.iter_mut().enumerate().for_each(|(i, e)| f(i, e)),
        }
    }

    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    pub fn model(&self) -> &G1Model {
        &self.g1
    }

    /// Policy steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One policy step for every env. `actions` is `[num_envs * 20]` (see the module doc).
    pub fn step(&mut self, actions: &[f32]) -> Result<(), SimError> {
        let n = self.envs.len();
        if actions.len() != n * NUM_JOINTS {
            return Err(SimError::Argument(format!(
                "actions has {} values, expected num_envs * 20 = {}",
                actions.len(),
                n * NUM_JOINTS
            )));
        }
        self.for_each_env(|i, env| {
            env.step(&actions[i * NUM_JOINTS..(i + 1) * NUM_JOINTS]);
        });
        self.steps += 1;
        self.collect_events();
        Ok(())
    }

    /// Like [`Self::step`] with joint targets [rad], `[num_envs][20]`.
    pub fn step_targets(&mut self, targets: &[[f64; NUM_JOINTS]]) -> Result<(), SimError> {
        if targets.len() != self.envs.len() {
            return Err(SimError::Argument(format!(
                "{} targets for {} envs",
                targets.len(),
                self.envs.len()
            )));
        }
        self.for_each_env(|i, env| {
            env.step_targets(&targets[i]);
        });
        self.steps += 1;
        self.collect_events();
        Ok(())
    }

    fn collect_events(&mut self) {
        self.events.clear();
        for (i, env) in self.envs.iter().enumerate() {
            if let Some(reason) = &env.last_divergence {
                self.events.push(DivergenceEvent {
                    env: i,
                    step: self.steps,
                    time: env.state().time,
                    reason: reason.clone(),
                });
            }
        }
        self.total_divergences += self.events.len() as u64;
    }

    /// Divergences of the last step (each of those envs has been reset).
    pub fn divergences(&self) -> &[DivergenceEvent] {
        &self.events
    }

    /// Divergences since the batch was built.
    pub fn total_divergences(&self) -> u64 {
        self.total_divergences
    }

    /// Resets env `i` to `state` (and makes it the state used after a divergence).
    pub fn reset(&mut self, i: usize, state: ResetState) {
        self.envs[i].reset(&state);
        self.envs[i].set_reset_state(state);
    }

    /// Resets every env to its reset state, in parallel.
    pub fn reset_all(&mut self) {
        self.for_each_env(|_, env| {
            let r = env.reset_state().clone();
            env.reset(&r);
        });
    }

    pub fn state(&self, i: usize) -> &RobotState {
        self.envs[i].state()
    }

    pub fn states(&self) -> impl ExactSizeIterator<Item = &RobotState> {
        self.envs.iter().map(|e| e.state())
    }

    pub fn env(&self, i: usize) -> &RobotSim {
        &self.envs[i]
    }

    pub fn env_mut(&mut self, i: usize) -> &mut RobotSim {
        &mut self.envs[i]
    }

    /// All envs, for code that steps them itself.
    pub fn envs_mut(&mut self) -> &mut [RobotSim] {
        &mut self.envs
    }
}
