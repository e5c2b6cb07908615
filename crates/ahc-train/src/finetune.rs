//! `ahc finetune`: multi-task PPO fine-tuning of the distilled student (the paper's "RL
//! Fine-Tuning", Algorithm 1): one task worker per behavior (rank r runs task r mod 2: walk,
//! recover), each with its own envs on the terrain grid with the curriculum, its own critics,
//! its own AMP discriminator, and the one shared actor updated by the main worker with PCGrad
//! (see [`crate::shared_ac`]).
//!
//! Workers are threads of this process (default), or MPI ranks when launched by `mpirun`
//! (`mpirun -np 2 ahc finetune ...`; more ranks add envs to the tasks). The same seed gives
//! the same parameters in both.
//!
//! Run directory (rank 0 writes it): `config.toml`, `metrics.csv` with per-task columns
//! (`walk/...`, `recover/...`) and `pcgrad/cos_before`, `pcgrad/cos_after` (the paper's
//! Table 2), `checkpoints/ckpt_N` (actor + its Adam state + normalizer); each worker keeps its
//! critics and discriminator in `workers/rank_R/checkpoints/ckpt_N`, saved before the actor's,
//! so a complete actor checkpoint N implies complete worker checkpoints N.

use crate::error::{Result, TrainError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::teacher_env::TeacherEnv;
use ahc_env::VecEnv;
use ahc_exchange::{Exchange, ThreadGroup, gather_named, share_from_root};
use ahc_nn::{Critics, MoeActor};
use ahc_rl::env::VecEnvironment;
use ahc_rl::ppo::{Ppo, PpoConfig};
use ahc_run::checkpoints::Checkpoints;

use crate::amp::{Amp, AmpEnv};
use crate::finetune_config::FinetuneConfig;
use crate::run_setup::{
    RUN_STATE_FILE, norm_bytes, open_run, read_norm, read_run_state, restore_optimizer,
    run_state_bytes,
};
use crate::runner::{self, Algorithm, Iteration, Schedule};
use crate::shared_ac::{CriticMode, ExchangeStats, SharedAc, SharedAcParts};
use crate::task_env::TaskEnv;

/// A task worker's behavior: rank r runs `Task::of_rank(r)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    Walk,
    Recover,
}

impl Task {
    /// In index order (the index is the one `SharedAc::rank_tasks` groups gradients by).
    pub const ALL: [Task; 2] = [Task::Walk, Task::Recover];

    /// Even ranks walk, odd ranks recover (more ranks add envs to the tasks).
    pub fn of_rank(rank: usize) -> Self {
        Self::ALL[rank % 2]
    }

