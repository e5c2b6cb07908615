//! The vectorized environment the RL code programs against.
//!
//! # Shapes (row-major, f32)
//! - `obs`: `[num_envs, 69]` proprioception (see `obs.rs`), after auto-reset.
//! - `history`: `[num_envs, history_len, 69]`, oldest first, the last entry equal to `obs`.
//! - `privileged`: `[num_envs, 51]`.
//! - `rewards`: `[num_envs, num_groups]`, one column per reward group (walk: 1; recover: task,
//!   style, regularization, post-task).
//! - `terminated`, `truncated`: `[num_envs]`, kept apart: time-outs are truncations (bootstrap
//!   the value), falls, limit violations and divergences are terminations (do not).
//!
//! Envs that end an episode are reset inside `step`; the observations returned are the new
//! episode's first ones (rsl_rl's convention: the value at a time-out is bootstrapped from the
//! next observation). Finished episodes are summarized by [`VecEnv::drain_episodes`].
//!
//! The eval scene (`SceneKind::Eval`) is the exception: an env runs one episode. When it ends
//! (or [`VecEnv::halt`] ends it) the env is halted: no longer stepped (its actions are ignored),
//! its outputs and flags stay those of its last step, until [`VecEnv::reset_all`].

use std::collections::BTreeMap;
use std::sync::Arc;

use ahc_motion::{Posture, stand_up};
use ahc_sim::ResetState;
use ahc_sim::{Ground, NUM_JOINTS, build_g1};
use ahc_terrain::{
    EVAL_KINDS, LevelMove, Patch, Terrain, TerrainCurriculum, build_eval, build_grid,
    legged_gym_move,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::{EnvConfig, ForceRule, ReplaySource, SceneKind, TaskKind};
use crate::context::RobotInfo;
use crate::error::EnvError;
use crate::level_curriculum::LevelWindow;
use crate::obs::{PRIVILEGED_DIM, PROPRIO_DIM};
use crate::slot::{
    EpisodeEnd, Failure, FinishedEpisode, Levels, Shared, Slot, SlotSnapshot, Start,
};
use crate::term_set::TermSet;

/// Means over the episodes that finished since the last drain.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeStats {
    pub count: usize,
    /// Mean episode sum of each term, by term name.
    pub term_means: BTreeMap<String, f64>,
    /// Mean episode sum of each group, by group name.
    pub group_means: BTreeMap<String, f64>,
    pub mean_length: f64,
    pub time_outs: usize,
    /// Failed episodes by the termination that ended them ([`Failure::name`]).
    pub failures_by_reason: BTreeMap<&'static str, usize>,
    pub failures: usize,
    pub divergences: usize,
    pub mean_final_head_height: f64,
    pub mean_distance: f64,
    /// What the simulator reported for the diverged episodes (each env was reset).
    pub divergence_reasons: Vec<String>,
    /// Share of episodes that ran to the time-out with the head above 1 m (the recovery task's
    /// head-height target): stood up and held it.
    pub stood_share: f64,
    /// Episodes that had no upward force (the force curriculum's at 0 N for their env).
    pub unassisted: usize,
    /// Share of `unassisted` episodes that stood (as `stood_share`): what the recovery teacher
    /// does on its own; None when there were none.
    pub unassisted_stood_share: Option<f64>,
    /// Recover: share of episodes that succeeded by the evaluation's rule
    /// ([`FinishedEpisode::recovered`]: up at the time-out, no fall from standing on the way).
    pub recovered_share: f64,
    /// Recover: mean falls from standing per episode.
    pub mean_falls_after_standing: f64,
    /// Recover: the fallen starts that lay prone (the rest of `count` lay supine, but for
    /// episodes resumed from a run state that did not record it).
    pub prone_starts: usize,
    /// Recover: share of the prone fallen starts that recovered (as `recovered_share`); None
    /// when there were none.
    pub prone_recovered_share: Option<f64>,
    /// Recover: the same for the supine fallen starts.
    pub supine_recovered_share: Option<f64>,
    /// First episodes cut short by `random_initial_episode_length`, left out of every
    /// statistic above (`count` included).
    pub shortened: usize,
    /// Recover: episodes that started standing (`recover.standing_start_share`), left out of
    /// every statistic above (`count` included).
    pub standing_starts: usize,
    /// Share of `standing_starts` still up at the time-out without a fall on the way
    /// ([`FinishedEpisode::recovered`]); None when none ended.
    pub standing_start_kept_share: Option<f64>,
    /// Mean time the `standing_starts` stayed up before their first fall (the whole episode
    /// without one) [s]; None when none ended.
    pub standing_start_seconds_up: Option<f64>,
    /// Recover: episodes that started in a stand-up clip's pose (`recover.clip_start_share`),
    /// left out of the recovery statistics like the standing starts.
    pub clip_starts: usize,
    /// Share of `clip_starts` that recovered ([`FinishedEpisode::recovered`]: up at the
    /// time-out, no fall from standing on the way); None when there were none.
    pub clip_start_recovered_share: Option<f64>,
    /// Recover: episodes that started in a state of the env's own earlier fallen-start episode
    /// (`recover.replay_start_share`), left out like the clip starts.
    pub replay_starts: usize,
    /// Share of `replay_starts` that recovered; None when there were none.
    pub replay_start_recovered_share: Option<f64>,
    /// Recover, `recover.replay_start_source = "recovered"`: states in the pool the replay
    /// starts draw from, at the time of the summary (0 with the source `own`).
    pub replay_pool: usize,
}

