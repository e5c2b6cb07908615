//! A teacher's actions in a student env's units, state by state (distillation's labels).
//!
//! Both sides decode an action as `q_default + s(x) a` (`ActionMode::Default`), each with its
//! own posture scale `s(x)` ([`ahc_sim::pd::PostureScale`]: one number, or a ramp from a
//! large scale lying down to a small one standing, from the joint positions and the gravity
//! direction). The same joint target is then `a_env = a_teacher * s_T(x) / s_E(x)` at the
//! state `x` the step starts in. With fixed scales that is one factor for every state; with a
//! posture-scheduled teacher (the recovery recipe: 1.0 lying, 0.075 standing) and a student at
//! another schedule, each state has its own.
//!
//! The teacher also reads its last actions (in every history block and in the current
//! observation), which the env recorded in its own units: each was decoded at the state of
//! the step it was taken in, so each env keeps the factors `f = s_E / s_T` of its last
//! `blocks` steps, oldest first, and the teacher's row gets `a_teacher = a_env * f` slot by
//! slot. The factors shift one step per env step, as the history does; the blocks an episode
//! start fills in carry a zero last action, so what the ring holds for them does not matter.
//!
//! Shapes: `n` envs, `blocks = history_len + 1` proprioceptive blocks per teacher row, 20
//! actions per env.

use ahc_sim::pd::PostureScale;
use ahc_sim::{ActionMode, NUM_JOINTS, RobotState, SimConfig};
use serde::{Deserialize, Serialize};

/// Whether a policy trained at `teacher`'s action convention can act in `env`'s through the
/// joint targets at all: both decode as `q_default + s(x) a` (`ActionMode::Default`) around
/// the same default pose. Errors as text naming the settings.
pub fn check_convertible(teacher: &SimConfig, env: &SimConfig) -> Result<(), String> {
    if teacher.action_mode != ActionMode::Default || env.action_mode != ActionMode::Default {
        return Err(format!(
            "sim.action_mode {:?} (teacher) / {:?} (env): actions relative to the current \
             joint positions cannot be converted between policies; use \"default\"",
            teacher.action_mode, env.action_mode
        ));
    }
    if teacher.default_q() != env.default_q() {
        return Err(
            "sim.default_pose differs between the teacher and the env: their actions \
             are not multiples of each other"
                .into(),
        );
    }
    Ok(())
}

/// One teacher's conversion into one pool's action units.
#[derive(Clone, Debug)]
pub struct LabelUnits {
    teacher: PostureScale,
    env: PostureScale,
    default_q: [f64; NUM_JOINTS],
    blocks: usize,
    /// `[n, blocks]`: the factor env -> teacher units (`s_E / s_T`) of each env's last
    /// `blocks` steps, oldest first.
    past: Vec<f32>,
}

/// What a run's state keeps of a [`LabelUnits`]: its ring of past factors.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LabelUnitsState {
    pub blocks: usize,
    pub past: Vec<f32>,
}

impl LabelUnits {
    /// The conversion from a teacher trained at `teacher` into an env at `env` for `n` envs,
    /// each teacher row holding `blocks` proprioceptive blocks. Errors (as text, naming the
    /// settings) when either side acts relative to the current joint positions or the
    /// default poses differ: the same joint target is then no multiple of the action.
    pub fn new(
        teacher: &SimConfig,
        env: &SimConfig,
        n: usize,
        blocks: usize,
    ) -> Result<Self, String> {
        check_convertible(teacher, env)?;
        let mut units = Self {
            teacher: teacher.posture_scale(),
            env: env.posture_scale(),
            default_q: env.default_q(),
            blocks,
            past: Vec::new(),
        };
        // Before any step the last actions are zero; any factor will do.
        let standing = [0.0, 0.0, -1.0];
        let f = units.factor(&units.default_q, &standing) as f32;
        units.past = vec![f; n * blocks];
        Ok(units)
    }

    /// `s_E(x) / s_T(x)` at joint positions `q` (paper order) and base-frame gravity
    /// direction `gravity`: what an env action is multiplied by to become the teacher's.
    pub fn factor(&self, q: &[f64; NUM_JOINTS], gravity: &[f64; 3]) -> f64 {
        self.env.at(q, &self.default_q, gravity) / self.teacher.at(q, &self.default_q, gravity)
    }

    /// [`LabelUnits::factor`] at a robot state.
    pub fn factor_at(&self, s: &RobotState) -> f64 {
        self.factor(&s.q, &s.gravity)
    }

    /// Turns the last actions of env `i`'s teacher row (`blocks` blocks, then whatever
    /// follows) into the teacher's units.
    pub fn to_teacher_row(&self, i: usize, row: &mut [f32]) {
        let past = &self.past[i * self.blocks..(i + 1) * self.blocks];
        for k in ahc_env::obs::last_action_slots(self.blocks) {
            row[k] *= past[k / ahc_env::obs::PROPRIO_DIM];
        }
    }

    /// Records that env `i` just stepped an action decoded at a state of factor `f`
    /// ([`LabelUnits::factor`]): the oldest factor drops out.
    pub fn record(&mut self, i: usize, f: f64) {
        let past = &mut self.past[i * self.blocks..(i + 1) * self.blocks];
        past.rotate_left(1);
        past[self.blocks - 1] = f as f32;
    }

    /// The ring, for a run's state.
    pub fn state(&self) -> LabelUnitsState {
        LabelUnitsState {
            blocks: self.blocks,
            past: self.past.clone(),
        }
    }

    /// Restores [`LabelUnits::state`]; errors when its shape is not this one's.
    pub fn restore(&mut self, s: LabelUnitsState) -> Result<(), String> {
        if s.blocks != self.blocks || s.past.len() != self.past.len() {
            return Err(format!(
                "label factors for {} values of {} blocks; this run has {} of {}",
                s.past.len(),
                s.blocks,
                self.past.len(),
                self.blocks
            ));
        }
        self.past = s.past;
        Ok(())
    }
}