    /// The metrics prefix and the name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Task::Walk => "walk",
            Task::Recover => "recover",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

#[derive(Clone, Debug, Default)]
pub struct FinetuneSummary {
    pub iterations_done: u64,
    pub run_dir: PathBuf,
    /// Mean cosine similarity of the task gradients before / after surgery, last iteration.
    pub cos_before: f64,
    pub cos_after: f64,
}

/// Runs fine-tuning: as this MPI rank when launched by mpirun, else as two threads.
pub fn finetune(
    cfg: FinetuneConfig,
    out: &Path,
    resume: bool,
    command: Vec<String>,
    max_seconds: Option<f64>,
) -> Result<Option<FinetuneSummary>> {
    cfg.validate()?;
    if ahc_exchange::launched_under_mpi() {
        let ex = ahc_exchange::MpiExchange::init()?.ok_or_else(|| {
            ahc_exchange::ExchangeError::Mpi(
                "mpirun's environment is set but MPI did not start".into(),
            )
        })?;
        return worker(&cfg, out, resume, command, Box::new(ex), max_seconds);
    }
    let mut eps = ThreadGroup::new(2).into_iter();
    let (e0, e1) = (eps.next().expect("2"), eps.next().expect("2"));
    std::thread::scope(|s| {
        let c1 = command.clone();
        let cfg1 = &cfg;
        let h = std::thread::Builder::new()
            .name("ahc-worker-1".into())
            .spawn_scoped(s, move || {
                worker(cfg1, out, resume, c1, Box::new(e1), max_seconds)
            })
            .map_err(|e| TrainError::Text(format!("cannot start the second worker: {e}")))?;
        let r0 = worker(&cfg, out, resume, command, Box::new(e0), max_seconds);
        let r1 = h
            .join()
            .map_err(|_| TrainError::Text("the recover worker panicked".into()))?;
        // Report the root cause: a worker's own error before the other's "peer gone".
        match (r0, r1) {
            (Ok(s), Ok(_)) => Ok(s),
            (Err(e0), Err(e1)) => Err(if e0.is_peer_gone() { e1 } else { e0 }),
            (Err(e), _) | (_, Err(e)) => Err(e),
        }
    })
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(TrainError::at(path))
}

use ahc_nn::optim_state::to_bytes as optim_bytes;

fn worker(
    cfg: &FinetuneConfig,
    out: &Path,
    resume: bool,
    command: Vec<String>,
    mut ex: Box<dyn Exchange>,
    max_seconds: Option<f64>,
) -> Result<Option<FinetuneSummary>> {
    let wall = std::time::Instant::now();
    let (rank, size) = (ex.rank(), ex.size());
    let rank_tasks: Vec<usize> = (0..size).map(|r| Task::of_rank(r).index()).collect();
    let task = Task::of_rank(rank);
    // Rank 0 creates or reopens the run; the others wait for it.
    let opened = if rank == 0 {
        Some(open_run(cfg, cfg.seed, out, resume, command))
    } else {
        None
    };
    let start = match &opened {
        Some(Ok((_, s))) => share_from_root(ex.as_mut(), *s as f64)?,
        Some(Err(_)) => share_from_root(ex.as_mut(), -1.0)?,
        None => share_from_root(ex.as_mut(), 0.0)?,
    };
    if start < 0.0 {
        return match opened {
            Some(Err(e)) => Err(e),
            _ => Err(TrainError::run(
                out,
                "rank 0 could not open the run directory",
            )),
        };
    }
    let start = start as u64;

    // The task's env on the terrain grid, with AMP.
    let (env_cfg, amp_cfg) = match task {
        Task::Walk => (cfg.walk_env.clone(), cfg.walk_amp.clone()),
        Task::Recover => (cfg.recover_env.clone(), cfg.recover_amp.clone()),
    };
    let seed = cfg.seed + 1000 * rank as u64;
    let randomization = env_cfg.randomization.clone();
    let vec_env = VecEnv::new(env_cfg, cfg.envs_per_task, cfg.threads, seed)?;
    let env_weights = vec_env.group_weights();
    let teacher_env = TeacherEnv::new(vec_env);
    let student_dim = teacher_env.history_dim() + teacher_env.env.obs_dim();
    let clips = crate::amp::reference_clips(&amp_cfg)?;
    // Seeded, not burn's process-global RNG: threads and MPI ranks start alike.
    let amp = Amp::new(amp_cfg, &cfg.net, clips, seed)?;
    let amp_env = AmpEnv::new(teacher_env, amp)?;
    let groups = amp_env.group_names().len();
    let weights = if task == Task::Recover && !cfg.recover_group_weights.is_empty() {
        cfg.recover_group_weights.clone()
    } else {
        env_weights
    };
    if weights.len() != groups {
        return Err(TrainError::config(
            "recover_group_weights",
            format!("{weights:?}"),
            format!("{} entries for {groups} reward groups", weights.len()),
        ));
    }
    let sum = (cfg.critics == CriticMode::Shared).then(|| weights.clone());
    let mut env = TaskEnv::new(amp_env, sum)?;
    let critic_groups = env.group_names().len();
    let ppo_cfg = PpoConfig {
        group_weights: if cfg.critics == CriticMode::Behavior && critic_groups > 1 {
            weights
        } else {
            Vec::new()
        },
        ..cfg.ppo.clone()
    };

    // The shared actor: the student (or this run's newest checkpoint when resuming).
    let dev = ahc_nn::autodiff_device();
    // Ids from the parameters' paths: the actor's Adam state is keyed by them (resume).
    let actor = ahc_nn::flat::path_ids(MoeActor::new(
        &cfg.student_net,
        student_dim,
        ahc_sim::NUM_JOINTS,
        &dev,
    ));
    let actor_dir = if start > 0 {
        checkpoint_at(out, start)?
    } else {
        Checkpoints::new(&cfg.from, 0)
            .latest()
            .ok_or_else(|| TrainError::run(&cfg.from, "no complete distillation checkpoint"))?
            .1
    };
    let p = actor_dir.join("student.safetensors");
    let actor = ahc_nn::checkpoint::from_bytes(actor, read(&p)?, &p)?;
    let actor_norm = read_norm(&actor_dir, "student_norm.json", student_dim)?;
    let critic_dim = env.critic_obs_dim();
    let mut ac = SharedAc::new(SharedAcParts {
        actor,
        actor_norm,
        net: cfg.net.clone(),
        env_actor_dim: env.actor_obs_dim(),
        critic_dim,
        critic_floor: crate::teacher_ac::privileged_floor(critic_dim, &randomization),
        groups: critic_groups,
        exchange: ex,
        rank_tasks: rank_tasks.clone(),
        surgery: cfg.surgery.into(),
        critic_mode: cfg.critics,
        actor_learning_rate: cfg.actor_learning_rate,
        max_grad_norm: cfg.ppo.max_grad_norm,
        seed: cfg.seed,
    });
    let worker_dir = out.join("workers").join(format!("rank_{rank}"));
    // One more worker checkpoint than actor checkpoints: a kill between a worker's save of
    // iteration N+1 and the actor's leaves the worker's N, where the resume starts.
    let worker_keep = if cfg.keep_checkpoints == 0 {
        0
    } else {
        cfg.keep_checkpoints + 1
    };
    let worker_ckpts = Checkpoints::new(&worker_dir, worker_keep);
    let actor_ckpts = Checkpoints::new(out, cfg.keep_checkpoints);
    let mut learning_rate = None;
    if start > 0 {
        if rank == 0 {
            restore_optimizer(&mut ac.actor_optim, &actor_dir, "optimizer.bpk")?;
        }
        let wd = checkpoint_at(&worker_dir, start)?;
        load_worker(&mut ac, &mut env.amp_env.amp, &wd)?;
        if let Some(s) = read_run_state::<WorkerState>(&wd)? {
            env.amp_env
                .restore(s.env, s.amp_rings)
                .and_then(|()| ac.set_pending_critic_norm(&s.pending_critic_norm))
                .map_err(TrainError::at(&wd.join(RUN_STATE_FILE)))?;
            ac.surgery_rng = s.surgery_rng;
            learning_rate = Some(s.learning_rate);
        }
        if rank == 0 {
            eprintln!("resuming {} at iteration {start}", out.display());
        }
    }

    let mut ppo = Ppo::new(ppo_cfg, &env);
    if let Some(lr) = learning_rate {
        ppo.learning_rate = lr;
    }
    let schedule = Schedule {
        start,
        iterations: cfg.iterations,
        checkpoint_every: cfg.checkpoint_every,
        max_seconds,
        started: wall,
    };
    let mut stage = FinetuneStage {
        summary: FinetuneSummary {
            iterations_done: start,
            run_dir: out.to_path_buf(),
            ..Default::default()
        },
        cfg,
        task,
        rank,
        seed,
        names: env.group_names(),
        env,
        ac,
        ppo,
        worker_ckpts,
        actor_ckpts,
    };
    let log = (rank == 0).then_some((out, "finetune"));
    stage.summary.iterations_done = runner::run(&mut stage, &schedule, log)?;
    Ok((rank == 0).then_some(stage.summary))
}

/// One task worker as the [`runner`] drives it.
struct FinetuneStage<'a> {
    cfg: &'a FinetuneConfig,
    task: Task,
    rank: usize,
    /// This worker's seed (`cfg.seed + 1000 * rank`).
    seed: u64,
    env: TaskEnv,
    /// The critic groups' names.
    names: Vec<String>,
    ac: SharedAc,
    ppo: Ppo,
    worker_ckpts: Checkpoints,
    actor_ckpts: Checkpoints,
    summary: FinetuneSummary,
}

