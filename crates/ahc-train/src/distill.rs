//! `ahc distill`: DAgger from the two teachers into the MoE student (the paper's "Behavior
//! Distillation").
//!
//! Each iteration, for `steps_per_env` steps, two pools of envs (one starting standing: the
//! walking task; one starting fallen: recovery) are driven by the student's actions. Every
//! visited state is labelled by one teacher, chosen by the base height above the ground
//! (`> height_threshold`: walking teacher, else recovery teacher), with that teacher's Gaussian
//! (mean, std). Then `epochs` x `minibatches` Adam steps on
//! `mse_coef * MSE + kl_coef * KL(pi_student || pi_teacher)` over the iteration's samples.
//! The student sees the proprioception and its history only; teachers see their own privileged
//! observation too.
//!
//! Metrics per iteration: loss (and its MSE and KL parts) per labelling behavior, the share of
//! states each teacher labelled in each pool, the gate's mean expert weights per behavior, and
//! each pool's episode statistics. Checkpoints: the student's weights, Adam state and
//! normalizer; resume continues at the newest one.

use crate::error::{Result, TrainError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::teacher_env::TeacherEnv;
use ahc_env::VecEnv;
use ahc_env::vec_env::EnvSnapshot;
use ahc_rl::env::VecEnvironment;
use ahc_rl::storage::gather_rows;
use ahc_run::checkpoints::Checkpoints;
use burn::module::Module;
use burn::optim::GradientsParams;
use rand::Rng;
use rand::seq::SliceRandom;

use crate::distill_config::DistillConfig;
use crate::distill_loss::mse_and_kl;
use crate::label_units::{LabelUnits, LabelUnitsState};
use crate::ppo_loss::standard_normal;
use crate::run_setup::{
    RUN_STATE_FILE, norm_bytes, open_run, read_norm, read_run_state, restore_optimizer,
    run_state_bytes,
};
use crate::runner::{self, Algorithm, Iteration, Schedule};
use crate::student::{Student, student_rows};
use crate::teacher_policy::TeacherPolicy;
use crate::tensors::{t2, vals};

/// Labelling behaviors (and pools) in order.
pub const BEHAVIORS: [&str; 2] = ["walk", "recover"];

/// An iteration's labelled states.
#[derive(Default)]
struct Samples {
    rows: Vec<f32>,
    target_mean: Vec<f32>,
    target_log_std: Vec<f32>,
    /// Labelling behavior per sample (index into `BEHAVIORS`).
    label: Vec<u8>,
    /// Pool per sample.
    pool: Vec<u8>,
}

/// Which teacher labels each state: 0 (walk) above the threshold, else 1 (recover).
pub fn select_teacher(heights: &[f32], threshold: f32) -> Vec<u8> {
    heights
        .iter()
        .map(|&h| if h > threshold { 0 } else { 1 })
        .collect()
}

/// What a distillation's checkpoint keeps to resume exactly: the two pools and, per pool and
/// teacher (`[pool][teacher]`, in `BEHAVIORS` order), the ring of label factors.
#[derive(serde::Serialize, serde::Deserialize)]
struct DistillRunState {
    envs: [EnvSnapshot; 2],
    label_units: [[LabelUnitsState; 2]; 2],
}

/// What a finished (or interrupted) distillation reports.
#[derive(Clone, Debug, Default)]
pub struct DistillSummary {
    pub iterations_done: u64,
    /// Mean loss over both behaviors, first and last iteration.
    pub first_loss: f64,
    pub last_loss: f64,
    pub run_dir: PathBuf,
}

/// Distills into `out` (new run) or continues it (`resume`); stops after the first iteration
/// that ends past `max_seconds`, if given (with a checkpoint).
pub fn distill(
    cfg: DistillConfig,
    out: &Path,
    resume: bool,
    command: Vec<String>,
    max_seconds: Option<f64>,
) -> Result<DistillSummary> {
    let wall = std::time::Instant::now();
    cfg.validate()?;
    let teachers = [
        TeacherPolicy::load(&cfg.walk_teacher)?,
        TeacherPolicy::load(&cfg.recover_teacher)?,
    ];
    let n = cfg.envs_per_behavior;
    let mut pools = [
        TeacherEnv::new(VecEnv::new(cfg.walk_env.clone(), n, cfg.threads, cfg.seed)?),
        TeacherEnv::new(VecEnv::new(
            cfg.recover_env.clone(),
            n,
            cfg.threads,
            cfg.seed + 1,
        )?),
    ];
    for (t, p) in teachers.iter().zip(&pools) {
        if t.input_dim() != p.actor_obs_dim() {
            return Err(TrainError::run(
                &t.run,
                format!(
                    "the teacher reads {} observation values, its env gives {}",
                    t.input_dim(),
                    p.actor_obs_dim()
                ),
            ));
        }
    }
    // Each teacher's actions in each pool's action units, state by state: `[pool][teacher]`.
    let blocks = pools[0].history_dim() / ahc_env::obs::PROPRIO_DIM + 1;
    let mut units: [[LabelUnits; 2]; 2] = {
        let make = |pool: &TeacherEnv, t: &TeacherPolicy| {
            LabelUnits::new(&t.cfg.env.sim, &pool.env.config().sim, n, blocks)
                .map_err(|e| TrainError::run(&t.run, e))
        };
        [
            [
                make(&pools[0], &teachers[0])?,
                make(&pools[0], &teachers[1])?,
            ],
            [
                make(&pools[1], &teachers[0])?,
                make(&pools[1], &teachers[1])?,
            ],
        ]
    };
    // Bad input is caught above, before the run directory exists.
    let (run, start) = open_run(&cfg, cfg.seed, out, resume, command)?;
    let student_w = pools[0].history_dim() + pools[0].env.obs_dim();
    let a = ahc_sim::NUM_JOINTS;
    let mut student = Student::new(&cfg.net, student_w, a, cfg.max_grad_norm, cfg.seed);
    let ckpts = Checkpoints::new(&run.path, cfg.keep_checkpoints);
    if start > 0 {
        let (_, dir) = ckpts.latest().expect("start > 0 means a checkpoint exists");
        load_student(&mut student, &dir)?;
        // A run state written before the label factors were kept holds the pools only; the
        // factors then restart at the standing pose's, exact for teachers at fixed scales.
        // (Tried in turn: serde's untagged enums cannot buffer the RNGs' u128.)
        let saved = match read_run_state::<DistillRunState>(&dir) {
            Ok(s) => s.map(|s| (s.envs, Some(s.label_units))),
            Err(current) => match read_run_state::<[EnvSnapshot; 2]>(&dir) {
                Ok(envs) => envs.map(|envs| (envs, None)),
                Err(_) => return Err(current),
            },
        };
        if let Some((envs, rings)) = saved {
            let state = dir.join(RUN_STATE_FILE);
            for (pool, s) in pools.iter_mut().zip(envs) {
                pool.restore(s).map_err(TrainError::at(&state))?;
            }
            for (pool_units, pool_rings) in units.iter_mut().zip(rings.into_iter().flatten()) {
                for (u, r) in pool_units.iter_mut().zip(pool_rings) {
                    u.restore(r)
                        .map_err(|e| TrainError::run(&state, format!("label_units: {e}")))?;
                }
            }
        }
        eprintln!("resuming {} at iteration {start}", run.path.display());
    }
    let schedule = Schedule {
        start,
        iterations: cfg.iterations,
        checkpoint_every: cfg.checkpoint_every,
        max_seconds,
        started: wall,
    };
    let mut stage = DistillStage {
        summary: DistillSummary {
            iterations_done: start,
            run_dir: run.path.clone(),
            ..DistillSummary::default()
        },
        cfg: &cfg,
        start,
        teachers,
        pools,
        units,
        student,
        ckpts,
    };
    stage.summary.iterations_done =
        runner::run(&mut stage, &schedule, Some((&run.path, "distill")))?;
    Ok(stage.summary)
}

/// A distillation run as the [`runner`] drives it.
struct DistillStage<'a> {
    cfg: &'a DistillConfig,
    /// The iteration the run (re)started at.
    start: u64,
    teachers: [TeacherPolicy; 2],
    /// `[walk, recover]` pools of `cfg.envs_per_behavior` envs each.
    pools: [TeacherEnv; 2],
    /// Each teacher's actions in each pool's action units: `[pool][teacher]`.
    units: [[LabelUnits; 2]; 2],
    student: Student,
    ckpts: Checkpoints,
    summary: DistillSummary,
}

