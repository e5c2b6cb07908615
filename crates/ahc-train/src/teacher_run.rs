//! `ahc train`: a stage-1 teacher (walk or recover) trained with PPO, with a self-describing run
//! directory, CSV and TensorBoard metrics, atomic checkpoints and resume.
//!
//! Resume semantics: weights, normalizers and Adam's state come back from the newest complete
//! checkpoint and the iteration counter continues; the run state (`RunState`) brings back
//! every env's episode, RNG and curricula, so the run goes on as if it had never stopped.
//! Each iteration draws its update randomness from `stream(seed, iteration)`. The loop itself
//! is the [`runner`]'s.

use crate::error::{Result, TrainError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::teacher_env::TeacherEnv;
use ahc_env::vec_env::CurriculumState;
use ahc_env::{EnvConfig, TaskKind, VecEnv};
use ahc_nn::NetConfig;
use ahc_rl::env::VecEnvironment;
use ahc_rl::ppo::{Ppo, PpoConfig};
use ahc_run::checkpoints::Checkpoints;
use serde::{Deserialize, Serialize};

use crate::amp::{Amp, AmpConfig, AmpEnv};
use crate::run_setup::{
    RUN_STATE_FILE, norm_bytes, open_run, read_norm, read_run_state, run_state_bytes,
};
use crate::runner::{self, Algorithm, Iteration, Schedule};
use crate::teacher_ac::{TeacherAc, teacher};

/// Everything a teacher run needs; written to `config.toml` in the run directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Which preset the values started from (informative).
    pub preset: String,
    /// Seed of every random stream of the run (envs, initial weights, minibatches).
    pub seed: u64,
    pub num_envs: usize,
    /// PPO iterations in total.
    pub iterations: u64,
    /// Iterations between checkpoints.
    pub checkpoint_every: u64,
    /// Checkpoints kept (0 = all).
    pub keep_checkpoints: usize,
    /// Simulation threads (0 = one per core).
    pub threads: usize,
    /// Shards of each PPO minibatch whose gradients are computed on parallel threads and summed
    /// into one Adam step (1 = one thread). A number of the config, not of the machine: the
    /// same value gives the same run anywhere; another value changes it by float rounding.
    #[serde(default = "default_update_shards")]
    pub update_shards: usize,
    /// A teacher run of the same task and network sizes whose newest checkpoint's actor,
    /// critics and normalizers a new run starts from, its actions converted to this run's
    /// upright action scale (`warm_start`); unset: fresh weights. Ignored on resume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_from: Option<PathBuf>,
    pub env: EnvConfig,
    pub ppo: PpoConfig,
    pub net: NetConfig,
    pub amp: AmpConfig,
}

fn default_update_shards() -> usize {
    2
}

/// The named presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// The paper: 4096 envs, its network sizes, 10k iterations (a GPU machine's budget).
    Paper,
    /// What 2 cores can run: 512 envs x 24 steps, the small networks of `NetConfig::cpu()`, the
    /// randomization curriculum, AMP off (see `TrainConfig::preset`).
    Cpu,
}

