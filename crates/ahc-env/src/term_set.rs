//! A task's terms after config: the paper's list with scale overrides applied, grouped, and the
//! per-group reward of one env computed from it.

use crate::config::{EnvConfig, TaskKind};
use crate::context::StepContext;
use crate::error::EnvError;
use crate::term::{Combine, RewardGroup, TermEntry};
use crate::terms::{recover, walk};

/// The active terms of a task.
pub struct TermSet {
    pub entries: Vec<TermEntry>,
    /// The task's groups, in critic order.
    pub groups: Vec<RewardGroup>,
    /// Group index of each entry.
    pub group_of: Vec<usize>,
    /// How each group combines its terms.
    pub combine: Vec<Combine>,
    /// Multiply by the policy step.
    pub scale_by_dt: bool,
}

impl TermSet {
    /// The terms of `cfg.task`, with `cfg.<task>.scales` applied (unknown names are errors).
    pub fn build(cfg: &EnvConfig) -> Result<Self, EnvError> {
        let (mut entries, overrides, groups, field) = match cfg.task {
            TaskKind::Walk => (
                walk::terms(&cfg.walk.terms),
                &cfg.walk.scales,
                vec![RewardGroup::Walk],
                "walk.scales",
            ),
            TaskKind::Recover => (
                recover::terms(&cfg.recover.terms),
                &cfg.recover.scales,
                vec![
                    RewardGroup::Task,
                    RewardGroup::Style,
                    RewardGroup::Regularization,
                    RewardGroup::PostTask,
                ],
                "recover.scales",
            ),
        };
        for (name, scale) in overrides {
            let Some(e) = entries.iter_mut().find(|e| e.term.name() == name) else {
                let known: Vec<&str> = entries.iter().map(|e| e.term.name()).collect();
                return Err(EnvError::UnknownTerm {
                    name: name.clone(),
                    field: field.into(),
                    task: format!("{:?}", cfg.task).to_lowercase(),
                    known: known.join(", "),
                });
            };
            if !scale.is_finite() {
                return Err(EnvError::config(
                    &format!("{field}.{name}"),
                    scale,
                    "must be finite",
                ));
            }
            e.scale = *scale;
        }
        let group_of = entries
            .iter()
            .map(|e| {
                groups
                    .iter()
                    .position(|g| *g == e.group)
                    .expect("every term's group is one of the task's")
            })
            .collect();
        let combine = groups
            .iter()
            .map(|g| {
                if *g == RewardGroup::Task {
                    Combine::Product
                } else {
                    Combine::Sum
                }
            })
            .collect();
        Ok(Self {
            entries,
            groups,
            group_of,
            combine,
            scale_by_dt: cfg.scale_by_dt,
        })
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Per-term scaled values (`scale * value`, times dt when configured) into `terms`, and the
    /// per-group rewards into `groups`. Terms with scale 0 are not evaluated.
    pub fn evaluate(&self, ctx: &StepContext<'_>, terms: &mut [f64], groups: &mut [f64]) {
        let dt = if self.scale_by_dt { ctx.dt } else { 1.0 };
        for (g, c) in groups.iter_mut().zip(&self.combine) {
            *g = match c {
                Combine::Sum => 0.0,
                Combine::Product => 1.0,
            };
        }
        for (k, e) in self.entries.iter().enumerate() {
            let g = self.group_of[k];
            if e.scale == 0.0 {
                terms[k] = 0.0;
                continue;
            }
            let v = e.scale * e.term.value(ctx);
            match self.combine[g] {
                Combine::Sum => {
                    terms[k] = v * dt;
                    groups[g] += v;
                }
                Combine::Product => {
                    terms[k] = v * dt;
                    groups[g] *= v;
                }
            }
        }
        for g in groups.iter_mut() {
            *g *= dt;
        }
    }
}