impl Algorithm for FinetuneStage<'_> {
    fn iteration(&mut self, it: u64) -> Result<Iteration> {
        let (cfg, env, ac) = (self.cfg, &mut self.env, &mut self.ac);
        let t0 = std::time::Instant::now();
        let mut rng = ahc_sim::rng::stream(self.seed, it as usize, "finetune");
        ac.stats = ExchangeStats::default();
        let st = self
            .ppo
            .iteration(env, ac, &mut rng)
            .map_err(|e| TrainError::Worker {
                rank: self.rank,
                task: self.task.name(),
                source: Box::new(e),
            })?;
        let amp_st = env.amp_env.amp.update(&mut rng)?;
        let ep = env.amp_env.inner.env.drain_episodes();
        let level = env.amp_env.inner.env.mean_level();
        let t = self.task.name();
        let mut row = BTreeMap::new();
        for (g, name) in self.names.iter().enumerate() {
            row.insert(format!("{t}/reward/{name}"), st.mean_reward[g]);
            row.insert(format!("{t}/value_loss/{name}"), st.value_loss[g]);
        }
        // Every column in every row (NaN when no episode ended): the CSV's first row fixes them.
        for name in env.amp_env.group_names() {
            let v = ep.group_means.get(&name).copied().unwrap_or(f64::NAN);
            row.insert(format!("{t}/episode_return/{name}"), v);
        }
        row.insert(format!("{t}/episode/count"), ep.count as f64);
        row.insert(format!("{t}/episode/length"), ep.if_ended(ep.mean_length));
        match self.task {
            Task::Recover => {
                row.insert(
                    format!("{t}/episode/stood_share"),
                    ep.if_ended(ep.stood_share),
                );
            }
            Task::Walk => {
                let v = ep.term_means.get("track_lin_vel").copied();
                row.insert(
                    format!("{t}/episode_term/track_lin_vel"),
                    v.unwrap_or(f64::NAN),
                );
            }
        }
        row.insert(
            format!("{t}/terrain/level"),
            level.map_or(f64::NAN, f64::from),
        );
        row.insert(format!("{t}/amp/d_reference"), amp_st.d_reference);
        row.insert(format!("{t}/amp/d_policy"), amp_st.d_policy);
        row.insert(format!("{t}/ppo/kl"), st.kl);
        row.insert(format!("{t}/perf/collect_seconds"), st.collect_seconds);
        row.insert(
            format!("{t}/perf/simulation_seconds"),
            st.simulation_seconds,
        );
        row.insert(
            format!("{t}/perf/inference_seconds"),
            st.collect_seconds - st.simulation_seconds,
        );
        row.insert(format!("{t}/perf/update_seconds"), st.update_seconds);
        let steps = (cfg.envs_per_task * cfg.ppo.steps_per_env) as f64;
        row.insert(
            format!("{t}/perf/steps_per_second"),
            steps / t0.elapsed().as_secs_f64(),
        );
        let s = ac.stats.clone();
        let k = s.updates.max(1) as f64;
        let Some(all) = gather_named(ac.exchange.as_mut(), &row)? else {
            return Ok(Iteration::default());
        };
        let mut merged = BTreeMap::new();
        for m in all {
            merged.extend(m);
        }
        for (name, v) in [
            ("pcgrad/cos_before", s.cos_before / k),
            ("pcgrad/cos_after", s.cos_after / k),
            ("pcgrad/projected_share", s.projected as f64 / k),
            ("perf/exchange_seconds", s.exchange_seconds),
            ("perf/exchange_wait_seconds", s.exchange_wait_seconds),
            ("perf/exchange_step_seconds", s.exchange_step_seconds),
            ("perf/exchange_move_seconds", s.exchange_move_seconds()),
            ("perf/iteration_seconds", t0.elapsed().as_secs_f64()),
        ] {
            merged.insert(name.to_string(), v);
        }
        self.summary.cos_before = s.cos_before / k;
        self.summary.cos_after = s.cos_after / k;
        // Each task's mean reward per step, summed over its critic groups.
        let reward = |task: Task| -> f64 {
            let prefix = format!("{}/reward/", task.name());
            merged
                .iter()
                .filter(|(name, _)| name.starts_with(&prefix))
                .map(|(_, v)| v)
                .sum()
        };
        let status = format!(
            "cos {:+.3} -> {:+.3} | walk r {:.4} | recover r {:.4} | exchange {:.2} s",
            s.cos_before / k,
            s.cos_after / k,
            reward(Task::Walk),
            reward(Task::Recover),
            s.exchange_seconds
        );
        Ok(Iteration {
            row: merged,
            status,
        })
    }

    /// Every worker stops at the same iteration: when rank 0 is past the budget.
    fn stop(&mut self, late: bool) -> Result<bool> {
        let late = f64::from(u8::from(late));
        Ok(share_from_root(self.ac.exchange.as_mut(), late)? > 0.0)
    }

    fn save(&mut self, done: u64) -> Result<()> {
        let (env, ac) = (&self.env, &mut self.ac);
        let state = WorkerState {
            env: env.amp_env.inner.env.snapshot()?,
            amp_rings: env.amp_env.rings(),
            learning_rate: self.ppo.learning_rate,
            pending_critic_norm: ac.pending_critic_norm().to_vec(),
            surgery_rng: ac.surgery_rng.clone(),
        };
        save_worker(ac, &env.amp_env.amp, &state, &self.worker_ckpts, done)?;
        ac.exchange.barrier()?;
        if self.rank == 0 {
            save_actor(ac, &self.actor_ckpts, done)?;
        }
        ac.exchange.barrier()?;
        Ok(())
    }
}