impl EpisodeStats {
    /// `v`, a mean over the episodes that ended, or NaN when none ended (recovery episodes
    /// end together every 500 steps): metrics charts leave a gap instead of dropping to 0.
    pub fn if_ended(&self, v: f64) -> f64 {
        if self.count > 0 { v } else { f64::NAN }
    }
}

/// The curricula's state, saved with a checkpoint so that a resumed run goes on where it
/// stopped instead of starting over with the full force or the narrow ranges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurriculumState {
    /// Share of each randomization range drawn from, in [0, 1].
    pub randomization_level: f64,
    /// The force curriculum's upward force [N], mean over the envs (what the metrics log).
    pub lift_force: f64,
    /// Each env's upward force [N] (`[num_envs]`; HoST keeps one per env). Empty in files
    /// written before forces were per env: `lift_force` then applies to every env.
    #[serde(default)]
    pub lift_forces: Vec<f64>,
    /// The action scale [rad per unit action], mean over the envs: what a policy of this
    /// checkpoint expects (`sim.action_scale` unless HoST's action bound moved it). None in
    /// files written before the bound.
    #[serde(default)]
    pub action_scale: Option<f64>,
    /// Each env's action scale (`[num_envs]`); empty in files written before the bound
    /// (every env then keeps `sim.action_scale`).
    #[serde(default)]
    pub action_scales: Vec<f64>,
    /// The clip starts' phase level ([`ClipCurriculum`]); None when that curriculum is off
    /// and in files written before it.
    ///
    /// [`ClipCurriculum`]: crate::config::ClipCurriculum
    #[serde(default)]
    pub clip_phase_level: Option<f64>,
}

/// Everything of a [`VecEnv`] that changes while it runs, taken between steps with no
/// finished episode pending ([`VecEnv::snapshot`]): each env's sim, RNG and episode, and the
/// curricula. A run restored from it continues bit for bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvSnapshot {
    slots: Vec<SlotSnapshot>,
    terrain: Option<TerrainCurriculum>,
    randomization_level: f64,
    window: (usize, usize),
    steps: u64,
    /// The clip curriculum's level and window (None in states written before it, or by a run
    /// with the curriculum off).
    #[serde(default)]
    clip_phase: Option<LevelWindow>,
    /// The recovered episodes' states of `recover.replay_start_source = "recovered"`, oldest
    /// first (empty in states written before it).
    #[serde(default)]
    replay_pool: Vec<ResetState>,
}

/// N environments of one task.
pub struct VecEnv {
    shared: Shared,
    slots: Vec<Slot>,
    pool: Option<rayon::ThreadPool>,
    curriculum: Option<TerrainCurriculum>,
    /// The eval scene's patch.
    eval_patch: Option<Patch>,
    pub obs: Vec<f32>,
    pub history: Vec<f32>,
    pub privileged: Vec<f32>,
    pub rewards: Vec<f32>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    finished: Vec<FinishedEpisode>,
    /// The randomization curriculum's level and window.
    randomization: LevelWindow,
    /// The clip starts' phase curriculum's level and window (level 1 when it is off).
    clip_phase: LevelWindow,
    steps: u64,
    /// The force curriculum's starting force [N] (0 without it): the cap of
    /// [`ForceRule::Recovered`] and [`ForceRule::Reached`].
    initial_lift_force: f64,
    /// Recover, `recover.replay_start_source = "recovered"`: one state of each recovered
    /// fallen or replay start (base relative to its env's origin), at most
    /// `recover.replay_pool_size`, oldest first (the first to go once full).
    replay_pool: Vec<ResetState>,
}