impl Algorithm for DistillStage<'_> {
    fn iteration(&mut self, it: u64) -> Result<Iteration> {
        let (cfg, teachers, pools, units, student) = (
            self.cfg,
            &self.teachers,
            &mut self.pools,
            &mut self.units,
            &mut self.student,
        );
        let n = cfg.envs_per_behavior;
        let teacher_w = pools[0].actor_obs_dim();
        let a = ahc_sim::NUM_JOINTS;
        let k = cfg.net.moe_experts;
        let t0 = std::time::Instant::now();
        let mut rng = ahc_sim::rng::stream(cfg.seed, it as usize, "distill");
        let mut s = Samples::default();
        let mut sim_s = 0.0;
        let log_std_s = student.log_std();
        let driven = cfg.teacher_driven_envs(it);
        for _ in 0..cfg.steps_per_env {
            for (pi, pool) in pools.iter_mut().enumerate() {
                let obs_t = pool.actor_obs().to_vec(); // [n, teacher_w]
                let rows = student_rows(&pool.env.history, &pool.env.obs, n); // [n, student_w]
                student.norm.update(&rows);
                let (mean, _) = student.infer(&rows);
                let label = select_teacher(&pool.env.base_heights(), cfg.height_threshold);
                // `[teacher][env]`: env -> teacher units at the state this step starts in.
                let factors: [Vec<f64>; 2] = std::array::from_fn(|b| {
                    let u = &units[pi][b];
                    pool.env
                        .slots()
                        .iter()
                        .map(|slot| u.factor_at(slot.sim.state()))
                        .collect()
                });
                let mut target = vec![0.0f32; n * a];
                let mut target_ls = vec![0.0f32; n * a];
                for (b, teacher) in teachers.iter().enumerate() {
                    let idx: Vec<usize> = (0..n).filter(|&i| label[i] as usize == b).collect();
                    if idx.is_empty() {
                        continue;
                    }
                    // Labels in the student's action units (a teacher may use another scale,
                    // or another posture schedule: `LabelUnits`).
                    let mut rows_t = gather_rows(&obs_t, teacher_w, &idx);
                    for (row, &i) in rows_t.chunks_mut(teacher_w).zip(&idx) {
                        units[pi][b].to_teacher_row(i, row);
                    }
                    let m = teacher.mean(&rows_t);
                    for (j, &i) in idx.iter().enumerate() {
                        let f = factors[b][i];
                        let ln_f = f.ln() as f32;
                        for k in 0..a {
                            target[i * a + k] = (m[j * a + k] as f64 / f) as f32;
                            target_ls[i * a + k] = teacher.log_std()[k] - ln_f;
                        }
                    }
                }
                s.rows.extend_from_slice(&rows);
                s.target_mean.extend_from_slice(&target);
                s.target_log_std.extend_from_slice(&target_ls);
                s.label.extend_from_slice(&label);
                s.pool.extend(std::iter::repeat_n(pi as u8, n));
                let mut actions = mean;
                if cfg.sample_actions {
                    for (j, v) in actions.iter_mut().enumerate() {
                        *v += log_std_s[j % a].exp() * standard_normal(&mut rng);
                    }
                }
                // DAgger's beta: the first `driven` envs act with their teacher's label.
                actions[..driven * a].copy_from_slice(&target[..driven * a]);
                let ts = std::time::Instant::now();
                pool.step(&actions)?;
                sim_s += ts.elapsed().as_secs_f64();
                for (u, f) in units[pi].iter_mut().zip(&factors) {
                    for (i, &f) in f.iter().enumerate() {
                        u.record(i, f);
                    }
                }
            }
        }
        let collect_s = t0.elapsed().as_secs_f64();
        let tu = std::time::Instant::now();
        train(student, &s, cfg, &mut rng);
        let update_s = tu.elapsed().as_secs_f64();
        let st = evaluate(student, &s, cfg, k);

        let mut row = BTreeMap::new();
        for (b, name) in BEHAVIORS.iter().enumerate() {
            row.insert(format!("distill/loss_{name}"), st.loss[b]);
            row.insert(format!("distill/mse_{name}"), st.mse[b]);
            row.insert(format!("distill/kl_{name}"), st.kl[b]);
            for e in 0..k {
                row.insert(format!("gate/{name}/expert_{e}"), st.gate[b][e]);
            }
            // Share of the pool's states labelled by the walking teacher.
            let in_pool: Vec<&u8> = s
                .label
                .iter()
                .zip(&s.pool)
                .filter(|(_, p)| **p as usize == b)
                .map(|(l, _)| l)
                .collect();
            let walk_share =
                in_pool.iter().filter(|l| ***l == 0).count() as f64 / in_pool.len().max(1) as f64;
            row.insert(format!("select/{name}_pool/walk_teacher_share"), walk_share);
            let ep = pools[b].env.drain_episodes();
            row.insert(format!("{name}_pool/episode/count"), ep.count as f64);
            row.insert(
                format!("{name}_pool/episode/length"),
                ep.if_ended(ep.mean_length),
            );
            row.insert(
                format!("{name}_pool/episode/stood_share"),
                ep.if_ended(ep.stood_share),
            );
            row.insert(
                format!("{name}_pool/episode/final_head_height"),
                ep.if_ended(ep.mean_final_head_height),
            );
            // The recovery evaluation's rule (up at the time-out, no fall after standing on
            // the way), which `stood_share` does not see: a student that rises, falls back to
            // a kneel and half-rises again counts as stood.
            row.insert(
                format!("{name}_pool/episode/recovered_share"),
                ep.if_ended(ep.recovered_share),
            );
            row.insert(
                format!("{name}_pool/episode/falls_after_standing"),
                ep.if_ended(ep.mean_falls_after_standing),
            );
            row.insert(
                format!("{name}_pool/episode_term/track_lin_vel"),
                ep.term_means
                    .get("track_lin_vel")
                    .copied()
                    .unwrap_or(f64::NAN),
            );
        }
        let steps = (2 * n * cfg.steps_per_env) as f64;
        let total = t0.elapsed().as_secs_f64();
        row.insert(
            "distill/teacher_action_share".into(),
            driven as f64 / n as f64,
        );
        row.insert("perf/steps_per_second".into(), steps / total);
        row.insert("perf/simulation_seconds".into(), sim_s);
        row.insert("perf/inference_seconds".into(), collect_s - sim_s);
        row.insert("perf/update_seconds".into(), update_s);
        let mean_loss = 0.5 * (st.loss[0] + st.loss[1]);
        if it == self.start {
            self.summary.first_loss = mean_loss;
        }
        self.summary.last_loss = mean_loss;
        let status = format!(
            "loss walk {:.4} recover {:.4} | {:.0} steps/s | sim {sim_s:.1} s, inference {:.1} s, update {update_s:.1} s",
            st.loss[0],
            st.loss[1],
            steps / total,
            collect_s - sim_s
        );
        Ok(Iteration { row, status })
    }

    fn save(&mut self, done: u64) -> Result<()> {
        let (pools, units) = (&self.pools, &self.units);
        let state = DistillRunState {
            envs: [pools[0].env.snapshot()?, pools[1].env.snapshot()?],
            label_units: std::array::from_fn(|p| std::array::from_fn(|b| units[p][b].state())),
        };
        save_student(&self.student, &run_state_bytes(&state)?, &self.ckpts, done)
    }
}

