//! Any trained run as an evaluation policy: a teacher (`ahc train`; reads its privileged
//! observation, single-behavior) or a student (`ahc distill` / `ahc finetune`; proprioception
//! only, multi-behavior, through the deployable `PolicySpec`).

use std::path::Path;

use ahc_eval::{EvalPolicy, PolicyInput};
use ahc_train::teacher_policy::TeacherPolicy;
use anyhow::{Result, anyhow};

/// What kind of run a directory holds.
pub enum Loaded {
    /// A teacher and the task it was trained for.
    Teacher(TeacherEval, ahc_env::TaskKind),
    /// A distilled or fine-tuned student and the simulator settings it was trained in.
    Student(ahc_deploy::SpecPolicy, ahc_sim::SimConfig),
}

impl Loaded {
    /// The simulator settings to run the policy in, given the evaluation's `eval`: a teacher
    /// by [`TeacherEval::sim_for`]; a student in `eval` with its own action convention
    /// (`SimConfig::with_actions_of`: a student distilled from a posture-scheduled recovery
    /// teacher acts at 1.0 lying and 0.25 standing, where the evaluation's default is 0.25).
    pub fn sim_for(&self, eval: &ahc_sim::SimConfig) -> ahc_sim::SimConfig {
        match self {
            Self::Teacher(t, _) => t.sim_for(eval),
            Self::Student(_, trained) => eval.with_actions_of(trained),
        }
    }
}

/// A teacher behind `EvalPolicy`.
pub struct TeacherEval {
    teacher: TeacherPolicy,
    name: String,
    row: Vec<f32>,
}

impl TeacherEval {
    /// The simulator settings to run the teacher in, given the evaluation's `eval`: `eval`
    /// where the teacher's actions convert to its units (the same joint targets up to one
    /// factor, [`TeacherPolicy::scale_ratio`]); else the teacher's own, PD gains and all:
    /// actions relative to the current joint positions, or a posture-dependent action scale
    /// the evaluation does not share, decode only in the teacher's own convention.
    pub fn sim_for(&self, eval: &ahc_sim::SimConfig) -> ahc_sim::SimConfig {
        if self.teacher.scale_ratio(eval).is_ok() {
            eval.clone()
        } else {
            self.teacher.cfg.env.sim.clone()
        }
    }
}

impl EvalPolicy for TeacherEval {
    fn act(&mut self, x: &PolicyInput) -> Result<Vec<f32>, String> {
        ahc_train::teacher_env::write_actor_rows(
            x.history,
            x.obs,
            x.privileged,
            x.n,
            &mut self.row,
        );
        // In the evaluation env's action units (a teacher may use another action scale).
        // EvalPolicy's errors are text.
        self.teacher
            .mean_for_env(&self.row, x.sim)
            .map_err(|e| e.to_string())
    }
    fn multi_behavior(&self) -> bool {
        false
    }
    fn name(&self) -> String {
        self.name.clone()
    }
}

/// Loads the newest checkpoint of `run` as a policy.
pub fn load(run: &Path) -> Result<Loaded> {
    let name = run.file_name().map_or_else(
        || run.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let text = std::fs::read_to_string(run.join("config.toml")).map_err(|e| {
        anyhow!(
            "{}: {e} (is it a run directory?)",
            run.join("config.toml").display()
        )
    })?;
    if toml::from_str::<ahc_train::teacher_run::TrainConfig>(&text).is_ok() {
        let teacher = TeacherPolicy::load(run)?;
        let task = teacher.cfg.env.task;
        return Ok(Loaded::Teacher(
            TeacherEval {
                teacher,
                name: format!("{name} (teacher)"),
                row: Vec::new(),
            },
            task,
        ));
    }
    let (spec, env) = ahc_train::export::load_student_spec(run)?;
    Ok(Loaded::Student(
        ahc_deploy::SpecPolicy::new(spec, name),
        env.sim,
    ))
}
