//! A reward term is a small struct whose doc line is its formula. Each task lists its terms with a
//! scale and a reward group; weight 0 switches a term off, and the config may override scales by
//! term name (the name is also the log key).
//!
//! Reward of a group at step t: `sum_terms scale * value * dt` when `scale_by_dt` (legged_gym's
//! and HoST's convention, so scales are per second), with HoST's exception that the recovery task
//! group multiplies its terms (see [`Combine`]).

use crate::context::StepContext;

/// The reward groups of the paper: walking has one; recovery has HoST's four, each learned by a
/// critic of its own.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum RewardGroup {
    /// Walking: everything in one group.
    Walk,
    /// Recovery: orientation and head height (multiplied together).
    Task,
    /// Recovery: posture style.
    Style,
    /// Recovery: smoothness and limits.
    Regularization,
    /// Recovery: standing still once up, gated on base height.
    PostTask,
}

impl RewardGroup {
    pub fn name(self) -> &'static str {
        match self {
            Self::Walk => "walk",
            Self::Task => "task",
            Self::Style => "style",
            Self::Regularization => "regularization",
            Self::PostTask => "post_task",
        }
    }
}

/// How the terms of a group combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combine {
    /// `sum_i scale_i * value_i`.
    Sum,
    /// `prod_i value_i`, then times the group's scale (HoST's task group); each term's own scale
    /// is then its exponent-free weight and must be 1.
    Product,
}

/// One reward term.
pub trait Term: Send + Sync {
    /// Config and log key, snake_case.
    fn name(&self) -> &'static str;
    /// The term's value for one env (before its scale).
    fn value(&self, ctx: &StepContext<'_>) -> f64;
}

/// A term as a task lists it.
pub struct TermEntry {
    pub term: Box<dyn Term>,
    /// The paper's scale (negative for penalties).
    pub scale: f64,
    pub group: RewardGroup,
}

impl TermEntry {
    pub fn new(term: impl Term + 'static, scale: f64, group: RewardGroup) -> Self {
        Self {
            term: Box::new(term),
            scale,
            group,
        }
    }
}

/// A term listed under another name: the recovery table repeats several walking terms with the
/// same formula (`reg_joint_acc` is `joint_acc`), so they share one implementation.
pub struct Renamed<T> {
    pub name: &'static str,
    pub term: T,
}

impl<T: Term> Term for Renamed<T> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        self.term.value(ctx)
    }
}
