//! One environment: a simulated robot plus what the task tracks about it (command, actions,
//! feet, episode clock, randomization, observation history). `VecEnv` steps many slots in
//! parallel; a slot never touches another's state, so results do not depend on threads.

use std::sync::Arc;

use ahc_sim::math::{band_ramp, quat_from_axis_angle, quat_mul, quat_rotate};
use ahc_sim::rng::{Rng as SimRng, stream};
use ahc_sim::{G1Model, NUM_JOINTS, ResetState, RobotSim, physics};
use ahc_terrain::Terrain;
use rand::Rng;

use ahc_motion::MotionClip;

use crate::config::{
    CROUCH_POSE, EnvConfig, RandomizationJudge, ReplaySource, SceneKind, TaskKind,
};
use crate::context::{FeetState, RobotInfo, StepContext};
use crate::eval_scene::EvalSceneConfig;
use crate::history::History;
use crate::obs::{PRIVILEGED_DIM, PROPRIO_DIM, PrivilegedInfo, write_privileged, write_proprio};
use crate::randomization::EpisodeRandomization;
use crate::term_set::TermSet;

/// Height [m] of a clip start's lowest point above the ground: it settles onto the ground
/// instead of being pushed out of it.
const CLIP_START_CLEARANCE: f64 = 0.005;
/// How far [m] a clip start's pose is first sunk below the clip's root height to find its
/// lowest point (more than any pose of the clips floats above the ground).
const CLIP_START_SINK: f64 = 0.3;

/// Recover: where an episode starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Start {
    /// Lying supine or prone, limp for `recover.unactuated` (HoST's start; walk: standing).
    #[default]
    Fallen,
    /// Standing, maybe crouched (`recover.standing_start_share`, `standing_start_crouch`).
    Standing,
    /// At rest in a stand-up clip's pose (`recover.clip_start_share`).
    Clip,
    /// In a recorded state of an earlier episode (`recover.replay_start_share`,
    /// `replay_start_source`).
    Replay,
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpisodeEnd {
    /// Time-out (truncated: bootstrap the value).
    TimeOut,
    /// The robot fell (walk) or a termination limit was hit.
    Failure,
    /// The simulation diverged and was reset by the simulator.
    Diverged,
}

/// Which termination ended a failed episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Failure {
    /// Walk: the base is lower than `walk.min_base_height` above the terrain.
    BaseHeight,
    /// Walk: the base tilted past `walk.max_gravity_z`.
    Tilt,
    /// Walk: a `walk.terminate_contacts` body touches the ground.
    GroundContact,
    /// Walk: a `walk.terminate_contacts` body touches the robot (with
    /// `walk.terminate_on_self_contact`).
    SelfContact,
    /// Recover: a joint moves faster than `recover.max_joint_speed`.
    JointSpeed,
    /// Recover: the base moves faster than `recover.max_base_speed`.
    BaseSpeed,
    /// Recover: the base fell below `recover.fall_base_height` after the head had reached
    /// `recover.terms.head_height_min` (with `recover.terminate_fall_after_standing`).
    FellAfterStanding,
}

impl Failure {
    /// Every reason, in log order.
    pub const ALL: [Failure; 7] = [
        Failure::BaseHeight,
        Failure::Tilt,
        Failure::GroundContact,
        Failure::SelfContact,
        Failure::JointSpeed,
        Failure::BaseSpeed,
        Failure::FellAfterStanding,
    ];

    /// The name in logs (`episode/end_<name>`).
    pub fn name(self) -> &'static str {
        match self {
            Failure::BaseHeight => "base_height",
            Failure::Tilt => "tilt",
            Failure::GroundContact => "ground_contact",
            Failure::SelfContact => "self_contact",
            Failure::JointSpeed => "joint_speed",
            Failure::BaseSpeed => "base_speed",
            Failure::FellAfterStanding => "fell_after_standing",
        }
    }
}

/// A finished episode, for logging.
#[derive(Clone, Debug)]
pub struct FinishedEpisode {
    /// Sum of each term's scaled reward over the episode.
    pub term_sums: Vec<f64>,
    /// Sum of each group's reward.
    pub group_sums: Vec<f64>,
    pub length: usize,
    pub end: EpisodeEnd,
    /// The first termination that fired, for failed episodes.
    pub failure: Option<Failure>,
    /// Head height above the terrain at the end [m].
    pub final_head_height: f64,
    /// Distance walked from the start [m].
    pub distance: f64,
    /// What the simulator reported, for diverged episodes.
    pub divergence: Option<String>,
    /// The first episode of an env under `random_initial_episode_length`, cut short at a
    /// random time: its time-out is no success, and the episode statistics leave it out.
    pub shortened: bool,
    /// The force curriculum's upward force during the episode [N] (0 without the curriculum).
    pub lift_force: f64,
    /// Recover: falls from standing in the episode (`StepContext::fell_after_standing`).
    pub falls_after_standing: usize,
    /// Recover: where the episode started (walk: always [`Start::Fallen`]'s slot, unused).
    pub start: Start,
    /// Recover: whether a fallen or clip start lay prone (face down; false: supine); None for
    /// standing and replay starts, the walk task, and episodes resumed from a run state
    /// written before this was recorded.
    pub prone: Option<bool>,
    /// Recover: the policy step of the first fall from standing (None: no fall).
    pub first_fall_step: Option<usize>,
}

impl FinishedEpisode {
    /// Head height above which a recovery episode counts as standing [m].
    pub const STOOD_HEAD_HEIGHT: f64 = 1.0;