impl TrainConfig {
    pub fn preset(task: TaskKind, preset: Preset) -> Self {
        let mut env = EnvConfig::for_task(task);
        // Both presets: the envs' first episodes end at random times (out of lockstep).
        env.random_initial_episode_length = true;
        let mut ppo = PpoConfig::default();
        let mut amp = match task {
            TaskKind::Walk => AmpConfig::default(),
            TaskKind::Recover => AmpConfig {
                alpha: 50.0,
                group: "style".into(),
                clip_prefix: "standup".into(),
                ..AmpConfig::default()
            },
        };
        match preset {
            Preset::Paper => Self {
                amp,
                preset: "paper".into(),
                seed: 0,
                num_envs: 4096,
                iterations: 10_000,
                checkpoint_every: 100,
                keep_checkpoints: 5,
                threads: 0,
                update_shards: default_update_shards(),
                init_from: None,
                env,
                ppo,
                net: NetConfig::paper(),
            },
            Preset::Cpu => {
                env.obs_noise.enabled = true;
                let mut net = NetConfig::cpu();
                // 512 envs x 24 steps: 12,288 samples per iteration (64 x 32 learned nothing).
                let num_envs = 512;
                ppo.steps_per_env = 24;
                let iterations = if task == TaskKind::Walk {
                    // rsl_rl's initial std 1.0 makes the paper's smoothness penalties (action
                    // rate and smoothness, joint acceleration, torque limits) about 30 times
                    // the tracking reward, so the clipped walk reward is 0 on nearly every
                    // step and 64 envs learn nothing. Measured, 4 min on 2 cores: std 1.0 ->
                    // episodes of 43 steps, tracking 0.57; std 0.3 -> 63 steps, tracking 0.90.
                    net.init_std = 0.3;
                    // The learning signal measured to work (docs/results, "standing"): no clip
                    // at zero, a survival bonus worth more than the early penalties, the
                    // paper's fixed learning rate (rsl_rl's KL rule held the rate near 1e-5 at
                    // this std), 512 envs x 24 steps. Zero command, no dynamics randomization:
                    // 95 % of episodes reach the 20 s time-out after 3.2e6 env steps.
                    env.walk.only_positive_rewards = false;
                    env.walk.scales.insert("alive".into(), 2.0);
                    ppo.adaptive_lr = false;
                    ppo.learning_rate = 1e-3;
                    2000 // 2.5e7 env steps
                } else {
                    // The recipe that trained `policies/recover-teacher` from scratch (KS then
                    // KSL, docs/results sessions 28-32: 0.92 of the paper's plane trials at
                    // 3.56e7 env steps, nominal robot; its config.toml is this preset at
                    // seed 7). Each choice was measured against HoST's set-up there:
                    // - HoST's initial action scale, 1.0, on the paper's convention
                    //   `q_default + alpha a` (at 0.25 a kneel needs |a| of 5-9), scheduled by
                    //   posture down to 0.075 standing (`sim.upright_action_scale`: standing
                    //   still at 1.0 is a spring the policy cannot hold), the legs and shins in
                    //   the posture; distillation converts its labels state by state
                    //   (`crate::label_units`).
                    env.sim.action_scale = 1.0;
                    env.sim.upright_action_scale = Some(0.075);
                    env.sim.upright_leg_band = [0.6, 1.3];
                    env.sim.upright_shin_band = Some([0.35, 0.6]);
                    // - Starts: 20 % standing (crouched up to the deepest pose: balance first),
                    //   40 % along the last part of the reference clips' way up (a reverse
                    //   curriculum moves their lower end back), 20 % from the policy's own
                    //   earlier ways up, the rest fallen.
                    env.recover.standing_start_share = 0.2;
                    env.recover.standing_start_crouch = 1.0;
                    env.recover.clip_start_share = 0.4;
                    env.recover.clip_start_phase = [0.6, 1.0];
                    env.recover.replay_start_share = 0.2;
                    // - No lift: HoST's upward force taught kneeling and sitting (sessions
                    //   19-20) and the teacher rose without it.
                    env.recover.force_curriculum.enabled = false;
                    // - The style group's angular-velocity row at HoST's weight.
                    env.recover.scales.insert("style_ang_vel_xy".into(), 1.0);
                    // - A fixed rate, lowered once (3e-4 collapsed at about 1.4e7 env steps),
                    //   no entropy bonus, mirrored samples (`ppo.symmetry`).
                    ppo.adaptive_lr = false;
                    ppo.learning_rate = 3e-4;
                    ppo.learning_rate_schedule = vec![(1161, 1e-4)];
                    ppo.entropy_coef = 0.0;
                    ppo.symmetry = true;
                    2900 // 3.56e7 env steps: the shipped teacher's checkpoint
                };
                // Both tasks: the randomization table reached through its curriculum (the full table from iteration 0 is what the walker never
                // learned under), and no AMP: the style reward (alpha 5 x dt = 0.1 per step at
                // most) would outweigh the walker's survival and tracking terms (about 0.07),
                // and AMP on this budget is not measured yet.
                env.randomization.curriculum.enabled = true;
                amp.enabled = false;
                // A guard against one runaway iteration (see `PpoConfig::max_kl`): the walker's
                // iterations averaged KL 0.1-0.3 at the fixed rate 1e-3 until one reached 2.7.
                ppo.max_kl = 0.5;
                Self {
                    amp,
                    preset: "cpu".into(),
                    seed: 0,
                    num_envs,
                    iterations,
                    checkpoint_every: 20,
                    keep_checkpoints: 3,
                    threads: 0,
                    update_shards: default_update_shards(),
                    init_from: None,
                    env,
                    ppo,
                    net,
                }
            }
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.env.validate()?;
        self.ppo.validate()?;
        self.net.validate()?;
        crate::error::require_positive(&[
            ("num_envs", self.num_envs as u64),
            ("iterations", self.iterations),
            ("checkpoint_every", self.checkpoint_every),
            ("update_shards", self.update_shards as u64),
        ])?;
        crate::error::require_minibatches_divide(
            self.ppo.minibatches,
            "num_envs * ppo.steps_per_env",
            self.num_envs * self.ppo.steps_per_env,
        )?;
        Ok(())
    }
}

/// What a finished (or interrupted) run reports.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub iterations_done: u64,
    pub first_reward: Vec<f64>,
    pub last_reward: Vec<f64>,
    pub run_dir: PathBuf,
}