impl VecEnv {
    /// Builds `num_envs` envs of `cfg.task`, stepped by `threads` threads (0 = one per core).
    pub fn new(
        cfg: EnvConfig,
        num_envs: usize,
        threads: usize,
        seed: u64,
    ) -> Result<Self, EnvError> {
        cfg.validate()?;
        if num_envs == 0 {
            return Err(EnvError::Argument("num_envs must be >= 1".into()));
        }
        let terms = TermSet::build(&cfg)?;
        let mut eval_patch = None;
        let (g1, terrain, curriculum) = match cfg.scene {
            SceneKind::Plane => (build_g1(&cfg.sim, Ground::Plane)?, None, None),
            SceneKind::Eval => {
                let e = cfg
                    .eval
                    .as_ref()
                    .expect("validated: the eval scene has its config");
                let t = build_eval(&e.terrain, e.task, seed)?;
                let patch = t
                    .patches
                    .iter()
                    .find(|p| p.kind == e.patch)
                    .ok_or_else(|| {
                        EnvError::config(
                            "eval.patch",
                            e.patch,
                            &format!("is not one of the evaluation patches {EVAL_KINDS:?}"),
                        )
                    })?;
                eval_patch = Some(patch.clone());
                let g1 = build_g1(&cfg.sim, Ground::Terrain(&t.field))?;
                (g1, Some(Arc::new(t)), None)
            }
            SceneKind::Grid => {
                let t = build_grid(&cfg.terrain, seed)?;
                let g1 = build_g1(&cfg.sim, Ground::Terrain(&t.field))?;
                let cur = TerrainCurriculum::new(
                    num_envs,
                    t.levels,
                    t.columns,
                    4.min(t.levels - 1),
                    seed,
                )?;
                (g1, Some(Arc::new(t)), Some(cur))
            }
        };
        let body = |name: &String| {
            g1.layout.body(name).ok_or_else(|| {
                EnvError::config("walk body list", name, "is not a body of the 20-DoF G1")
            })
        };
        let terminate_bodies = cfg
            .walk
            .terminate_contacts
            .iter()
            .map(body)
            .collect::<Result<_, _>>()?;
        let collision_bodies = cfg
            .walk
            .collision_bodies
            .iter()
            .map(body)
            .collect::<Result<_, _>>()?;
        let robot = RobotInfo::new(
            cfg.sim.default_q(),
            g1.layout.range,
            cfg.soft_limit_factor,
            g1.layout.mass,
        );
        let lift_force = if cfg.task == TaskKind::Recover && cfg.recover.force_curriculum.enabled {
            cfg.recover.force_curriculum.initial_force(g1.layout.mass)
        } else {
            0.0
        };
        let levels = Levels::start(&cfg);
        let stand_ups =
            (cfg.task == TaskKind::Recover && cfg.recover.clip_start_share > 0.0).then(|| {
                let hz = 1.0 / cfg.sim.policy_dt();
                [Posture::Supine, Posture::Prone].map(|p| stand_up(p, hz))
            });
        let history_len = cfg.history_len;
        let ng = terms.groups.len();
        let shared = Shared {
            cfg,
            g1,
            robot,
            terms,
            terrain,
            terminate_bodies,
            collision_bodies,
            seed,
            stand_ups,
        };
        let pool = match if threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            threads
        } {
            1 => None,
            n => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .thread_name(|i| format!("ahc-env-{i}"))
                    .build()
                    .map_err(|e| EnvError::Argument(format!("cannot start {n} threads: {e}")))?,
            ),
        };
        let origin = |i: usize| -> [f64; 3] {
            match (&curriculum, &shared.terrain, &eval_patch) {
                (Some(c), Some(t), _) => t.env_origin(c.level(i), c.column(i)).map(f64::from),
                (_, _, Some(p)) => p.start().map(f64::from),
                _ => [0.0; 3],
            }
        };
        let make = |i: usize| {
            let mut slot = Slot::new(i, &shared, origin(i));
            slot.lift_force = lift_force;
            slot
        };
        let slots = match &pool {
            Some(p) => p.install(|| (0..num_envs).into_par_iter().map(make).collect()),
            None => (0..num_envs).map(make).collect(),
        };
        let mut env = Self {
            shared,
            slots,
            pool,
            curriculum,
            eval_patch,
            obs: vec![0.0; num_envs * PROPRIO_DIM],
            history: vec![0.0; num_envs * history_len * PROPRIO_DIM],
            privileged: vec![0.0; num_envs * PRIVILEGED_DIM],
            rewards: vec![0.0; num_envs * ng],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            finished: Vec::new(),
            randomization: LevelWindow::new(levels.randomization),
            clip_phase: LevelWindow::new(levels.clip_phase),
            steps: 0,
            initial_lift_force: lift_force,
            replay_pool: Vec::new(),
        };
        env.gather();
        Ok(env)
    }

    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }

    pub fn config(&self) -> &EnvConfig {
        &self.shared.cfg
    }

    pub fn obs_dim(&self) -> usize {
        PROPRIO_DIM
    }

    pub fn privileged_dim(&self) -> usize {
        PRIVILEGED_DIM
    }

    pub fn history_len(&self) -> usize {
        self.shared.cfg.history_len
    }

    pub fn num_groups(&self) -> usize {
        self.shared.terms.groups.len()
    }

    pub fn group_names(&self) -> Vec<&'static str> {
        self.shared.terms.groups.iter().map(|g| g.name()).collect()
    }

    /// Each group's weight in the multi-critic advantage, in `group_names` order: the recovery
    /// task's `recover.group_weights` (1 for a group it does not name), 1 for the walk task's
    /// one group. The one place the weights come from (`--set env.recover.group_weights.task=...`
    /// reaches training through it).
    pub fn group_weights(&self) -> Vec<f32> {
        let cfg = &self.shared.cfg;
        self.group_names()
            .iter()
            .map(|g| match cfg.task {
                TaskKind::Recover => *cfg.recover.group_weights.get(*g).unwrap_or(&1.0) as f32,
                TaskKind::Walk => 1.0,
            })
            .collect()
    }

    /// Active terms: (name, scale, group name).
    pub fn terms(&self) -> Vec<(&'static str, f64, &'static str)> {
        self.shared
            .terms
            .entries
            .iter()
            .map(|e| (e.term.name(), e.scale, e.group.name()))
            .collect()
    }

    /// Policy steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The slots, read-only (tests, evaluation).
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// The env `i`, for scripted tests and evaluations: [`Slot::place`] teleports its robot.
    pub fn slot_mut(&mut self, i: usize) -> Option<&mut Slot> {
        self.slots.get_mut(i)
    }

    /// Puts env `i`'s robot into `state` now (a teleport for tests and scripted evaluations;
    /// the episode goes on). Errors when `i` is out of range.
    pub fn place(&mut self, i: usize, state: &ResetState) -> Result<(), EnvError> {
        let n = self.slots.len();
        let slot = self
            .slots
            .get_mut(i)
            .ok_or_else(|| EnvError::Argument(format!("env {i} does not exist ({n} envs)")))?;
        slot.place(state);
        Ok(())
    }

    /// Base height above the ground under the base [m], per env (plane: base z).
    pub fn base_heights(&self) -> Vec<f32> {
        self.slots
            .iter()
            .map(|s| s.base_height(&self.shared) as f32)
            .collect()
    }

    /// Head height above the ground under the base [m], per env (the recover task's measure).
    pub fn head_heights(&self) -> Vec<f32> {
        self.slots
            .iter()
            .map(|s| s.head_height(&self.shared) as f32)
            .collect()
    }

    /// Ground height at world `(x, y)` [m] (0 on the plane).
    pub fn ground_height(&self, x: f64, y: f64) -> f64 {
        self.shared.ground(x, y)
    }

    /// The terrain (grid and eval scenes).
    pub fn terrain(&self) -> Option<&Terrain> {
        self.shared.terrain.as_deref()
    }

    /// The patch every env starts on (eval scene).
    pub fn eval_patch(&self) -> Option<&Patch> {
        self.eval_patch.as_ref()
    }

    /// Eval scene: whether env `i` is halted (its one episode is over); false for other scenes
    /// and out-of-range `i`.
    pub fn is_halted(&self, i: usize) -> bool {
        self.slots.get(i).is_some_and(|s| s.halted)
    }

    /// Eval scene: ends env `i`'s episode now (the evaluation decided it); the env is no
    /// longer stepped and no episode is recorded for it. Errors outside the eval scene or
    /// when `i` is out of range.
    pub fn halt(&mut self, i: usize) -> Result<(), EnvError> {
        if self.shared.cfg.scene != SceneKind::Eval {
            return Err(EnvError::Argument(
                "halt is for the eval scene (other scenes reset their envs)".into(),
            ));
        }
        let n = self.slots.len();
        let slot = self
            .slots
            .get_mut(i)
            .ok_or_else(|| EnvError::Argument(format!("env {i} does not exist ({n} envs)")))?;
        slot.halted = true;
        Ok(())
    }

    /// The force curriculum's upward force [N], mean over the envs (each env has its own).
    pub fn lift_force(&self) -> f64 {
        self.slots.iter().map(|s| s.lift_force).sum::<f64>() / self.slots.len() as f64
    }

    /// Mean terrain level (grid scene).
    pub fn mean_level(&self) -> Option<f32> {
        self.curriculum.as_ref().map(|c| c.mean_level())
    }

    /// One policy step of every env; `actions` is `[num_envs, 20]`.
    pub fn step(&mut self, actions: &[f32]) -> Result<(), EnvError> {
        let n = self.slots.len();
        if actions.len() != n * NUM_JOINTS {
            return Err(EnvError::Argument(format!(
                "actions has {} values, expected num_envs * 20 = {}",
                actions.len(),
                n * NUM_JOINTS
            )));
        }
        let sh = &self.shared;
        let step = |s: &mut Slot| {
            if s.halted {
                return;
            }
            s.step(
                sh,
                &actions[s.index * NUM_JOINTS..(s.index + 1) * NUM_JOINTS],
            );
        };
        match &self.pool {
            Some(p) => p.install(|| self.slots.par_iter_mut().for_each(step)),
            None => self.slots.iter_mut().for_each(step),
        }
        self.steps += 1;
        self.reset_finished();
        self.gather();
        Ok(())
    }

    /// Resets every env (new episodes).
    pub fn reset_all(&mut self) {
        let (sh, level) = (&self.shared, self.levels());
        match &self.pool {
            Some(p) => p.install(|| self.slots.par_iter_mut().for_each(|s| s.reset(sh, level))),
            None => self.slots.iter_mut().for_each(|s| s.reset(sh, level)),
        }
        self.gather();
    }

    /// Curriculum moves, force-curriculum update and resets of the envs whose episode ended.
    fn reset_finished(&mut self) {
        let done: Vec<usize> = self
            .slots
            .iter()
            .filter(|s| s.finished.is_some())
            .map(|s| s.index)
            .collect();
        if done.is_empty() {
            return;
        }
        let cfg = &self.shared.cfg;
        if cfg.scene == SceneKind::Eval {
            // One episode per env: record it and halt the env instead of resetting it.
            for &i in &done {
                let slot = &mut self.slots[i];
                if !slot.halted {
                    slot.halted = true;
                    self.finished.push(slot.finished.clone().expect("done"));
                }
            }
            return;
        }
        // The episodes the curricula judge: not the standing starts (no recovery to judge).
        let judged: Vec<usize> = done
            .iter()
            .copied()
            .filter(|&i| self.slots[i].finished.as_ref().expect("done").start == Start::Fallen)
            .collect();
        if let (Some(cur), Some(t)) = (&mut self.curriculum, &self.shared.terrain) {
            for &i in &judged {
                let ep = self.slots[i].finished.as_ref().expect("done");
                if ep.shortened {
                    continue; // cut short by design: says nothing about the level
                }
                let mv = match cfg.task {
                    TaskKind::Walk => {
                        let c = self.slots[i].command;
                        let commanded =
                            (c[0] * c[0] + c[1] * c[1]).sqrt() * cfg.walk.episode_length;
                        legged_gym_move(
                            ep.distance as f32,
                            cfg.terrain.patch_size,
                            commanded as f32,
                        )
                    }
                    TaskKind::Recover => {
                        if ep.end == EpisodeEnd::TimeOut && ep.final_head_height > 1.0 {
                            LevelMove::Up
                        } else {
                            LevelMove::Down
                        }
                    }
                };
                cur.apply(i, mv);
                self.slots[i].origin = t.env_origin(cur.level(i), cur.column(i)).map(f64::from);
            }
        }
        let fc = &cfg.recover.force_curriculum;
        // The episodes the force rules judge: those the lift can act on.
        let judged: Vec<usize> = judged
            .into_iter()
            .filter(|&i| {
                !fc.supine_only
                    || self.slots[i].finished.as_ref().expect("done").prone == Some(false)
            })
            .collect();
        match fc.rule {
            // HoST's rule: when the mean final head height of the envs resetting this step
            // passes the threshold, those envs (and only those) lose `step` newtons of their
            // own force.
            ForceRule::HeadHeight => {
                let mean_head = judged
                    .iter()
                    .map(|&i| {
                        self.slots[i]
                            .finished
                            .as_ref()
                            .expect("done")
                            .final_head_height
                    })
                    .sum::<f64>()
                    / judged.len().max(1) as f64;
                if mean_head > fc.head_height {
                    for &i in &judged {
                        let f = &mut self.slots[i].lift_force;
                        *f = (*f - fc.step).max(0.0);
                        move_action_bound(cfg, &mut self.slots[i], -1.0);
                    }
                }
            }
            // Each env on its own episode. `Recovered`, by the evaluation's rule: a recovery
            // lowers its force by `step`, a fall from standing raises it again, one that never
            // stood keeps it. `Reached`: standing at some point lowers it, never standing
            // raises it. Both up to the initial force.
            ForceRule::Recovered | ForceRule::Reached => {
                let max = self.initial_lift_force;
                for &i in &judged {
                    let ep = self.slots[i].finished.as_ref().expect("done");
                    // -1: less help, +1: more, 0: kept (`f64::signum` of 0 is 1).
                    let sign = match fc.rule {
                        ForceRule::Recovered if ep.recovered() => -1.0,
                        ForceRule::Recovered if ep.falls_after_standing > 0 => 1.0,
                        ForceRule::Recovered => 0.0,
                        // Cut short by design: says nothing about the help needed.
                        _ if ep.shortened => 0.0,
                        _ if ep.final_head_height > FinishedEpisode::STOOD_HEAD_HEIGHT
                            || ep.falls_after_standing > 0 =>
                        {
                            -1.0
                        }
                        _ => 1.0,
                    };
                    let f = &mut self.slots[i].lift_force;
                    *f = (*f + sign * fc.step).clamp(0.0, max);
                    move_action_bound(cfg, &mut self.slots[i], sign);
                }
            }
        }
        self.update_levels(&done);
        self.pool_replay_states(&done);
        for &i in &done {
            let ep = self.slots[i].finished.clone().expect("done");
            self.finished.push(ep);
        }
        let (sh, level) = (&self.shared, self.levels());
        let reset = |s: &mut Slot| {
            if s.finished.is_some() {
                s.reset(sh, level);
            }
        };
        match &self.pool {
            Some(p) => p.install(|| self.slots.par_iter_mut().for_each(reset)),
            None => self.slots.iter_mut().for_each(reset),
        }
    }

    /// Recover, `recover.replay_start_source = "recovered"`: the state each recovered fallen
    /// or replay start among `done` recorded joins the pool, then every env in `done` draws
    /// its next replay state from it (in env order, each with its own stream: the same run
    /// on any thread count).
    fn pool_replay_states(&mut self, done: &[usize]) {
        let r = &self.shared.cfg.recover;
        if self.shared.cfg.task != TaskKind::Recover
            || r.replay_start_share <= 0.0
            || r.replay_start_source != ReplaySource::Recovered
        {
            return;
        }
        for &i in done {
            let slot = &mut self.slots[i];
            let candidate = slot.take_replay_candidate();
            let ep = slot.finished.as_ref().expect("done");
            let offered = matches!(ep.start, Start::Fallen | Start::Replay) && ep.recovered();
            if let (true, Some(state)) = (offered, candidate) {
                // A success is rare (one per tens of episodes): shifting at most
                // `replay_pool_size` states costs nothing next to the episode. A pool restored
                // under a smaller size loses its oldest at once.
                let over = (self.replay_pool.len() + 1).saturating_sub(r.replay_pool_size);
                self.replay_pool.drain(..over);
                self.replay_pool.push(state);
            }
        }
        for &i in done {
            self.slots[i].draw_replay(&self.replay_pool);
        }
    }

    /// Whether the clip starts' curriculum runs (a recover task with it enabled): it then
    /// judges the clip starts and its level is saved with the episodes.
    fn clip_curriculum_on(&self) -> bool {
        let cfg = &self.shared.cfg;
        cfg.task == TaskKind::Recover && cfg.recover.clip_curriculum.enabled
    }

    /// The levels the next resets draw with.
    fn levels(&self) -> Levels {
        Levels {
            randomization: self.randomization.level,
            clip_phase: self.clip_phase.level,
        }
    }

    /// The success-driven curricula ([`crate::level_curriculum`]) over the episodes `done`:
    /// the randomization level counts the fallen starts (recover: judged by
    /// `recover.randomization_judge`), the clip phase level the clip starts
    /// (standing starts count for neither, nor do first, shortened episodes). A window is
    /// `num_envs` episodes.
    fn update_levels(&mut self, done: &[usize]) {
        let clip_on = self.clip_curriculum_on();
        let cfg = &self.shared.cfg;
        let len = self.slots.len();
        let (rand, clip) = (&cfg.randomization.curriculum, &cfg.recover.clip_curriculum);
        for &i in done {
            let ep = self.slots[i].finished.as_ref().expect("done");
            match ep.start {
                _ if ep.shortened => {}
                Start::Fallen if rand.enabled => {
                    let success =
                        ep.randomization_success(cfg.task, cfg.recover.randomization_judge);
                    self.randomization.record(&rand.rule(), success, len);
                }
                Start::Clip if clip_on => self.clip_phase.record(&clip.rule(), ep.recovered(), len),
                _ => {}
            }
        }
    }

    /// Recover, `recover.replay_start_source = "recovered"`: the pool the replay starts draw
    /// from (`[<= recover.replay_pool_size]`, base positions relative to the env's origin).
    pub fn replay_pool(&self) -> &[ResetState] {
        &self.replay_pool
    }

    /// The G1 of this scene with its visual meshes, for rendering only (same ground, same
    /// `qpos` layout as the envs' models; see [`ahc_sim::build_g1_visual`]).
    pub fn visual_model(&self) -> Result<ahc_sim::G1Model, EnvError> {
        let ground = match &self.shared.terrain {
            Some(t) => Ground::Terrain(&t.field),
            None => Ground::Plane,
        };
        Ok(ahc_sim::build_g1_visual(&self.shared.cfg.sim, ground)?)
    }

    /// The state to save with a checkpoint ([`EnvSnapshot`]). Errors while finished episodes
    /// wait to be drained ([`Self::drain_episodes`]): they are not part of the snapshot.
    pub fn snapshot(&self) -> Result<EnvSnapshot, EnvError> {
        if !self.finished.is_empty() {
            return Err(EnvError::Argument(format!(
                "snapshot with {} finished episodes not drained",
                self.finished.len()
            )));
        }
        Ok(EnvSnapshot {
            slots: self.slots.iter().map(Slot::snapshot).collect(),
            terrain: self.curriculum.clone(),
            randomization_level: self.randomization.level,
            window: (self.randomization.successes, self.randomization.episodes),
            steps: self.steps,
            // Only a run with the clip curriculum on saves its level: a resume that turns the
            // curriculum on starts it at its `initial_level`, not at the off-run's level 1.
            clip_phase: self.clip_curriculum_on().then_some(self.clip_phase),
            replay_pool: self.replay_pool.clone(),
        })
    }

    /// Puts back a [`Self::snapshot`] of a VecEnv built from the same config and env count; a
    /// snapshot whose shapes do not fit is refused before anything changes.
    pub fn restore(&mut self, s: EnvSnapshot) -> Result<(), EnvError> {
        let n = self.slots.len();
        if s.slots.len() != n {
            return Err(EnvError::Argument(format!(
                "a saved env state of {} envs for {n} envs",
                s.slots.len()
            )));
        }
        if s.terrain.is_some() != self.curriculum.is_some() {
            return Err(EnvError::Argument(
                "a saved env state of another scene (terrain curriculum present in one only)"
                    .into(),
            ));
        }
        // Every slot is checked before any is changed: a state that does not fit (a config
        // edited since, e.g. a reward term added) leaves the env as it was.
        for (i, (slot, saved)) in self.slots.iter().zip(&s.slots).enumerate() {
            slot.fits(saved)
                .map_err(|e| EnvError::Argument(format!("saved env state of env {i}: {e}")))?;
        }
        let sh = &self.shared;
        for (i, (slot, saved)) in self.slots.iter_mut().zip(s.slots).enumerate() {
            slot.restore(sh, saved)
                .map_err(|e| EnvError::Argument(format!("saved env state of env {i}: {e}")))?;
        }
        self.curriculum = s.terrain;
        self.randomization = LevelWindow {
            level: s.randomization_level,
            successes: s.window.0,
            episodes: s.window.1,
        };
        // A state from before the clip curriculum, or of a run that had it off, starts it
        // at its configured level.
        self.clip_phase = match s.clip_phase {
            Some(w) if self.shared.cfg.recover.clip_curriculum.enabled => w,
            _ => LevelWindow::new(self.shared.cfg.recover.clip_curriculum.start_level()),
        };
        self.steps = s.steps;
        self.replay_pool = s.replay_pool;
        self.gather();
        Ok(())
    }

    /// Each env's action scale [rad per unit action] (`[num_envs]`): `sim.action_scale`
    /// unless HoST's action bound moved it.
    pub fn action_scales(&self) -> Vec<f64> {
        self.slots.iter().map(|s| s.sim.action_scale()).collect()
    }

    /// The curricula's state (for checkpoints).
    pub fn curriculum_state(&self) -> CurriculumState {
        let action_scales = self.action_scales();
        CurriculumState {
            randomization_level: self.randomization.level,
            lift_force: self.lift_force(),
            lift_forces: self.slots.iter().map(|s| s.lift_force).collect(),
            action_scale: Some(action_scales.iter().sum::<f64>() / action_scales.len() as f64),
            action_scales,
            clip_phase_level: self
                .shared
                .cfg
                .recover
                .clip_curriculum
                .enabled
                .then_some(self.clip_phase.level),
        }
    }

    /// Restores a saved curriculum state (a resumed run); the next resets use it.
    pub fn restore_curriculum(&mut self, state: CurriculumState) -> Result<(), EnvError> {
        let n = self.slots.len();
        if !(0.0..=1.0).contains(&state.randomization_level) {
            return Err(EnvError::Argument(format!(
                "curriculum state: randomization_level {} must lie in [0, 1]",
                state.randomization_level
            )));
        }
        let forces = if state.lift_forces.is_empty() {
            vec![state.lift_force; n]
        } else {
            state.lift_forces
        };
        if forces.len() != n {
            return Err(EnvError::Argument(format!(
                "curriculum state: lift_forces has {} values for {n} envs (a checkpoint of a run \
                 with another num_envs)",
                forces.len()
            )));
        }
        if let Some(f) = forces.iter().find(|f| f.is_nan() || **f < 0.0) {
            return Err(EnvError::Argument(format!(
                "curriculum state: a lift force of {f} N (forces must be >= 0)"
            )));
        }
        if !state.action_scales.is_empty() && state.action_scales.len() != n {
            return Err(EnvError::Argument(format!(
                "curriculum state: action_scales has {} values for {n} envs (a checkpoint of a \
                 run with another num_envs)",
                state.action_scales.len()
            )));
        }
        if let Some(l) = state.clip_phase_level
            && !(0.0..=1.0).contains(&l)
        {
            return Err(EnvError::Argument(format!(
                "curriculum state: clip_phase_level {l} must lie in [0, 1]"
            )));
        }
        if self.shared.cfg.randomization.curriculum.enabled {
            self.randomization = LevelWindow::new(state.randomization_level);
        }
        if let Some(l) = state.clip_phase_level
            && self.shared.cfg.recover.clip_curriculum.enabled
        {
            self.clip_phase = LevelWindow::new(l);
        }
        let cfg = &self.shared.cfg;
        if cfg.task == TaskKind::Recover && cfg.recover.force_curriculum.enabled {
            for (s, f) in self.slots.iter_mut().zip(forces) {
                s.lift_force = f;
            }
            if cfg.recover.force_curriculum.action_scale_step > 0.0 {
                for (s, &a) in self.slots.iter_mut().zip(&state.action_scales) {
                    s.sim.set_action_scale(a).map_err(|e| {
                        EnvError::Argument(format!("curriculum state: action_scales: {e}"))
                    })?;
                }
            }
        }
        Ok(())
    }

    /// Copies each slot's outputs into the contiguous buffers.
    fn gather(&mut self) {
        let (h, ng) = (self.shared.cfg.history_len, self.shared.terms.groups.len());
        for (i, s) in self.slots.iter().enumerate() {
            self.obs[i * PROPRIO_DIM..(i + 1) * PROPRIO_DIM].copy_from_slice(&s.obs);
            s.history
                .write(&mut self.history[i * h * PROPRIO_DIM..(i + 1) * h * PROPRIO_DIM]);
            self.privileged[i * PRIVILEGED_DIM..(i + 1) * PRIVILEGED_DIM]
                .copy_from_slice(&s.privileged);
            for g in 0..ng {
                self.rewards[i * ng + g] = s.rewards[g] as f32;
            }
            self.terminated[i] = s.terminated;
            self.truncated[i] = s.truncated;
        }
    }

    /// Summary of the episodes finished since the last call (shortened first episodes only
    /// counted, see [`EpisodeStats::shortened`]).
    pub fn drain_episodes(&mut self) -> EpisodeStats {
        let (eps, cut): (Vec<_>, Vec<_>) = std::mem::take(&mut self.finished)
            .into_iter()
            .partition(|e| !e.shortened);
        let (standing, eps): (Vec<_>, Vec<_>) =
            eps.into_iter().partition(|e| e.start == Start::Standing);
        let (clip, eps): (Vec<_>, Vec<_>) = eps.into_iter().partition(|e| e.start == Start::Clip);
        let (replay, eps): (Vec<_>, Vec<_>) =
            eps.into_iter().partition(|e| e.start == Start::Replay);
        let mut st = EpisodeStats {
            count: eps.len(),
            shortened: cut.len(),
            standing_starts: standing.len(),
            standing_start_kept_share: recovered_share(&standing),
            standing_start_seconds_up: (!standing.is_empty()).then(|| {
                let dt = self.shared.cfg.sim.policy_dt();
                standing
                    .iter()
                    .map(|e| e.first_fall_step.unwrap_or(e.length) as f64 * dt)
                    .sum::<f64>()
                    / standing.len() as f64
            }),
            clip_starts: clip.len(),
            clip_start_recovered_share: recovered_share(&clip),
            replay_starts: replay.len(),
            replay_start_recovered_share: recovered_share(&replay),
            replay_pool: self.replay_pool.len(),
            ..EpisodeStats::default()
        };
        if eps.is_empty() {
            return st;
        }
        let n = eps.len() as f64;
        for (k, e) in self.shared.terms.entries.iter().enumerate() {
            st.term_means.insert(
                e.term.name().to_string(),
                eps.iter().map(|ep| ep.term_sums[k]).sum::<f64>() / n,
            );
        }
        for (g, grp) in self.shared.terms.groups.iter().enumerate() {
            st.group_means.insert(
                grp.name().to_string(),
                eps.iter().map(|ep| ep.group_sums[g]).sum::<f64>() / n,
            );
        }
        st.mean_length = eps.iter().map(|e| e.length as f64).sum::<f64>() / n;
        st.time_outs = eps.iter().filter(|e| e.end == EpisodeEnd::TimeOut).count();
        st.failures = eps.iter().filter(|e| e.end == EpisodeEnd::Failure).count();
        for reason in Failure::ALL {
            let n = eps.iter().filter(|e| e.failure == Some(reason)).count();
            st.failures_by_reason.insert(reason.name(), n);
        }
        st.divergences = eps.iter().filter(|e| e.end == EpisodeEnd::Diverged).count();
        st.mean_final_head_height = eps.iter().map(|e| e.final_head_height).sum::<f64>() / n;
        st.mean_distance = eps.iter().map(|e| e.distance).sum::<f64>() / n;
        st.divergence_reasons = eps.iter().filter_map(|e| e.divergence.clone()).collect();
        st.stood_share = eps
            .iter()
            .filter(|e| e.succeeded(TaskKind::Recover))
            .count() as f64
            / n;
        st.recovered_share = recovered_share(&eps).expect("eps is not empty");
        let lying = |prone| eps.iter().filter(move |e| e.prone == Some(prone));
        st.prone_starts = lying(true).count();
        st.prone_recovered_share = recovered_share(lying(true));
        st.supine_recovered_share = recovered_share(lying(false));
        st.mean_falls_after_standing = eps
            .iter()
            .map(|e| e.falls_after_standing as f64)
            .sum::<f64>()
            / n;
        let unassisted: Vec<_> = eps.iter().filter(|e| e.lift_force == 0.0).collect();
        st.unassisted = unassisted.len();
        st.unassisted_stood_share = (!unassisted.is_empty()).then(|| {
            unassisted
                .iter()
                .filter(|e| e.succeeded(TaskKind::Recover))
                .count() as f64
                / unassisted.len() as f64
        });
        st
    }
}