    /// Whether the episode did its task: walk: ran to the time-out; recover: ran to the
    /// time-out with the head above [`Self::STOOD_HEAD_HEIGHT`]. A shortened episode did not.
    pub fn succeeded(&self, task: TaskKind) -> bool {
        !self.shortened
            && self.end == EpisodeEnd::TimeOut
            && (task == TaskKind::Walk || self.final_head_height > Self::STOOD_HEAD_HEIGHT)
    }

    /// Recover: the evaluation's success: up at the time-out (as [`Self::succeeded`]) and no
    /// fall from standing on the way.
    pub fn recovered(&self) -> bool {
        self.succeeded(TaskKind::Recover) && self.falls_after_standing == 0
    }

    /// Whether the randomization curriculum counts this (fallen-start) episode as a success:
    /// walk and recover's `stood` judge: [`Self::succeeded`]; recover's `recovered` judge:
    /// [`Self::recovered`].
    pub fn randomization_success(&self, task: TaskKind, judge: RandomizationJudge) -> bool {
        match (task, judge) {
            (TaskKind::Recover, RandomizationJudge::Recovered) => self.recovered(),
            _ => self.succeeded(task),
        }
    }
}

/// The curricula's levels a reset draws with (the VecEnv's, each in [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Levels {
    /// Share of each randomization range's width ([`crate::randomization::Uniform::sample`]).
    pub randomization: f64,
    /// The clip starts' phase level ([`crate::config::RecoverConfig::clip_phase_range`]).
    pub clip_phase: f64,
}

impl Levels {
    /// Where training starts (each curriculum's start level; 1 for one that is off).
    pub fn start(cfg: &EnvConfig) -> Self {
        Self {
            randomization: cfg.randomization.curriculum.start_level(),
            clip_phase: cfg.recover.clip_curriculum.start_level(),
        }
    }
}

/// What the VecEnv shares with every slot (read-only).
pub struct Shared {
    pub cfg: EnvConfig,
    pub g1: G1Model,
    pub robot: RobotInfo,
    pub terms: TermSet,
    pub terrain: Option<Arc<Terrain>>,
    pub terminate_bodies: Vec<usize>,
    pub collision_bodies: Vec<usize>,
    pub seed: u64,
    /// The supine and the prone stand-up clips at the policy rate, when
    /// `recover.clip_start_share` is above 0.
    pub stand_ups: Option<[MotionClip; 2]>,
}

impl Shared {
    /// Terrain height under (x, y) [m]; 0 on the plane.
    pub fn ground(&self, x: f64, y: f64) -> f64 {
        self.terrain
            .as_ref()
            .map_or(0.0, |t| f64::from(t.height_at(x as f32, y as f32)))
    }
}

/// Everything of a [`Slot`] that changes while it runs ([`Slot::snapshot`]); the fields
/// mirror the slot's.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SlotSnapshot {
    sim: ahc_sim::SimSnapshot,
    rng: SimRng,
    command: [f64; 3],
    command_timer: f64,
    push_timer: f64,
    action: Vec<f64>,
    last_action: Vec<f64>,
    last_last_action: Vec<f64>,
    feet: FeetState,
    steps: usize,
    unactuated_steps: usize,
    origin: [f64; 3],
    start_xy: [f64; 2],
    randomization: Option<EpisodeRandomization>,
    privileged_info: PrivilegedInfo,
    history: History,
    obs: Vec<f32>,
    privileged: Vec<f32>,
    term_values: Vec<f64>,
    rewards: Vec<f64>,
    term_sums: Vec<f64>,
    group_sums: Vec<f64>,
    terminated: bool,
    truncated: bool,
    lift_force: f64,
    step_budget: usize,
    shortened: bool,
    halted: bool,
    /// Absent in run states written before `recover.terminate_fall_after_standing`.
    #[serde(default)]
    stood: bool,
    #[serde(default)]
    falls_after_standing: usize,
    #[serde(default)]
    standing_start: bool,
    #[serde(default)]
    clip_start: bool,
    #[serde(default)]
    replay_start: bool,
    #[serde(default)]
    first_fall_step: Option<usize>,
    #[serde(default)]
    replay: Option<ResetState>,
    #[serde(default)]
    replay_seen: usize,
    #[serde(default)]
    replay_candidate: Option<ResetState>,
    #[serde(default)]
    prone: Option<bool>,
}