/// Trains a teacher into `out` (new run) or continues `out` (resume).
pub fn train(
    cfg: TrainConfig,
    out: &Path,
    resume: bool,
    command: Vec<String>,
) -> Result<RunSummary> {
    train_until(cfg, out, resume, command, None)
}

/// Like [`train`], stopping (with a checkpoint) after the first iteration that ends past
/// `max_seconds` of wall time, if given.
pub fn train_until(
    cfg: TrainConfig,
    out: &Path,
    resume: bool,
    command: Vec<String>,
    max_seconds: Option<f64>,
) -> Result<RunSummary> {
    let wall_start = std::time::Instant::now();
    cfg.validate()?;
    // Whatever bad input can break is built and checked before the run directory exists, so a
    // new run that fails to start leaves nothing behind to block its retry.
    let vec_env = VecEnv::new(cfg.env.clone(), cfg.num_envs, cfg.threads, cfg.seed)?;
    let teacher_env = TeacherEnv::new(vec_env);
    let (h, d, p) = (
        teacher_env.history_dim(),
        teacher_env.env.obs_dim(),
        teacher_env.env.privileged_dim(),
    );
    let clips = crate::amp::reference_clips(&cfg.amp)?;
    let amp = Amp::new(cfg.amp.clone(), &cfg.net, clips, cfg.seed)?;
    let mut env = AmpEnv::new(teacher_env, amp)?;
    let groups = env.group_names();
    let terms = env.inner.env.terms();
    let mut ac = teacher(
        &cfg.net,
        h,
        d + p,
        env.critic_obs_dim(),
        env.action_dim(),
        groups.len(),
        cfg.ppo.max_grad_norm,
        cfg.seed,
    );
    ac.update_shards = cfg.update_shards;
    ac.floor_privileged(&cfg.env.randomization);
    // The group weights come from the env config (`env.recover.group_weights`); a config
    // that also sets `ppo.group_weights` must agree with it (older run directories do).
    let weights = env.inner.env.group_weights();
    if !cfg.ppo.group_weights.is_empty() && cfg.ppo.group_weights != weights {
        return Err(TrainError::config(
            "ppo.group_weights",
            format!("{:?}", cfg.ppo.group_weights),
            format!(
                "differs from env.recover.group_weights ({weights:?} in group order \
                 {groups:?}): set the env's weights, the teachers take them from there"
            ),
        ));
    }
    let warm = match (&cfg.init_from, resume) {
        (Some(from), false) => Some(crate::warm_start::warm_start(&mut ac, &cfg, from)?),
        _ => None,
    };
    let (run, start) = open_run(&cfg, cfg.seed, out, resume, command)?;
    if let (true, 0, Some(from)) = (resume, start, &cfg.init_from) {
        // A resumed run that never saved a checkpoint starts as it was meant to.
        eprintln!("{}", crate::warm_start::warm_start(&mut ac, &cfg, from)?);
    }
    if let Some(line) = warm {
        eprintln!("{line}");
    }
    let ckpts = Checkpoints::new(&run.path, cfg.keep_checkpoints);
    let mut learning_rate = None;
    if start > 0 {
        let (_, dir) = ckpts.latest().expect("start > 0 means a checkpoint exists");
        load_checkpoint(&mut ac, &mut env.amp, &dir)?;
        let path = dir.join("curriculum.json");
        let mut episodes_restored = false;
        if let Some(s) = read_run_state::<RunState>(&dir)? {
            let file = dir.join(RUN_STATE_FILE);
            let [a, c] = s.pending_norms;
            let (da, dc) = (ac.actor_norm.dim, ac.critic_norm.dim);
            let mut pending = || -> Result<()> {
                let a = ahc_nn::RunningNorm::from_vec(da, &a)?;
                let c = ahc_nn::RunningNorm::from_vec(dc, &c)?;
                ac.set_pending_norms(a, c)
            };
            pending().map_err(TrainError::at(&file))?;
            learning_rate = Some(s.learning_rate);
            // Episodes saved under another config (a reward term added, AMP switched) do not
            // fit; they are refused before anything changes, and the run goes on from new
            // episodes with everything else of the checkpoint.
            match env.restore(s.env, s.amp_rings) {
                Ok(()) => episodes_restored = true,
                Err(e) => eprintln!(
                    "{}: {e}: the saved episodes do not fit this config (edited since the \
                     checkpoint?): the envs start new episodes",
                    file.display()
                ),
            }
        }
        // Without the env state: at least the curricula go on where they were.
        if !episodes_restored {
            match std::fs::read(&path) {
                Ok(bytes) => {
                    let state: CurriculumState =
                        serde_json::from_slice(&bytes).map_err(TrainError::at(&path))?;
                    env.inner
                        .env
                        .restore_curriculum(state)
                        .map_err(TrainError::at(&path))?;
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => eprintln!(
                    "{}: absent (a checkpoint from before curricula were saved): the curricula \
                     start over",
                    path.display()
                ),
                Err(e) => return Err(TrainError::file(&path, e)),
            }
        }
        eprintln!(
            "resuming {} at iteration {start} from {}",
            run.path.display(),
            dir.display()
        );
    }
    let mut ppo = Ppo::new(
        PpoConfig {
            group_weights: weights,
            ..cfg.ppo.clone()
        },
        &env,
    );
    if learning_rate.is_none() && start > 0 && cfg.ppo.adaptive_lr {
        // No run state (a shipped checkpoint): go on near the adapted rate, the last logged
        // iteration's mean, instead of restarting the KL rule from the initial rate.
        learning_rate = last_logged_rate(&run.path, start);
        if let Some(lr) = learning_rate {
            eprintln!(
                "learning rate {lr:.2e} (the mean of iteration {} in metrics.csv)",
                start - 1
            );
        }
    }
    if let Some(lr) = learning_rate {
        ppo.learning_rate = lr;
    }
    let label = format!("train {:?}", cfg.env.task).to_lowercase();
    let schedule = Schedule {
        start,
        iterations: cfg.iterations,
        checkpoint_every: cfg.checkpoint_every,
        max_seconds,
        started: wall_start,
    };
    let mut stage = TeacherStage {
        summary: RunSummary {
            iterations_done: start,
            run_dir: run.path.clone(),
            ..RunSummary::default()
        },
        cfg: &cfg,
        env,
        ac,
        ppo,
        groups,
        terms,
        ckpts,
    };
    stage.summary.iterations_done = runner::run(&mut stage, &schedule, Some((&run.path, &label)))?;
    Ok(stage.summary)
}

/// A teacher run as the [`runner`] drives it.
struct TeacherStage<'a> {
    cfg: &'a TrainConfig,
    env: AmpEnv,
    ac: TeacherAc,
    ppo: Ppo,
    groups: Vec<String>,
    terms: Vec<(&'static str, f64, &'static str)>,
    ckpts: Checkpoints,
    summary: RunSummary,
}