/// The complete checkpoint of `iteration` in run directory `run`; an error names the run
/// when it is missing.
fn checkpoint_at(run: &Path, iteration: u64) -> Result<PathBuf> {
    Checkpoints::new(run, 0)
        .list()
        .into_iter()
        .find(|(it, _)| *it == iteration)
        .map(|(_, d)| d)
        .ok_or_else(|| {
            TrainError::run(
                run,
                format!("no complete checkpoint of iteration {iteration}"),
            )
        })
}

fn save_actor(ac: &SharedAc, ckpts: &Checkpoints, iteration: u64) -> Result<()> {
    ckpts.save(
        iteration,
        &[
            (
                "student.safetensors",
                ahc_nn::checkpoint::to_bytes(ac.actor())?,
            ),
            ("optimizer.bpk", optim_bytes(&ac.actor_optim)?),
            ("student_norm.json", norm_bytes(&ac.actor_norm)),
            ("iteration.txt", iteration.to_string().into_bytes()),
        ],
    )?;
    Ok(())
}

/// What a worker carries across iterations besides weights, optimizers and normalizers (its
/// [`RUN_STATE_FILE`]): the env, the AMP windows, the adapted learning rate, the critic
/// statistics of the next rollout and PCGrad's order RNG.
#[derive(serde::Serialize, serde::Deserialize)]
struct WorkerState {
    env: ahc_env::vec_env::EnvSnapshot,
    amp_rings: Vec<Vec<[f32; ahc_sim::NUM_JOINTS]>>,
    learning_rate: f64,
    pending_critic_norm: Vec<f64>,
    surgery_rng: rand_pcg::Pcg64,
}