pub struct Slot {
    pub index: usize,
    pub sim: RobotSim,
    rng: SimRng,
    pub command: [f64; 3],
    command_timer: f64,
    push_timer: f64,
    pub action: [f64; NUM_JOINTS],
    pub last_action: [f64; NUM_JOINTS],
    pub last_last_action: [f64; NUM_JOINTS],
    pub feet: FeetState,
    pub steps: usize,
    unactuated_steps: usize,
    pub origin: [f64; 3],
    start_xy: [f64; 2],
    pub randomization: Option<EpisodeRandomization>,
    pub privileged_info: PrivilegedInfo,
    pub history: History,
    pub obs: [f32; PROPRIO_DIM],
    pub privileged: [f32; PRIVILEGED_DIM],
    /// Scaled reward of each term this step.
    pub term_values: Vec<f64>,
    /// Reward of each group this step.
    pub rewards: Vec<f64>,
    term_sums: Vec<f64>,
    group_sums: Vec<f64>,
    pub terminated: bool,
    pub truncated: bool,
    pub finished: Option<FinishedEpisode>,
    /// Upward force on the base this step [N] (force curriculum).
    pub lift_force: f64,
    /// External wrenches by body (`[nbody]` of `[force xyz N, torque xyz N m]`, world frame,
    /// MuJoCo's `xfrc_applied`), added to the lift each step: the interactive viewer's mouse
    /// perturbation (`ahc play --view`). Empty (none) in training; not part of a snapshot.
    pub perturbation: Vec<[f64; 6]>,
    /// Policy steps this episode lasts at most (the time-out); shorter than the task's episode
    /// for the first episode under `random_initial_episode_length`.
    pub step_budget: usize,
    /// Whether this episode's `step_budget` was shortened.
    shortened: bool,
    /// Eval scene: the episode is over and the env is no longer stepped.
    pub halted: bool,
    /// Recover: the head has reached `recover.terms.head_height_min` this episode and the base
    /// has not fallen below `recover.fall_base_height` since.
    stood: bool,
    /// Falls from standing this episode.
    falls_after_standing: usize,
    /// Recover: where this episode started.
    start: Start,
    /// Recover: the fallen or clip start's orientation (see [`FinishedEpisode::prone`]).
    prone: Option<bool>,
    /// Recover: the step of this episode's first fall from standing.
    first_fall_step: Option<usize>,
    /// Recover: the state replay starts begin from (`recover.replay_start_share`), base
    /// position relative to `origin`: recorded in this env's fallen-start episodes (source
    /// `own`), or drawn from the VecEnv's pool of recovered episodes' states before a reset
    /// (source `recovered`).
    replay: Option<ResetState>,
    /// Recover: this episode's steps so far that could have been recorded (the reservoir's
    /// count: the k-th replaces the pick with probability 1/k).
    replay_seen: usize,
    /// Recover, source `recovered`: this episode's reservoir pick, offered to the pool when
    /// the episode recovers ([`Self::take_replay_candidate`]).
    replay_candidate: Option<ResetState>,
}

impl Slot {
    pub fn new(index: usize, sh: &Shared, origin: [f64; 3]) -> Self {
        let nt = sh.terms.len();
        let ng = sh.terms.groups.len();
        let mut slot = Self {
            index,
            sim: RobotSim::new(&sh.g1, &sh.cfg.sim, origin),
            rng: stream(sh.seed, index, "env"),
            command: [0.0; 3],
            command_timer: 0.0,
            push_timer: 0.0,
            action: [0.0; NUM_JOINTS],
            last_action: [0.0; NUM_JOINTS],
            last_last_action: [0.0; NUM_JOINTS],
            feet: FeetState::default(),
            steps: 0,
            unactuated_steps: 0,
            origin,
            start_xy: [origin[0], origin[1]],
            randomization: None,
            privileged_info: PrivilegedInfo {
                friction: sh.cfg.sim.foot_friction,
                kp_scale: [1.0; NUM_JOINTS],
                kd_scale: [1.0; NUM_JOINTS],
                payload: 0.0,
                com_shift: [0.0; 3],
            },
            history: History::new(sh.cfg.history_len, PROPRIO_DIM),
            obs: [0.0; PROPRIO_DIM],
            privileged: [0.0; PRIVILEGED_DIM],
            term_values: vec![0.0; nt],
            rewards: vec![0.0; ng],
            term_sums: vec![0.0; nt],
            group_sums: vec![0.0; ng],
            terminated: false,
            truncated: false,
            finished: None,
            lift_force: 0.0,
            perturbation: Vec::new(),
            step_budget: 0,
            shortened: false,
            stood: false,
            falls_after_standing: 0,
            start: Start::Fallen,
            prone: None,
            first_fall_step: None,
            replay: None,
            replay_seen: 0,
            replay_candidate: None,
            halted: false,
        };
        slot.reset(sh, Levels::start(&sh.cfg));
        if sh.cfg.random_initial_episode_length {
            // legged_gym's `init_at_random_ep_len`: the envs' first episodes end at random
            // times, so the batch holds every phase of an episode instead of one slice.
            slot.step_budget = slot.rng.random_range(1..=slot.step_budget);
            slot.shortened = true;
        }
        slot
    }

    /// Recover: where the episode being reset starts (`recover.standing_start_share`,
    /// `recover.clip_start_share`; always fallen in the evaluation scene). Sets `start`; draws
    /// one number from the env's stream only when a share is above 0, so runs without such
    /// starts keep their random sequence (and runs with standing starts only keep theirs).
    fn draw_start(&mut self, sh: &Shared) -> Start {
        let r = &sh.cfg.recover;
        let (standing, clip, replay) = (
            r.standing_start_share,
            r.clip_start_share,
            r.replay_start_share,
        );
        self.start =
            if (standing > 0.0 || clip > 0.0 || replay > 0.0) && Self::eval_scene(sh).is_none() {
                let u = self.rng.random::<f64>();
                if u < standing {
                    Start::Standing
                } else if u < standing + clip {
                    Start::Clip
                } else if u < standing + clip + replay && self.replay.is_some() {
                    Start::Replay
                } else {
                    Start::Fallen
                }
            } else {
                Start::Fallen
            };
        self.start
    }

    /// Recover: offers this step's state to the replay starts' reservoir (fallen starts only,
    /// and replay starts with the source `recovered`; once actuated, with the head in
    /// `recover.replay_start_head_band`). Draws from the env's stream only then, so runs
    /// without replay starts keep their random sequence.
    fn record_replay(&mut self, sh: &Shared, head_height: f64) {
        let r = &sh.cfg.recover;
        let [lo, hi] = r.replay_start_head_band;
        let pooled = r.replay_start_source == ReplaySource::Recovered;
        let recording = self.start == Start::Fallen || (pooled && self.start == Start::Replay);
        if r.replay_start_share <= 0.0
            || !recording
            || self.steps <= self.unactuated_steps
            || !(lo..=hi).contains(&head_height)
        {
            return;
        }
        self.replay_seen += 1;
        if self.rng.random::<f64>() * self.replay_seen as f64 >= 1.0 {
            return;
        }
        let mut s = ResetState::from_state(self.sim.state());
        for (p, o) in s.base_pos.iter_mut().zip(self.origin) {
            *p -= o;
        }
        if pooled {
            self.replay_candidate = Some(s);
        } else {
            self.replay = Some(s);
        }
    }