impl Algorithm for TeacherStage<'_> {
    fn iteration(&mut self, it: u64) -> Result<Iteration> {
        let (cfg, env, ac, groups, terms) = (
            self.cfg,
            &mut self.env,
            &mut self.ac,
            &self.groups,
            &self.terms,
        );
        let mut rng = ahc_sim::rng::stream(cfg.seed, it as usize, "ppo");
        let t0 = std::time::Instant::now();
        self.ppo.schedule(it);
        let st = self.ppo.iteration(env, ac, &mut rng)?;
        let wall = t0.elapsed().as_secs_f64();
        let ep = env.inner.env.drain_episodes();
        let amp_st = env.amp.update(&mut rng)?;
        let mut row = BTreeMap::new();
        // Every column in every row (NaN when no episode ended), so the CSV's columns, fixed by
        // its first row, hold all of them.
        for (g, name) in groups.iter().enumerate() {
            row.insert(format!("reward/{name}"), st.mean_reward[g]);
            row.insert(format!("value_loss/{name}"), st.value_loss[g]);
            row.insert(
                format!("episode_return/{name}"),
                ep.group_means.get(name).copied().unwrap_or(f64::NAN),
            );
        }
        for (term, _, _) in terms {
            row.insert(
                format!("episode_term/{term}"),
                ep.term_means.get(*term).copied().unwrap_or(f64::NAN),
            );
        }
        // Episode means are NaN when no episode ended this iteration (`if_ended`).
        row.insert("episode/count".into(), ep.count as f64);
        row.insert("episode/length".into(), ep.if_ended(ep.mean_length));
        row.insert(
            "episode/final_head_height".into(),
            ep.if_ended(ep.mean_final_head_height),
        );
        row.insert("episode/divergences".into(), ep.divergences as f64);
        row.insert("episode/shortened".into(), ep.shortened as f64);
        let cur = env.inner.env.curriculum_state();
        let recover = cfg.env.task == TaskKind::Recover;
        row.insert(
            "curriculum/randomization_level".into(),
            cur.randomization_level,
        );
        row.insert("curriculum/lift_force".into(), cur.lift_force);
        // The lowest phase the clip starts draw from (NaN without clip starts).
        let r = &cfg.env.recover;
        row.insert(
            "curriculum/clip_start_phase_low".into(),
            if recover && r.clip_start_share > 0.0 {
                r.clip_phase_range(cur.clip_phase_level.unwrap_or(1.0))[0]
            } else {
                f64::NAN
            },
        );
        row.insert(
            "curriculum/action_scale".into(),
            cur.action_scale.unwrap_or(f64::NAN),
        );
        row.insert("episode/stood_share".into(), ep.if_ended(ep.stood_share));
        // What the recovery teacher does on its own: the envs whose force curriculum reached
        // 0 N, and the share of their episodes that stood (NaN when none ended, and for walk).
        let zero = cur.lift_forces.iter().filter(|&&f| f == 0.0).count();
        row.insert(
            "curriculum/unassisted_env_share".into(),
            if recover {
                zero as f64 / cur.lift_forces.len().max(1) as f64
            } else {
                f64::NAN
            },
        );
        row.insert(
            "episode/unassisted_stood_share".into(),
            if recover {
                ep.unassisted_stood_share.unwrap_or(f64::NAN)
            } else {
                f64::NAN
            },
        );
        // The evaluation's rule on the training episodes (stochastic policy, with whatever
        // force each env has): up at the time-out and no fall from standing on the way; and
        // the falls from standing per episode (a policy that bounces has several).
        let recover_only = |v: f64| if recover { ep.if_ended(v) } else { f64::NAN };
        row.insert(
            "episode/recovered_share".into(),
            recover_only(ep.recovered_share),
        );
        row.insert(
            "episode/falls_after_standing".into(),
            recover_only(ep.mean_falls_after_standing),
        );
        // Shares of starts kept out of the statistics above, and the same rule split by the
        // fallen start's orientation; NaN when none of those episodes ended. Standing starts
        // (`recover.standing_start_share`): the share still up at the time-out without a
        // fall, and the mean seconds up before the first fall; clip starts
        // (`recover.clip_start_share`) and replay starts (`recover.replay_start_share`): the
        // share that recovered.
        for (name, v) in [
            ("prone_recovered_share", ep.prone_recovered_share),
            ("supine_recovered_share", ep.supine_recovered_share),
            ("standing_start_kept_share", ep.standing_start_kept_share),
            ("standing_start_seconds_up", ep.standing_start_seconds_up),
            ("clip_start_recovered_share", ep.clip_start_recovered_share),
            (
                "replay_start_recovered_share",
                ep.replay_start_recovered_share,
            ),
        ] {
            row.insert(format!("episode/{name}"), v.unwrap_or(f64::NAN));
        }
        row.insert("episode/replay_pool".into(), ep.replay_pool as f64);
        // How episodes ended, as shares of those that ended: time-outs (the walk target), and
        // each termination (`ahc_env::slot::Failure`), so a fall and a self-contact differ.
        let share = |n: usize| ep.if_ended(n as f64 / ep.count.max(1) as f64);
        row.insert("episode/time_out_share".into(), share(ep.time_outs));
        for reason in ahc_env::slot::Failure::ALL {
            let n = ep
                .failures_by_reason
                .get(reason.name())
                .copied()
                .unwrap_or(0);
            row.insert(format!("episode/end_{}", reason.name()), share(n));
        }
        row.insert("amp/loss".into(), amp_st.loss);
        row.insert("amp/gradient_penalty".into(), amp_st.gradient_penalty);
        row.insert("amp/d_reference".into(), amp_st.d_reference);
        row.insert("amp/d_policy".into(), amp_st.d_policy);
        row.insert("amp/style_reward".into(), amp_st.style_reward);
        row.insert("ppo/surrogate".into(), st.surrogate_loss);
        row.insert("ppo/entropy".into(), st.entropy);
        row.insert("ppo/kl".into(), st.kl);
        row.insert("ppo/learning_rate".into(), st.learning_rate);
        row.insert("ppo/updates".into(), st.updates as f64);
        row.insert("ppo/kl_max".into(), st.max_kl);
        row.insert("ppo/step_undone".into(), f64::from(u8::from(st.undone)));
        row.insert("ppo/learning_rate_min".into(), st.learning_rate_range[0]);
        row.insert("ppo/learning_rate_max".into(), st.learning_rate_range[1]);
        row.insert("ppo/action_std".into(), {
            let std = ac.action_std();
            std.iter().map(|v| f64::from(*v)).sum::<f64>() / std.len() as f64
        });
        let steps = (cfg.num_envs * cfg.ppo.steps_per_env) as f64;
        row.insert("perf/steps_per_second".into(), steps / wall);
        row.insert("perf/collect_seconds".into(), st.collect_seconds);
        row.insert("perf/simulation_seconds".into(), st.simulation_seconds);
        row.insert(
            "perf/inference_seconds".into(),
            st.collect_seconds - st.simulation_seconds,
        );
        row.insert("perf/update_seconds".into(), st.update_seconds);
        if self.summary.first_reward.is_empty() {
            self.summary.first_reward = st.mean_reward.clone();
        }
        self.summary.last_reward = st.mean_reward.clone();
        let status = format!(
            "reward {:.4} | {:.0} steps/s | collect {:.1} s, update {:.1} s",
            st.mean_reward.iter().sum::<f64>(),
            steps / wall,
            st.collect_seconds,
            st.update_seconds
        );
        Ok(Iteration { row, status })
    }

    fn save(&mut self, done: u64) -> Result<()> {
        let env = &self.env;
        let state = RunState {
            learning_rate: self.ppo.learning_rate,
            env: env.inner.env.snapshot()?,
            amp_rings: env.rings(),
            pending_norms: self.ac.pending_norms().map(ahc_nn::RunningNorm::to_vec),
        };
        save_checkpoint(
            &self.ac,
            &env.amp,
            env.inner.env.curriculum_state(),
            &state,
            &self.ckpts,
            done,
        )
    }
}