/// `epochs` passes of `minibatches` Adam steps over the samples.
fn train(student: &mut Student, s: &Samples, cfg: &DistillConfig, rng: &mut impl Rng) {
    let (w, a) = (student.input_dim, student.action_dim);
    let total = s.label.len();
    let mb = total / cfg.minibatches;
    let mut x = s.rows.clone();
    student.norm.normalize(&mut x);
    let dev = ahc_nn::autodiff_device();
    let mut order: Vec<usize> = (0..total).collect();
    for _ in 0..cfg.epochs {
        order.shuffle(rng);
        for chunk in order.chunks_exact(mb) {
            let xs = gather_rows(&x, w, chunk);
            let tm = gather_rows(&s.target_mean, a, chunk);
            let tl = gather_rows(&s.target_log_std, a, chunk);
            let model = student.model.take().expect("model present");
            let (mean, _) = model.forward(t2(&xs, mb, w, &dev));
            let (mse, kl) = mse_and_kl(
                mean,
                model.log_std(),
                t2(&tm, mb, a, &dev),
                t2(&tl, mb, a, &dev),
            );
            let loss = mse.mean().mul_scalar(cfg.mse_coef) + kl.mean().mul_scalar(cfg.kl_coef);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            student.model = Some(student.optim.step(cfg.learning_rate, model, grads));
        }
    }
    student.invalidate();
}