    /// Recover, source `recovered`: this finished episode's recorded state (base relative
    /// to the origin), taken once; None when it recorded none.
    pub(crate) fn take_replay_candidate(&mut self) -> Option<ResetState> {
        self.replay_candidate.take()
    }

    /// Recover, source `recovered`: before a reset, the state the next replay start would
    /// begin in, drawn uniformly from `pool` with the env's stream (no draw from an empty
    /// pool: no state, the start falls back to fallen).
    pub(crate) fn draw_replay(&mut self, pool: &[ResetState]) {
        self.replay =
            (!pool.is_empty()).then(|| pool[self.rng.random_range(0..pool.len())].clone());
    }

    /// Recover: a clip start at `origin`'s ground, heading `yaw_q`: the pose of a stand-up clip
    /// (prone as `recover.clip_prone_share` draws, `prone_share` where unset) at a phase drawn
    /// in `recover.clip_start_phase` as the clip curriculum's `clip_level` narrows it
    /// ([`RecoverConfig::clip_phase_range`]), at rest or with `recover.clip_start_velocity`
    /// times the clip's velocities there, its lowest point just above the ground
    /// (one forward pass; on a height field the contact depth is along the surface normal, so
    /// slopes leave it a little off).
    fn clip_state(&mut self, sh: &Shared, yaw_q: [f64; 4], clip_level: f64) -> ResetState {
        let r = &sh.cfg.recover;
        let clips = sh
            .stand_ups
            .as_ref()
            .expect("built when clip_start_share > 0");
        let prone = self.rng.random::<f64>() < r.clip_prone_share.unwrap_or(r.prone_share);
        self.prone = Some(prone);
        let clip = &clips[usize::from(prone)];
        let [lo, hi] = r.clip_phase_range(clip_level);
        let t = (lo + self.rng.random::<f64>() * (hi - lo)) * clip.duration();
        // The clip's velocities at t times `clip_start_velocity` (no draw: 0 keeps the old
        // starts): linear in the world frame, turned by the start's heading; angular in the
        // base frame, which the heading does not change.
        let k = r.clip_start_velocity;
        let (mut base_vel, mut qd) = ([0.0; 6], [0.0; NUM_JOINTS]);
        if k > 0.0 {
            let lin = quat_rotate(&yaw_q, &clip.root_lin_vel_at(t));
            let ang = clip.root_ang_vel_at(t);
            base_vel = std::array::from_fn(|i| k * if i < 3 { lin[i] } else { ang[i - 3] });
            qd = clip.joint_vel_at(t).map(|v| k * v);
        }
        let mut s = ResetState {
            base_pos: [
                self.origin[0],
                self.origin[1],
                self.origin[2] + clip.root_pos_at(t)[2],
            ],
            base_quat: quat_mul(&yaw_q, &ahc_motion::quat::to_wxyz(&clip.root_quat_at(t))),
            base_vel,
            q: clip.joints_at(t),
            qd,
        };
        // Sink the pose into the ground, then lift it by the deepest penetration: its lowest
        // point ends `CLIP_START_CLEARANCE` above the ground, whether the clip's root height
        // had it in the air or in the ground (contacts only report penetrations).
        s.base_pos[2] -= CLIP_START_SINK;
        self.sim.reset(&s);
        s.base_pos[2] += CLIP_START_CLEARANCE - self.sim.ground_penetration();
        s
    }

    /// Recover: a standing start `s` crouched by a depth drawn in `[0,
    /// recover.standing_start_crouch]` toward [`CROUCH_POSE`], the base lowered by as much as
    /// the crouch lifts the feet (both poses' feet measured with one forward pass each). Draws
    /// from the env's stream only when the depth's bound is above 0.
    fn crouch(&mut self, sh: &Shared, s: &mut ResetState) {
        let max = sh.cfg.recover.standing_start_crouch;
        if sh.cfg.task != TaskKind::Recover || max <= 0.0 {
            return;
        }
        let u = self.rng.random::<f64>() * max;
        let lowest = |sim: &mut RobotSim, s: &ResetState| {
            sim.reset(s);
            let f = sim.state().feet_pos;
            f[0][2].min(f[1][2])
        };
        let before = lowest(&mut self.sim, s);
        for (joint, target) in CROUCH_POSE {
            for side in ["left", "right"] {
                let i = ahc_sim::robot::joint_index(&format!("{side}_{joint}"))
                    .expect("CROUCH_POSE names G1 joints");
                s.q[i] += u * (target - s.q[i]);
            }
        }
        let after = lowest(&mut self.sim, s);
        s.base_pos[2] -= after - before;
    }

    /// Policy steps of a full episode of the configured task.
    fn full_budget(cfg: &EnvConfig) -> usize {
        (cfg.episode_length() / cfg.sim.policy_dt() - 1e-9).ceil() as usize
    }