/// `ppo/learning_rate` of iteration `start - 1` in the run's metrics.csv, if logged.
fn last_logged_rate(run: &Path, start: u64) -> Option<f64> {
    let cols = ahc_run::metrics::read_csv(&run.join("metrics.csv")).ok()?;
    let row = cols
        .get("iteration")?
        .iter()
        .rposition(|it| *it == (start - 1) as f64)?;
    cols.get("ppo/learning_rate")?
        .get(row)
        .copied()
        .filter(|lr| lr.is_finite() && *lr > 0.0)
}

/// What changes during a teacher run besides the weights, optimizer and normalizers: the
/// PPO learning rate (adapted under the KL rule), every env's state (sim, RNG, episode,
/// curricula) and the AMP posture windows, in [`RUN_STATE_FILE`].
#[derive(Serialize, Deserialize)]
struct RunState {
    learning_rate: f64,
    env: ahc_env::vec_env::EnvSnapshot,
    amp_rings: Vec<Vec<[f32; ahc_sim::NUM_JOINTS]>>,
    /// The teacher's normalizer statistics gathered for the next rollout (actor, critic;
    /// `RunningNorm::to_vec`), ahead of the ones in use in `actor_norm.json`.
    pending_norms: [Vec<f64>; 2],
}

fn save_checkpoint(
    ac: &TeacherAc,
    amp: &Amp,
    curriculum: CurriculumState,
    state: &RunState,
    ckpts: &Checkpoints,
    iteration: u64,
) -> Result<()> {
    let run_state = run_state_bytes(state)?;
    let model = ac.model.as_ref().expect("model present between updates");
    let weights = ahc_nn::checkpoint::to_bytes(model)?;
    ckpts.save(
        iteration,
        &[
            ("model.safetensors", weights),
            ("optimizer.bpk", ahc_nn::optim_state::to_bytes(&ac.optim)?),
            ("actor_norm.json", norm_bytes(&ac.actor_norm)),
            ("critic_norm.json", norm_bytes(&ac.critic_norm)),
            ("iteration.txt", iteration.to_string().into_bytes()),
            (
                "discriminator.safetensors",
                ahc_nn::checkpoint::to_bytes(amp.disc.as_ref().expect("discriminator present"))?,
            ),
            ("discriminator_optimizer.bpk", amp.optimizer_bytes()?),
            ("amp_norm.json", norm_bytes(&amp.norm)),
            (
                "curriculum.json",
                serde_json::to_vec(&curriculum).expect("floats serialize"),
            ),
            (RUN_STATE_FILE, run_state),
        ],
    )?;
    Ok(())
}