fn save_worker(
    ac: &SharedAc,
    amp: &Amp,
    state: &WorkerState,
    ckpts: &Checkpoints,
    iteration: u64,
) -> Result<()> {
    ckpts.save(
        iteration,
        &[
            (
                "critics.safetensors",
                ahc_nn::checkpoint::to_bytes(ac.critics())?,
            ),
            ("critic_optimizer.bpk", optim_bytes(&ac.critic_optim)?),
            ("critic_norm.json", norm_bytes(&ac.critic_norm)),
            (
                "discriminator.safetensors",
                ahc_nn::checkpoint::to_bytes(amp.disc.as_ref().expect("discriminator"))?,
            ),
            ("discriminator_optimizer.bpk", amp.optimizer_bytes()?),
            ("amp_norm.json", norm_bytes(&amp.norm)),
            (RUN_STATE_FILE, run_state_bytes(state)?),
        ],
    )?;
    Ok(())
}

fn load_worker(ac: &mut SharedAc, amp: &mut Amp, dir: &Path) -> Result<()> {
    let p = dir.join("critics.safetensors");
    let critics: Critics = ac.critics.take().expect("critics present");
    ac.critics = Some(ahc_nn::checkpoint::from_bytes(critics, read(&p)?, &p)?);
    restore_optimizer(&mut ac.critic_optim, dir, "critic_optimizer.bpk")?;
    ac.critic_norm = read_norm(dir, "critic_norm.json", ac.critic_norm.dim)?;
    ac.sync_pending_norms();
    let p = dir.join("discriminator.safetensors");
    let disc = amp.disc.take().expect("discriminator present");
    amp.disc = Some(ahc_nn::checkpoint::from_bytes(disc, read(&p)?, &p)?);
    amp.load_optimizer(&dir.join("discriminator_optimizer.bpk"))?;
    amp.norm = read_norm(dir, "amp_norm.json", amp.norm.dim)?;
    amp.refresh_scorer();
    Ok(())
}