    /// Starts a new episode at `self.origin`: new randomization (each range at
    /// `levels.randomization` of its width, the VecEnv's curriculum), new start state (clip
    /// starts at `levels.clip_phase`), fresh history.
    pub fn reset(&mut self, sh: &Shared, levels: Levels) {
        let cfg = &sh.cfg;
        let r = cfg.randomization.sample(
            &mut self.rng,
            &sh.g1.layout,
            cfg.sim.foot_friction,
            cfg.sim.dt,
            levels.randomization,
        );
        let (kp, kd) = cfg.sim.gains.per_joint();
        for i in 0..NUM_JOINTS {
            self.sim.pd.kp[i] = kp[i] * r.kp_scale[i];
            self.sim.pd.kd[i] = kd[i] * r.kd_scale[i];
            self.sim.pd.strength[i] = r.strength[i];
            self.sim.pd.offset[i] = r.offset[i];
        }
        self.sim
            .set_delay_substeps(r.delay_substeps)
            .expect("validated delay range");
        self.install_model(sh, &r);
        self.privileged_info = PrivilegedInfo {
            friction: r.physics.friction,
            kp_scale: r.kp_scale,
            kd_scale: r.kd_scale,
            payload: r.physics.payload,
            com_shift: r.physics.com_offset,
        };

        let q: [f64; NUM_JOINTS] =
            std::array::from_fn(|i| sh.robot.default_q[i] * r.init_scale[i] + r.init_offset[i]);
        // The eval scene starts every env facing +x (the crossing direction).
        let yaw = if Self::eval_scene(sh).is_some() {
            0.0
        } else {
            self.rng
                .random_range(-std::f64::consts::PI..std::f64::consts::PI)
        };
        let yaw_q = quat_from_axis_angle([0.0, 0.0, 1.0], yaw);
        let ground = self.origin[2];
        // The walk task starts standing but leaves `self.start` at `Fallen`: its episodes are
        // the ones every curriculum and statistic judges.
        let kind = match cfg.task {
            TaskKind::Walk => Start::Standing,
            TaskKind::Recover => self.draw_start(sh),
        };
        self.prone = None;
        let start = if kind == Start::Replay {
            let mut s = self.replay.clone().expect("drawn only when recorded");
            for (p, o) in s.base_pos.iter_mut().zip(self.origin) {
                *p += o;
            }
            s
        } else if kind == Start::Clip {
            self.clip_state(sh, yaw_q, levels.clip_phase)
        } else if kind == Start::Standing {
            let mut s = ResetState::standing(self.origin, cfg.sim.standing_height, q);
            s.base_pos[2] = ground + cfg.sim.standing_height;
            s.base_quat = yaw_q;
            self.crouch(sh, &mut s);
            s
        } else {
            // Supine: pitched -90 deg about y (chest up); prone: +90 deg (HoST's starts).
            let prone = self.rng.random::<f64>() < cfg.recover.prone_share;
            self.prone = Some(prone);
            let pitch = if prone {
                std::f64::consts::FRAC_PI_2
            } else {
                -std::f64::consts::FRAC_PI_2
            };
            let p = quat_from_axis_angle([0.0, 1.0, 0.0], pitch);
            ResetState {
                base_pos: [
                    self.origin[0],
                    self.origin[1],
                    ground + cfg.recover.spawn_height,
                ],
                base_quat: quat_mul(&yaw_q, &p),
                base_vel: [0.0; 6],
                q,
                qd: [0.0; NUM_JOINTS],
            }
        };
        self.sim.set_reset_state(start.clone());
        self.sim.reset(&start);
        self.randomization = Some(r);
        self.start_xy = [start.base_pos[0], start.base_pos[1]];
        self.command = match (cfg.task, Self::eval_scene(sh)) {
            (TaskKind::Walk, Some(e)) => e.sample_command(&mut self.rng),
            (TaskKind::Walk, None) => cfg.command.sample(&mut self.rng),
            (TaskKind::Recover, _) => [0.0; 3],
        };
        self.halted = false;
        self.stood = false;
        self.falls_after_standing = 0;
        self.first_fall_step = None;
        self.replay_seen = 0;
        self.replay_candidate = None;
        self.finished = None;
        self.command_timer = 0.0;
        self.push_timer = 0.0;
        self.action = [0.0; NUM_JOINTS];
        self.last_action = [0.0; NUM_JOINTS];
        self.last_last_action = [0.0; NUM_JOINTS];
        self.feet = FeetState::default();
        self.steps = 0;
        self.step_budget = Self::full_budget(cfg);
        self.shortened = false;
        self.unactuated_steps = match cfg.task {
            TaskKind::Recover if self.start == Start::Fallen => {
                (cfg.recover.unactuated / cfg.sim.policy_dt()).round() as usize
            }
            TaskKind::Recover | TaskKind::Walk => 0,
        };
        self.sim.set_actuated(self.unactuated_steps == 0);
        self.term_sums.iter_mut().for_each(|v| *v = 0.0);
        self.group_sums.iter_mut().for_each(|v| *v = 0.0);
        self.write_obs(sh);
        self.history.reset(&self.obs);
    }

    /// Gives the sim the model of randomization `r`: its own copy when the physics differ
    /// from the shared model, else the shared one (not an earlier episode's copy), and the
    /// episode's restitution.
    fn install_model(&mut self, sh: &Shared, r: &EpisodeRandomization) {
        self.sim
            .set_restitution(r.physics.restitution)
            .expect("validated restitution range");
        if r.needs_model_copy {
            let m = physics::apply(&sh.g1.model, &sh.g1.layout, &r.physics)
                .expect("validated physics ranges");
            self.sim.set_model(Arc::new(m));
        } else if !std::ptr::eq(self.sim.model(), &*sh.g1.model) {
            self.sim.set_model(sh.g1.model.clone());
        }
    }

    /// Recover: where the current episode started.
    pub fn start(&self) -> Start {
        self.start
    }

    /// Recover: the state a replay start would begin from (`recover.replay_start_share`),
    /// its base position relative to the env's origin; None before one was recorded.
    pub fn replay_state(&self) -> Option<&ResetState> {
        self.replay.as_ref()
    }