/// Per-behavior means after the update.
struct EvalStats {
    loss: [f64; 2],
    mse: [f64; 2],
    kl: [f64; 2],
    gate: [Vec<f64>; 2],
}

fn evaluate(student: &mut Student, s: &Samples, cfg: &DistillConfig, k: usize) -> EvalStats {
    let (w, a) = (student.input_dim, student.action_dim);
    let total = s.label.len();
    let mut x = s.rows.clone();
    student.norm.normalize(&mut x);
    let dev = ahc_nn::device();
    let model = student.model().valid();
    let mut st = EvalStats {
        loss: [0.0; 2],
        mse: [0.0; 2],
        kl: [0.0; 2],
        gate: [vec![0.0; k], vec![0.0; k]],
    };
    let mut count = [0usize; 2];
    let chunk = 4096;
    for c0 in (0..total).step_by(chunk) {
        let c1 = (c0 + chunk).min(total);
        let m = c1 - c0;
        let (mean, gate) = model.forward(t2(&x[c0 * w..c1 * w], m, w, &dev));
        let (mse, kl) = mse_and_kl(
            mean,
            model.log_std(),
            t2(&s.target_mean[c0 * a..c1 * a], m, a, &dev),
            t2(&s.target_log_std[c0 * a..c1 * a], m, a, &dev),
        );
        let (mse, kl, gate) = (vals(mse), vals(kl), vals(gate));
        for j in 0..m {
            let b = s.label[c0 + j] as usize;
            count[b] += 1;
            st.mse[b] += f64::from(mse[j]);
            st.kl[b] += f64::from(kl[j]);
            for e in 0..k {
                st.gate[b][e] += f64::from(gate[j * k + e]);
            }
        }
    }
    for b in 0..2 {
        let c = count[b] as f64;
        if count[b] == 0 {
            st.mse[b] = f64::NAN;
            st.kl[b] = f64::NAN;
            st.gate[b].iter_mut().for_each(|g| *g = f64::NAN);
        } else {
            st.mse[b] /= c;
            st.kl[b] /= c;
            st.gate[b].iter_mut().for_each(|g| *g /= c);
        }
        st.loss[b] = f64::from(cfg.mse_coef) * st.mse[b] + f64::from(cfg.kl_coef) * st.kl[b];
    }
    st
}