/// Restores weights and normalizers from a checkpoint folder; errors name the file.
pub fn load_checkpoint(ac: &mut TeacherAc, amp: &mut Amp, dir: &Path) -> Result<()> {
    let path = dir.join("model.safetensors");
    let bytes = std::fs::read(&path).map_err(TrainError::at(&path))?;
    let model = ac.model.take().expect("model present");
    let model = ahc_nn::checkpoint::from_bytes(model, bytes, &path)?;
    ac.model = Some(model);
    ahc_nn::optim_state::load(&mut ac.optim, &dir.join("optimizer.bpk"))?;
    let disc_path = dir.join("discriminator.safetensors");
    let bytes = std::fs::read(&disc_path).map_err(TrainError::at(&disc_path))?;
    let disc = amp.disc.take().expect("discriminator present");
    amp.disc = Some(ahc_nn::checkpoint::from_bytes(disc, bytes, &disc_path)?);
    amp.load_optimizer(&dir.join("discriminator_optimizer.bpk"))?;
    amp.refresh_scorer();
    for (name, norm) in [
        ("actor_norm.json", &mut ac.actor_norm),
        ("critic_norm.json", &mut ac.critic_norm),
        ("amp_norm.json", &mut amp.norm),
    ] {
        *norm = read_norm(dir, name, norm.dim)?;
    }
    ac.sync_pending_norms();
    Ok(())
}