    /// The slot's state to save (a checkpoint of a run that resumes bit for bit).
    pub fn snapshot(&self) -> SlotSnapshot {
        SlotSnapshot {
            sim: self.sim.snapshot(),
            rng: self.rng.clone(),
            command: self.command,
            command_timer: self.command_timer,
            push_timer: self.push_timer,
            action: self.action.to_vec(),
            last_action: self.last_action.to_vec(),
            last_last_action: self.last_last_action.to_vec(),
            feet: self.feet.clone(),
            steps: self.steps,
            unactuated_steps: self.unactuated_steps,
            origin: self.origin,
            start_xy: self.start_xy,
            randomization: self.randomization.clone(),
            privileged_info: self.privileged_info.clone(),
            history: self.history.clone(),
            obs: self.obs.to_vec(),
            privileged: self.privileged.to_vec(),
            term_values: self.term_values.clone(),
            rewards: self.rewards.clone(),
            term_sums: self.term_sums.clone(),
            group_sums: self.group_sums.clone(),
            terminated: self.terminated,
            truncated: self.truncated,
            lift_force: self.lift_force,
            step_budget: self.step_budget,
            shortened: self.shortened,
            halted: self.halted,
            stood: self.stood,
            falls_after_standing: self.falls_after_standing,
            standing_start: self.start == Start::Standing,
            clip_start: self.start == Start::Clip,
            replay_start: self.start == Start::Replay,
            first_fall_step: self.first_fall_step,
            replay: self.replay.clone(),
            replay_seen: self.replay_seen,
            replay_candidate: self.replay_candidate.clone(),
            prone: self.prone,
        }
    }

    /// Whether a [`Self::snapshot`] fits this slot's config (widths of the actions,
    /// observations, reward terms and history); changes nothing.
    pub fn fits(&self, s: &SlotSnapshot) -> Result<(), String> {
        let fits = |name: &str, len: usize, want: usize| {
            if len == want {
                Ok(())
            } else {
                Err(format!("{name} has {len} values, expected {want}"))
            }
        };
        fits("action", s.action.len(), NUM_JOINTS)?;
        fits("last_action", s.last_action.len(), NUM_JOINTS)?;
        fits("last_last_action", s.last_last_action.len(), NUM_JOINTS)?;
        fits("obs", s.obs.len(), PROPRIO_DIM)?;
        fits("privileged", s.privileged.len(), PRIVILEGED_DIM)?;
        fits("term_values", s.term_values.len(), self.term_values.len())?;
        fits("term_sums", s.term_sums.len(), self.term_sums.len())?;
        fits("rewards", s.rewards.len(), self.rewards.len())?;
        fits("group_sums", s.group_sums.len(), self.group_sums.len())?;
        if s.history.len() != self.history.len() {
            return Err(format!(
                "history of {} steps, the config has {}",
                s.history.len(),
                self.history.len()
            ));
        }
        if s.randomization.is_none() {
            return Err("no episode randomization (saved before a reset?)".into());
        }
        Ok(())
    }

    /// Puts back a [`Self::snapshot`] taken between steps (no finished episode pending), the
    /// randomized model copy included.
    pub fn restore(&mut self, sh: &Shared, s: SlotSnapshot) -> Result<(), String> {
        self.fits(&s)?;
        self.install_model(sh, s.randomization.as_ref().expect("`fits` checked it"));
        self.sim.restore(&s.sim).map_err(|e| e.to_string())?;
        self.rng = s.rng;
        self.command = s.command;
        self.command_timer = s.command_timer;
        self.push_timer = s.push_timer;
        self.action.copy_from_slice(&s.action);
        self.last_action.copy_from_slice(&s.last_action);
        self.last_last_action.copy_from_slice(&s.last_last_action);
        self.feet = s.feet;
        self.steps = s.steps;
        self.unactuated_steps = s.unactuated_steps;
        self.origin = s.origin;
        self.start_xy = s.start_xy;
        self.randomization = s.randomization;
        self.privileged_info = s.privileged_info;
        self.history = s.history;
        self.obs.copy_from_slice(&s.obs);
        self.privileged.copy_from_slice(&s.privileged);
        self.term_values = s.term_values;
        self.rewards = s.rewards;
        self.term_sums = s.term_sums;
        self.group_sums = s.group_sums;
        self.terminated = s.terminated;
        self.truncated = s.truncated;
        self.finished = None;
        self.lift_force = s.lift_force;
        self.step_budget = s.step_budget;
        self.shortened = s.shortened;
        self.halted = s.halted;
        self.stood = s.stood;
        self.falls_after_standing = s.falls_after_standing;
        self.start = match (s.standing_start, s.clip_start, s.replay_start) {
            (true, _, _) => Start::Standing,
            (false, true, _) => Start::Clip,
            (false, false, true) => Start::Replay,
            (false, false, false) => Start::Fallen,
        };
        self.first_fall_step = s.first_fall_step;
        self.replay = s.replay;
        self.replay_seen = s.replay_seen;
        self.replay_candidate = s.replay_candidate;
        self.prone = s.prone;
        Ok(())
    }