/// Files of a student checkpoint.
/// Saves the student with `run_state` (the pools' [`EnvSnapshot`]s, [`RUN_STATE_FILE`]).
pub fn save_student(
    student: &Student,
    run_state: &[u8],
    ckpts: &Checkpoints,
    iteration: u64,
) -> Result<()> {
    ckpts.save(
        iteration,
        &[
            (
                "student.safetensors",
                ahc_nn::checkpoint::to_bytes(student.model())?,
            ),
            (
                "optimizer.bpk",
                ahc_nn::optim_state::to_bytes(&student.optim)?,
            ),
            ("student_norm.json", norm_bytes(&student.norm)),
            ("iteration.txt", iteration.to_string().into_bytes()),
            (RUN_STATE_FILE, run_state.to_vec()),
        ],
    )?;
    Ok(())
}

/// Restores a student checkpoint folder; errors name the file.
pub fn load_student(student: &mut Student, dir: &Path) -> Result<()> {
    let path = dir.join("student.safetensors");
    let bytes = std::fs::read(&path).map_err(TrainError::at(&path))?;
    let model = student.model.take().expect("model present");
    student.model = Some(ahc_nn::checkpoint::from_bytes(model, bytes, &path)?);
    restore_optimizer(&mut student.optim, dir, "optimizer.bpk")?;
    student.norm = read_norm(dir, "student_norm.json", student.input_dim)?;
    student.invalidate();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn teacher_is_chosen_by_base_height() {
        let h = [0.75, 0.51, 0.5, 0.2, 0.0];
        assert_eq!(select_teacher(&h, 0.5), [0, 0, 1, 1, 1]);
        assert_eq!(select_teacher(&h, 0.1), [0, 0, 0, 0, 1]);
    }
}