/// The share of `eps` that recovered ([`FinishedEpisode::recovered`]); None when empty.
fn recovered_share<'a>(eps: impl IntoIterator<Item = &'a FinishedEpisode>) -> Option<f64> {
    let (n, up) = eps.into_iter().fold((0usize, 0usize), |(n, up), e| {
        (n + 1, up + usize::from(e.recovered()))
    });
    (n > 0).then(|| up as f64 / n as f64)
}

/// HoST's action bound: moves an env's action scale by `sign * action_scale_step` within
/// [`action_scale_min`, `sim.action_scale`] (nothing without the force curriculum or with a
/// step of 0).
fn move_action_bound(cfg: &EnvConfig, slot: &mut Slot, sign: f64) {
    let fc = &cfg.recover.force_curriculum;
    if !fc.enabled || fc.action_scale_step == 0.0 || sign == 0.0 {
        return;
    }
    let beta = (slot.sim.action_scale() + sign * fc.action_scale_step)
        .clamp(fc.action_scale_min, cfg.sim.action_scale);
    slot.sim
        .set_action_scale(beta)
        .expect("the bound's range is validated");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_restore_checks_every_env_before_it_changes_one() {
        let cfg = EnvConfig::for_task(TaskKind::Recover);
        let mut other = cfg.clone();
        other.history_len = cfg.history_len - 1;
        let zero = vec![0.0f32; 2 * NUM_JOINTS];
        let mut a = VecEnv::new(other, 2, 1, 0).unwrap();
        a.step(&zero).unwrap();
        let mut b = VecEnv::new(cfg, 2, 1, 5).unwrap();
        b.step(&zero).unwrap();
        // Env 0 from an older state of b (it fits), env 1 from a (it does not).
        let mut mixed = b.snapshot().unwrap();
        mixed.slots[1] = a.snapshot().unwrap().slots[1].clone();
        b.step(&zero).unwrap();
        let before = b.snapshot().unwrap();
        let err = b.restore(mixed).unwrap_err().to_string();
        assert!(err.contains("env 1") && err.contains("history of"), "{err}");
        assert_eq!(
            b.snapshot().unwrap(),
            before,
            "env 0 was not put back either"
        );
    }
}