    /// One policy step with `action` (paper order, policy units). Fills rewards, flags and the
    /// observations; on an episode end the slot is reset and `finished` holds the episode.
    pub fn step(&mut self, sh: &Shared, action: &[f32]) {
        let cfg = &sh.cfg;
        self.finished = None;
        self.last_last_action = self.last_action;
        self.last_action = self.action;
        for i in 0..NUM_JOINTS {
            self.action[i] = f64::from(action[i]);
        }
        self.sim.set_actuated(self.steps >= self.unactuated_steps);
        self.apply_lift(sh);
        self.maybe_push(sh);
        let diverged = self.sim.step(action).is_some();
        self.steps += 1;
        let dt = cfg.sim.policy_dt();

        self.update_feet(sh, dt);
        let s = self.sim.state();
        let base_ground = sh.ground(s.base_pos[0], s.base_pos[1]);
        let feet_height =
            [0, 1].map(|k| s.feet_pos[k][2] - sh.ground(s.feet_pos[k][0], s.feet_pos[k][1]));
        let collisions = sh
            .collision_bodies
            .iter()
            .filter(|&&b| s.body_contacts[b] > 0)
            .count() as u32;
        let (base_height, head_height) = (s.base_pos[2] - base_ground, s.head_height - base_ground);
        // The recovery evaluation's rule: up once the head reaches 1 m, fallen again when the
        // base then drops below `fall_base_height` (which re-arms the rule).
        let mut fell_after_standing = false;
        if cfg.task == TaskKind::Recover {
            self.stood |= head_height >= cfg.recover.terms.head_height_min;
            if self.stood && base_height < cfg.recover.fall_base_height {
                fell_after_standing = true;
                self.stood = false;
                self.falls_after_standing += 1;
                self.first_fall_step.get_or_insert(self.steps);
            }
        }
        if cfg.task == TaskKind::Recover {
            self.record_replay(sh, head_height);
        }
        let s = self.sim.state();
        let ctx = StepContext {
            s,
            robot: &sh.robot,
            action: &self.action,
            last_action: &self.last_action,
            last_last_action: &self.last_last_action,
            command: self.command,
            feet: &self.feet,
            base_height,
            head_height,
            feet_height,
            collisions,
            fell_after_standing,
            dt,
        };
        if diverged {
            self.term_values.iter_mut().for_each(|v| *v = 0.0);
            self.rewards.iter_mut().for_each(|v| *v = 0.0);
        } else {
            sh.terms
                .evaluate(&ctx, &mut self.term_values, &mut self.rewards);
            if cfg.task == TaskKind::Walk && cfg.walk.only_positive_rewards {
                self.rewards[0] = self.rewards[0].max(0.0);
            }
        }
        for (sum, v) in self.term_sums.iter_mut().zip(&self.term_values) {
            *sum += v;
        }
        for (sum, v) in self.group_sums.iter_mut().zip(&self.rewards) {
            *sum += v;
        }

        let failure = if diverged {
            None
        } else {
            self.failure(sh, &ctx)
        };
        let failed = failure.is_some();
        let timed_out = self.steps >= self.step_budget;
        self.terminated = diverged || failed;
        self.truncated = timed_out && !self.terminated;
        let head_height = ctx.head_height;

        if self.terminated || self.truncated {
            let end = if diverged {
                EpisodeEnd::Diverged
            } else if failed {
                EpisodeEnd::Failure
            } else {
                EpisodeEnd::TimeOut
            };
            let s = self.sim.state();
            let distance = ((s.base_pos[0] - self.start_xy[0]).powi(2)
                + (s.base_pos[1] - self.start_xy[1]).powi(2))
            .sqrt();
            self.finished = Some(FinishedEpisode {
                term_sums: self.term_sums.clone(),
                group_sums: self.group_sums.clone(),
                length: self.steps,
                end,
                failure,
                final_head_height: head_height,
                distance,
                divergence: self.sim.last_divergence.as_ref().map(|r| r.to_string()),
                shortened: self.shortened,
                lift_force: self.lift_force,
                falls_after_standing: self.falls_after_standing,
                start: self.start,
                prone: self.prone,
                first_fall_step: self.first_fall_step,
            });
            // The VecEnv may move the origin (curriculum) before calling `reset`.
            return;
        }
        // The eval scene keeps the episode's command.
        if cfg.task == TaskKind::Walk && Self::eval_scene(sh).is_none() {
            self.command_timer += dt;
            if self.command_timer >= cfg.command.resample_interval {
                self.command_timer = 0.0;
                self.command = cfg.command.sample(&mut self.rng);
            }
        }
        self.write_obs(sh);
        self.history.push(&self.obs);
    }

    /// The task termination (other than the time-out) that fires now, if any; the first in
    /// [`Failure::ALL`]'s order when several do.
    fn failure(&self, sh: &Shared, ctx: &StepContext<'_>) -> Option<Failure> {
        let s = ctx.s;
        match sh.cfg.task {
            TaskKind::Walk if Self::eval_scene(sh).is_some_and(|e| !e.fall_terminates) => None,
            TaskKind::Walk => {
                let w = &sh.cfg.walk;
                let touches = |counts: &[u16]| sh.terminate_bodies.iter().any(|&b| counts[b] > 0);
                if ctx.base_height < w.min_base_height {
                    Some(Failure::BaseHeight)
                } else if s.gravity[2] > w.max_gravity_z {
                    Some(Failure::Tilt)
                } else if touches(&s.body_ground_contacts) {
                    Some(Failure::GroundContact)
                } else if w.terminate_on_self_contact
                    && sh
                        .terminate_bodies
                        .iter()
                        .any(|&b| s.body_contacts[b] > s.body_ground_contacts[b])
                {
                    Some(Failure::SelfContact)
                } else {
                    None
                }
            }
            TaskKind::Recover => {
                let r = &sh.cfg.recover;
                let v = s.base_lin_vel_world;
                if s.qd.iter().any(|qd| qd.abs() > r.max_joint_speed) {
                    Some(Failure::JointSpeed)
                } else if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() > r.max_base_speed {
                    Some(Failure::BaseSpeed)
                } else if r.terminate_fall_after_standing && ctx.fell_after_standing {
                    Some(Failure::FellAfterStanding)
                } else {
                    None
                }
            }
        }
    }

    /// Contact, first contact and air time of each foot.
    fn update_feet(&mut self, sh: &Shared, dt: f64) {
        let s = self.sim.state();
        for k in 0..2 {
            let contact = s.feet_force[k][2].abs() > sh.cfg.contact_threshold;
            let was = self.feet.contact[k];
            if self.feet.first_contact[k] {
                // The swing that ended last step is over.
                self.feet.air_time[k] = 0.0;
            }
            self.feet.first_contact[k] = contact && !was;
            if !contact {
                self.feet.air_time[k] += dt;
            } else if !self.feet.first_contact[k] {
                self.feet.air_time[k] = 0.0;
            }
            self.feet.contact[k] = contact;
        }
    }

    /// HoST's upward force on the base while it rises (set by the VecEnv's curriculum; fallen
    /// starts only, supine ones only under `force_curriculum.supine_only`) and the harness
    /// beside it where one is set, plus the `perturbation` where there is one.
    fn apply_lift(&mut self, sh: &Shared) {
        let pelvis = sh.g1.layout.pelvis;
        let fc = &sh.cfg.recover.force_curriculum;
        let st = self.sim.state();
        let upright = -st.gravity[2];
        let f = if self.lift_force > 0.0
            && self.start == Start::Fallen
            && !(fc.supine_only && self.prone == Some(true))
            && upright > fc.min_uprightness
        {
            let fade = fc.head_band.map_or(1.0, |band| {
                let head = st.head_height - sh.ground(st.base_pos[0], st.base_pos[1]);
                1.0 - band_ramp(head, band)
            });
            self.lift_force * fade
        } else {
            0.0
        };
        // The lift along z, and the harness scaled by this env's share of the initial force.
        let mut lift = [0.0, 0.0, f, 0.0, 0.0, 0.0];
        if let Some(h) = fc.harness
            && f > 0.0
        {
            let initial = fc.initial_force(sh.g1.layout.mass);
            let share = if initial > 0.0 { f / initial } else { 0.0 };
            let w = h.wrench(
                st.base_pos,
                st.base_quat,
                st.base_lin_vel_world,
                st.base_ang_vel,
                st.feet_pos,
            );
            for (l, w) in lift.iter_mut().zip(w) {
                *l += share * w;
            }
        }
        let xfrc = self.sim.data_mut().xfrc_applied_mut();
        xfrc[pelvis] = lift;
        if !self.perturbation.is_empty() {
            for (b, (row, w)) in xfrc.iter_mut().zip(&self.perturbation).enumerate() {
                let base = if b == pelvis { lift } else { [0.0; 6] };
                *row = std::array::from_fn(|k| w[k] + base[k]);
            }
        }
    }

    /// Random pushes: a horizontal velocity kick every `push.interval` seconds.
    fn maybe_push(&mut self, sh: &Shared) {
        let p = &sh.cfg.randomization.push;
        if !p.enabled {
            return;
        }
        self.push_timer += sh.cfg.sim.policy_dt();
        if self.push_timer >= p.interval {
            self.push_timer = 0.0;
            let (vx, vy) = (
                self.rng.random_range(-p.max_speed..=p.max_speed),
                self.rng.random_range(-p.max_speed..=p.max_speed),
            );
            let qvel = self.sim.data_mut().qvel_mut();
            qvel[0] += vx;
            qvel[1] += vy;
        }
    }

    /// Proprioception (with noise) and privileged observation of the current state.
    fn write_obs(&mut self, sh: &Shared) {
        let cfg = &sh.cfg;
        let mut unit = [0.0; PROPRIO_DIM];
        if cfg.obs_noise.enabled {
            for u in unit.iter_mut() {
                *u = self.rng.random_range(-1.0..=1.0);
            }
        }
        let s = self.sim.state();
        write_proprio(
            s,
            &self.command,
            &self.action,
            &sh.robot.default_q,
            &cfg.obs_scales,
            &cfg.obs_noise,
            &unit,
            &mut self.obs,
        );
        let base_height = s.base_pos[2] - sh.ground(s.base_pos[0], s.base_pos[1]);
        write_privileged(
            s,
            &self.privileged_info,
            base_height,
            self.feet.contact,
            &cfg.obs_scales,
            &mut self.privileged,
        );
    }

    /// Where the episode's robot stands now relative to its start [m].
    pub fn distance_from_start(&self) -> f64 {
        let p = self.sim.state().base_pos;
        ((p[0] - self.start_xy[0]).powi(2) + (p[1] - self.start_xy[1]).powi(2)).sqrt()
    }

    /// Puts the robot into `state` now, keeping the episode (clock, command, actions, history):
    /// a teleport for tests and scripted evaluations. The observation is rewritten at the next
    /// step.
    pub fn place(&mut self, state: &ResetState) {
        self.sim.reset(state);
    }

    /// Base height above the ground under the base [m].
    pub fn base_height(&self, sh: &Shared) -> f64 {
        let p = self.sim.state().base_pos;
        p[2] - sh.ground(p[0], p[1])
    }

    /// Head height above the ground under the base [m] (what the recover task's terms see).
    pub fn head_height(&self, sh: &Shared) -> f64 {
        let s = self.sim.state();
        s.head_height - sh.ground(s.base_pos[0], s.base_pos[1])
    }

    /// The eval scene's settings, when the scene is the eval scene.
    pub fn eval_scene(sh: &Shared) -> Option<&EvalSceneConfig> {
        match sh.cfg.scene {
            SceneKind::Eval => sh.cfg.eval.as_ref(),
            _ => None,
        }
    }

    /// Whether the scene is the terrain grid.
    pub fn on_grid(sh: &Shared) -> bool {
        sh.cfg.scene == SceneKind::Grid
    }
}
