//! Environment configuration: which task, the simulator, the scene, observations, commands,
//! randomization and the task's own settings. `EnvConfig::walk()` and `EnvConfig::recover()` are
//! the paper's stage-1 set-ups; every field can be overridden from TOML (`deny_unknown_fields`:
//! a misspelled key is an error that names it).

use std::collections::BTreeMap;

use ahc_sim::SimConfig;
use ahc_terrain::TerrainGridConfig;
use serde::{Deserialize, Serialize};

use crate::command::CommandConfig;
use crate::error::EnvError;
use crate::eval_scene::EvalSceneConfig;
use crate::level_curriculum::{LevelCurriculum, LevelDefaults};
use crate::obs::{ObsNoise, ObsScales};
use crate::randomization::RandomizationConfig;
use crate::terms::recover::RecoverTermParams;
use crate::terms::walk::WalkTermParams;

/// The two behaviors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// Walking on velocity commands.
    Walk,
    /// Standing up from supine or prone.
    Recover,
}

/// Where the envs live.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SceneKind {
    /// A plane (stage 1).
    Plane,
    /// The terrain grid with its curriculum (fine-tuning).
    Grid,
    /// One of the paper's four evaluation patches (`EnvConfig::eval` says which); one episode
    /// per env, no reset.
    Eval,
}

/// Settings of the walking task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct WalkConfig {
    /// Episode length [s].
    pub episode_length: f64,
    /// Term parameters.
    pub terms: WalkTermParams,
    /// Scale overrides by term name (0 switches a term off).
    pub scales: BTreeMap<String, f64>,
    /// Clip the step reward at zero (legged_gym's `only_positive_rewards`): with penalties
    /// dominating early, an unclipped return teaches the policy to fall at once (measured: 6-step
    /// episodes after 100 iterations of the cpu preset).
    pub only_positive_rewards: bool,
    /// Bodies whose contact with the ground ends the episode (the torso is fused into the
    /// pelvis).
    pub terminate_contacts: Vec<String>,
    /// Whether a `terminate_contacts` body touching the robot itself (a hand on the torso)
    /// ends the episode too. Off: self-contact is the `collision` term's business, and the
    /// fused torso is large enough that an arm swinging against it would end episodes of a
    /// robot that stands.
    pub terminate_on_self_contact: bool,
    /// Bodies counted by the collision term.
    pub collision_bodies: Vec<String>,
    /// The episode ends when the base is lower than this above the terrain [m].
    pub min_base_height: f64,
    /// The episode ends when the base tilts so far that gravity's base-frame z exceeds this
    /// (-1 upright, 0 lying on the side).
    pub max_gravity_z: f64,
}

impl Default for WalkConfig {
    fn default() -> Self {
        let both = |s: &str| vec![format!("left_{s}"), format!("right_{s}")];
        Self {
            episode_length: 20.0,
            terms: WalkTermParams::default(),
            scales: BTreeMap::new(),
            only_positive_rewards: true,
            terminate_contacts: vec!["pelvis".into()],
            terminate_on_self_contact: false,
            collision_bodies: [
                both("hip_roll_link"),
                both("hip_yaw_link"),
                both("knee_link"),
                both("elbow_link"),
            ]
            .concat(),
            min_base_height: 0.4,
            max_gravity_z: -0.5,
        }
    }
}

/// HoST's upward-force curriculum: an upward force on the base while the robot is rising. Each
/// env has its own force; when the mean final head height of the envs resetting in one step
/// passes `head_height`, each of those envs loses `step` newtons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ForceCurriculum {
    pub enabled: bool,
    /// Initial force as a share of the robot's weight.
    pub initial_share: f64,
    /// Change per qualifying reset of an env [N].
    pub step: f64,
    /// When an env's force changes.
    pub rule: ForceRule,
    /// [`ForceRule::HeadHeight`]: mean head height of resetting envs [m] that triggers a
    /// decrease.
    pub head_height: f64,
    /// Apply while -gravity_z (base uprightness) exceeds this.
    pub min_uprightness: f64,
    /// HoST's action bound `beta`: each change of an env's force by `-step` (`+step`) also
    /// changes its action scale (`sim.action_scale`, the start) by `-action_scale_step`
    /// (`+action_scale_step`), within [`action_scale_min`, `sim.action_scale`]. HoST: 0.02
    /// from 1.0 down to 0.25, with `sim.action_mode = "offset"`. 0 leaves the scale fixed.
    pub action_scale_step: f64,
    /// Lowest action scale of the action bound [rad per unit action] (HoST 0.25).
    pub action_scale_min: f64,
    /// Head heights [m] above the ground under the base over which the force fades: the whole force while the head is at
    /// `[0]` or below, none at `[1]` or above, linear between. None (the default, HoST's):
    /// the same force at any height. A band below 1 m helps the robot rise but lets it
    /// stand at its own weight, so the balance it learns up there is the balance it needs
    /// alone (a lifted robot that stands is light and hops).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_band: Option<[f64; 2]>,
    /// A harness on the pelvis beside the lift: it rights the pelvis and holds it over the
    /// feet, acting and fading with the lift (its gains times the env's force over the
    /// initial force). None (the default, HoST's): the lift alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harness: Option<Harness>,
    /// Lift only the fallen starts that lie supine (false, the default and HoST's: every
    /// fallen start). The force rules then judge only those episodes, so an env's force
    /// follows its supine episodes alone: help for the half of the starts a policy has not
    /// learned, none for the half it has.
    #[serde(default)]
    pub supine_only: bool,
}

/// Gains of the [`ForceCurriculum::harness`] at the whole initial force, applied to the pelvis
/// (MuJoCo's `xfrc_applied`, at its centre of mass, world frame, set once per policy step):
/// torque `tilt_stiffness * (z_b x z_w) - tilt_damping * w_xy` (`z_b` the pelvis's up axis,
/// so the righting torque is `tilt_stiffness * sin(tilt)`; `w_xy` its world angular
/// velocity's horizontal part) and force `center_stiffness * (p_feet - p_base)_xy -
/// center_damping * v_base_xy` (`p_feet` the mean of the two soles) plus
/// `-vertical_damping * v_base_z`. The damping terms act only on fast motion: a policy that
/// moves slowly gets almost no help from them, so what it learns under them holds without.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Harness {
    /// [N m / rad]
    pub tilt_stiffness: f64,
    /// [N m s / rad]
    pub tilt_damping: f64,
    /// [N / m]
    pub center_stiffness: f64,
    /// [N s / m]
    pub center_damping: f64,
    /// [N s / m], 0 when not given.
    #[serde(default)]
    pub vertical_damping: f64,
}

impl Harness {
    /// Torque (3) and force (3) on the pelvis, world frame, at the whole initial force, for a
    /// base at `base_pos` with orientation `base_quat` (w, x, y, z), world linear velocity
    /// `base_vel`, body angular velocity `base_ang_vel` and soles at `feet`.
    pub fn wrench(
        &self,
        base_pos: [f64; 3],
        base_quat: [f64; 4],
        base_vel: [f64; 3],
        base_ang_vel: [f64; 3],
        feet: [[f64; 3]; 2],
    ) -> [f64; 6] {
        let up = ahc_sim::math::quat_rotate(&base_quat, &[0.0, 0.0, 1.0]);
        let w = ahc_sim::math::quat_rotate(&base_quat, &base_ang_vel);
        let mid = |k: usize| 0.5 * (feet[0][k] + feet[1][k]);
        [
            self.center_stiffness * (mid(0) - base_pos[0]) - self.center_damping * base_vel[0],
            self.center_stiffness * (mid(1) - base_pos[1]) - self.center_damping * base_vel[1],
            -self.vertical_damping * base_vel[2],
            // up x (0, 0, 1) = (up_y, -up_x, 0)
            self.tilt_stiffness * up[1] - self.tilt_damping * w[0],
            -self.tilt_stiffness * up[0] - self.tilt_damping * w[1],
            0.0,
        ]
    }
}

impl ForceCurriculum {
    /// Every env's force at the start [N]: `initial_share` of the weight of a robot of `mass`
    /// [kg]; the harness's gains hold in full at this force.
    pub fn initial_force(&self, mass: f64) -> f64 {
        self.initial_share * mass * 9.81
    }

    /// Checks the fields against the env's starting action scale `alpha`; the error names
    /// the field and its value.
    pub fn validate(&self, alpha: f64) -> Result<(), EnvError> {
        let name = |n: &str| format!("recover.force_curriculum.{n}");
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        #[rustfmt::skip]
        let rules = [
            ("initial_share", self.initial_share, nonneg(self.initial_share), ">= 0".to_string()),
            ("step", self.step, nonneg(self.step), ">= 0 N".into()),
            ("head_height", self.head_height, self.head_height.is_finite(), "finite".into()),
            ("min_uprightness", self.min_uprightness, self.min_uprightness.is_finite(),
                "finite".into()),
            ("action_scale_step", self.action_scale_step, nonneg(self.action_scale_step),
                ">= 0".into()),
            // Only read with an action bound.
            ("action_scale_min", self.action_scale_min,
                self.action_scale_step == 0.0
                    || (self.action_scale_min > 0.0 && self.action_scale_min <= alpha),
                format!("in (0, sim.action_scale = {alpha}]")),
        ];
        for (field, v, holds, req) in rules {
            if !holds {
                return Err(EnvError::config(&name(field), v, &format!("must be {req}")));
            }
        }
        if let Some(h) = self.harness {
            for (field, v) in [
                ("tilt_stiffness", h.tilt_stiffness),
                ("tilt_damping", h.tilt_damping),
                ("center_stiffness", h.center_stiffness),
                ("center_damping", h.center_damping),
                ("vertical_damping", h.vertical_damping),
            ] {
                if !nonneg(v) {
                    return Err(EnvError::config(
                        &name(&format!("harness.{field}")),
                        v,
                        "must be >= 0",
                    ));
                }
            }
        }
        if let Some([lo, hi]) = self.head_band
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(EnvError::config(
                &name("head_band"),
                format!("{:?}", [lo, hi]),
                "must be [lo, hi] with lo < hi [m]",
            ));
        }
        Ok(())
    }
}

impl Default for ForceCurriculum {
    fn default() -> Self {
        Self {
            enabled: false,
            initial_share: 0.6,
            step: 20.0,
            rule: ForceRule::HeadHeight,
            head_height: 0.9,
            min_uprightness: 0.5,
            action_scale_step: 0.0,
            action_scale_min: 0.25,
            head_band: None,
            harness: None,
            supine_only: false,
        }
    }
}

/// When the force curriculum changes an env's force (on that env's reset).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ForceRule {
    /// HoST's: when the mean final head height of the envs resetting in one step passes
    /// `head_height`, each of them loses `step`. A policy that bounces (stands, falls, stands
    /// again) ends half of its episodes with the head up and loses its help as well.
    #[default]
    HeadHeight,
    /// The evaluation's rule per env: an episode that recovered (up at the time-out, no fall
    /// from standing) lowers the env's force by `step`; one that fell from standing raises it
    /// by `step`, up to the initial force; one that never stood leaves it.
    Recovered,
    /// Help as needed, per env: an episode that stood at some point (the head above 1 m at
    /// its end, or a fall from standing) lowers the env's force by `step`; one that never
    /// stood raises it by `step`, up to the initial force. The force settles where about half
    /// of an env's episodes get up, and goes to 0 once the policy rises alone, whether or not
    /// it stays up (HoST's rule and `Recovered` wait for a robot that stays up, which a lifted
    /// robot, light and hopping, seldom does: the force stays at its start).
    Reached,
}

/// The deepest crouch of a standing start (`recover.standing_start_crouch` = 1), per leg: hip
/// pitch, knee and ankle pitch [rad]. Their sum is 0 as in the default pose, so the pelvis
/// stays upright over flat feet; the ankle sits at its range's end (-0.87 rad).
pub const CROUCH_POSE: [(&str, f64); 3] = [
    ("hip_pitch_joint", -1.0),
    ("knee_joint", 1.87),
    ("ankle_pitch_joint", -0.87),
];

/// The default phase range of the clip starts: the whole clip.
fn whole_clip() -> [f64; 2] {
    [0.0, 1.0]
}

/// Sitting and kneeling heads (0.5 m) up to the last moments before standing (0.95 m).
fn replay_head_band() -> [f64; 2] {
    [0.5, 0.95]
}

/// How many recorded states the `recovered` replay source keeps.
fn replay_pool_size() -> usize {
    256
}

/// Which fallen-start episodes the randomization curriculum counts as successes
/// (`recover.randomization_judge`).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum RandomizationJudge {
    /// Up at the time-out (head above 1 m), falls on the way or not.
    #[default]
    Stood,
    /// The evaluation's success: up at the time-out and no fall after standing.
    Recovered,
}

/// Which episodes the replay starts record their states from (`recover.replay_start_source`).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ReplaySource {
    /// Each env its own last fallen-start episode, whatever became of it.
    #[default]
    Own,
    /// Episodes of any env that recovered (the evaluation's rule), fallen starts and replay
    /// starts alike: one state of each such episode joins a pool shared by all envs (the
    /// newest `replay_pool_size`), and a replay start begins in one drawn from it. Starts
    /// along ways up that worked, a reverse curriculum along the policy's own successes.
    Recovered,
}

/// A reverse curriculum of the clip starts (a project addition, neither HoST nor the paper has
/// it): they begin near the top of the way up and reach further down as the policy succeeds
/// from them. A level in [0, 1] sets the phases drawn to the top `level` of
/// `recover.clip_start_phase` ([`RecoverConfig::clip_phase_range`]: level 1 is the configured
/// range, 0 its upper end only). The level moves by the rule
/// ([`crate::level_curriculum::LevelRule`]) after each window of `num_envs` finished clip
/// starts (the first, shortened episodes left out), judged by the evaluation's rule (up at
/// the time-out, no fall from standing on the way); it is saved with every checkpoint and
/// logged as `curriculum/clip_start_phase_low`.
///
/// Why: starts along the last 40 % of the clips (`clip_start_phase = [0.6, 1.0]`) taught
/// recovering from half of them within 5.4e6 env steps and gave the first fallen-start
/// successes, none from the lower phases (docs/results, session 15); the curriculum moves the
/// starts down as that part is learned instead of a fixed range. The default shares bracket
/// that run's training success from its starts (26-52 % per 20 iterations over 300-500, with
/// exploration noise).
pub type ClipCurriculum = LevelCurriculum<ClipPhaseLevel>;

/// The clip curriculum's defaults: off; from level 0.25 (the last quarter of the way up),
/// 0.05 per window, further down at 35 % success, back up below 15 %.
#[derive(Clone, Copy, Debug, Default, PartialEq, schemars::JsonSchema)]
pub struct ClipPhaseLevel;

impl LevelDefaults for ClipPhaseLevel {
    const INITIAL_LEVEL: f64 = 0.25;
    const STEP: f64 = 0.05;
    const UP_SHARE: f64 = 0.35;
    const DOWN_SHARE: f64 = 0.15;
}

/// Settings of the recovery task (HoST's set-up).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RecoverConfig {
    /// Episode length [s] (HoST: 10).
    pub episode_length: f64,
    pub terms: RecoverTermParams,
    /// Scale overrides by term name (0 switches a term off).
    pub scales: BTreeMap<String, f64>,
    /// Weights of the four groups in the multi-critic advantage (HoST: task 2.5, style 1,
    /// regularization 0.1, post-task 1).
    pub group_weights: BTreeMap<String, f64>,
    /// Unactuated start [s] (HoST: 0.6): the robot falls limp.
    pub unactuated: f64,
    /// Base height of the fallen start above the terrain [m] (HoST: 0.5).
    pub spawn_height: f64,
    /// Share of prone starts (the rest are supine).
    pub prone_share: f64,
    /// Share of the clip starts that begin in the prone clip (the rest in the supine one).
    /// None (the default): `prone_share`, as for the fallen starts. 0 spends every clip start
    /// on the supine way up while the fallen starts keep `prone_share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clip_prone_share: Option<f64>,
    /// Share of training episodes that start standing in the default pose, actuated from the
    /// first step and without the upward force, instead of fallen (neither HoST nor the paper
    /// has them; 0 by default). They teach the balance that a policy which gets up needs to
    /// stay up (the post-task group pays from the first step), in the spirit of reference state
    /// initialization. They are left out of the curricula (force, terrain level,
    /// randomization level) and of the recovery statistics, which describe fallen starts only;
    /// `episode/standing_start_kept_share` reports them. Never used by the evaluation scene.
    pub standing_start_share: f64,
    /// How deep a standing start may crouch, in [0, 1] (0 by default: the default pose). Each
    /// standing start draws a depth `u` uniformly in [0, this] and blends the legs' hip pitch,
    /// knee and ankle pitch from the default pose by `u` toward [`CROUCH_POSE`] (a deep squat
    /// with the feet flat and the pelvis upright), the base lowered so the feet stay where they
    /// stand: starts along the way up, so that rising the last part of the way slowly is
    /// trained beside balance (a reverse curriculum of start states).
    #[serde(default)]
    pub standing_start_crouch: f64,
    /// Share of training episodes that start in a pose of the built-in kinematic stand-up
    /// clips (`ahc_motion::generate::stand_up`, supine or prone as `prone_share` draws), at a
    /// phase drawn uniformly in `clip_start_phase` of the clip, at rest, actuated from the
    /// first step and without the upward force (0 by default; neither HoST nor the paper has
    /// them). Reference state initialization along a way up: sitting on the hands, on all
    /// fours, squatting over the feet. Like standing starts they are left out of the curricula
    /// and the recovery statistics; `episode/clip_start_recovered_share` reports them. Never
    /// used by the evaluation scene; with `standing_start_share` at most 1.
    #[serde(default)]
    pub clip_start_share: f64,
    /// Phase range of the clip starts, as fractions of the clip's duration in [0, 1] (0: lying,
    /// 1: standing; default the whole clip).
    #[serde(default = "whole_clip")]
    pub clip_start_phase: [f64; 2],
    /// How much of the clip's own motion a clip start begins with, in [0, 2]: its joint, base
    /// linear and base angular velocities at the drawn phase (the slopes of the clip's frames,
    /// [`ahc_motion::MotionClip::joint_vel_at`]) times this. 0 (the default): at rest, as
    /// before. Reference state initialization with velocities (DeepMimic's RSI): a static pose
    /// along a way up that needs momentum (sitting to squatting over the feet) cannot be left
    /// the way the clip leaves it.
    #[serde(default)]
    pub clip_start_velocity: f64,
    /// The clip starts' reverse curriculum over `clip_start_phase` (off by default).
    #[serde(default)]
    pub clip_curriculum: ClipCurriculum,
    /// Share of training episodes that start from a state the same env recorded in its own
    /// last fallen-start episode that had one: a moment, drawn uniformly over that episode's
    /// actuated steps with the head in `replay_start_head_band`, with its velocities (0 by
    /// default; neither HoST nor the paper has them). Starts where the policy's own way up
    /// passes (sitting, kneeling), not where a kinematic clip does. Actuated from the first
    /// step, without the upward force, left out of the curricula and the recovery statistics
    /// like the clip starts (`episode/replay_start_recovered_share`); an env with no state
    /// recorded yet starts fallen. Never used by the evaluation scene; with the standing and
    /// clip shares at most 1.
    #[serde(default)]
    pub replay_start_share: f64,
    /// Head heights above the ground [m] of the moments the replay starts record ([lo, hi]).
    #[serde(default = "replay_head_band")]
    pub replay_start_head_band: [f64; 2],
    /// Which episodes the replay starts record from (`own` by default: see [`ReplaySource`]).
    #[serde(default)]
    pub replay_start_source: ReplaySource,
    /// States the `recovered` source keeps, the newest first to stay (256 by default).
    #[serde(default = "replay_pool_size")]
    pub replay_pool_size: usize,
    /// Which fallen-start episodes the randomization curriculum counts as successes (`stood`
    /// by default, see [`RandomizationJudge`]). Measured with `stood` (docs/results, session
    /// 32): a teacher whose episodes ended standing in 98 % but recovered by the evaluation's
    /// rule in 55-60 % saw the level go 0 -> 0.4 in 300 iterations while its falls after
    /// standing per episode tripled and its nominal success fell from 0.92 to 0.27.
    #[serde(default)]
    pub randomization_judge: RandomizationJudge,
    /// Termination: any joint faster than this [rad/s] (HoST: 300).
    pub max_joint_speed: f64,
    /// Termination: base faster than this [m/s] (HoST: 20).
    pub max_base_speed: f64,
    /// Termination: after the head has reached `terms.head_height_min` (1 m) in an episode,
    /// the base falling below `fall_base_height` ends it as a failure: the evaluation's rule
    /// (a fall after standing fails the trial) brought into training. Neither HoST nor the
    /// paper has it (off by default). Measured (docs/results, session 8): resuming the
    /// recovery teacher of 9.6e6 env steps with it, the robots learned to stay down (time-outs
    /// 0 -> 64 % in 150 iterations, none of them standing): lying is safer than trying.
    pub terminate_fall_after_standing: bool,
    /// Base height [m] below which a robot that stood has fallen again (HoST's evaluation: 0.5).
    pub fall_base_height: f64,
    pub force_curriculum: ForceCurriculum,
}

impl Default for RecoverConfig {
    fn default() -> Self {
        Self {
            episode_length: 10.0,
            terms: RecoverTermParams::default(),
            scales: BTreeMap::new(),
            group_weights: [
                ("task", 2.5),
                ("style", 1.0),
                ("regularization", 0.1),
                ("post_task", 1.0),
            ]
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
            unactuated: 0.6,
            spawn_height: 0.5,
            prone_share: 0.5,
            clip_prone_share: None,
            standing_start_share: 0.0,
            standing_start_crouch: 0.0,
            clip_start_share: 0.0,
            clip_start_phase: whole_clip(),
            clip_start_velocity: 0.0,
            clip_curriculum: ClipCurriculum::default(),
            replay_start_share: 0.0,
            replay_start_head_band: replay_head_band(),
            replay_start_source: ReplaySource::Own,
            replay_pool_size: replay_pool_size(),
            randomization_judge: RandomizationJudge::Stood,
            max_joint_speed: 300.0,
            max_base_speed: 20.0,
            terminate_fall_after_standing: false,
            fall_base_height: 0.5,
            force_curriculum: ForceCurriculum::default(),
        }
    }
}

impl RecoverConfig {
    /// The phases the clip starts draw from at the clip curriculum's `level`: the top `level`
    /// of `clip_start_phase`, `[hi - level * (hi - lo), hi]` (level 1: the configured range).
    pub fn clip_phase_range(&self, level: f64) -> [f64; 2] {
        let [lo, hi] = self.clip_start_phase;
        [hi - level * (hi - lo), hi]
    }
}

/// Everything an environment needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    pub task: TaskKind,
    pub scene: SceneKind,
    pub sim: SimConfig,
    /// Used when `scene = "grid"`.
    pub terrain: TerrainGridConfig,
    /// Required when `scene = "eval"`: the patch and protocol (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eval: Option<EvalSceneConfig>,
    /// Steps of observation history for the teachers' encoder (paper: 10).
    pub history_len: usize,
    pub obs_scales: ObsScales,
    pub obs_noise: ObsNoise,
    /// Walking commands (the recovery task's command is zero).
    pub command: CommandConfig,
    pub randomization: RandomizationConfig,
    pub walk: WalkConfig,
    pub recover: RecoverConfig,
    /// Multiply rewards by the policy step (legged_gym's and HoST's convention: scales per second).
    pub scale_by_dt: bool,
    /// Shrinks joint position / velocity / torque limits for the limit terms (legged_gym: 0.9).
    pub soft_limit_factor: f64,
    /// Vertical foot force that counts as contact [N].
    pub contact_threshold: f64,
    /// Each env's first episode ends at a random step in `1..=` the episode's steps (a
    /// truncation, bootstrapped like a time-out; left out of the episode statistics), so that
    /// the envs do not run in lockstep: legged_gym's `init_at_random_ep_len`. Without it every
    /// recovery env starts and ends its 10 s episode together and each iteration trains on one
    /// slice of the episode. Off by default; the training presets turn it on. Not in the eval
    /// scene.
    pub random_initial_episode_length: bool,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            task: TaskKind::Walk,
            scene: SceneKind::Plane,
            sim: SimConfig::default(),
            terrain: TerrainGridConfig::default(),
            eval: None,
            history_len: 10,
            obs_scales: ObsScales::default(),
            obs_noise: ObsNoise::default(),
            command: CommandConfig::default(),
            randomization: RandomizationConfig::default(),
            walk: WalkConfig::default(),
            recover: RecoverConfig::default(),
            scale_by_dt: true,
            soft_limit_factor: 0.9,
            contact_threshold: 1.0,
            random_initial_episode_length: false,
        }
    }
}

impl EnvConfig {
    /// The paper's walking teacher set-up (plane).
    pub fn walk() -> Self {
        Self {
            task: TaskKind::Walk,
            ..Self::default()
        }
    }

    /// The paper's recovery teacher set-up (plane).
    pub fn recover() -> Self {
        Self {
            task: TaskKind::Recover,
            ..Self::default()
        }
    }

    /// An evaluation scene: the task of `scene.task` (walk or recover) with its paper defaults,
    /// on `scene.patch`.
    pub fn eval(scene: EvalSceneConfig) -> Self {
        let task = scene.env_task();
        Self {
            scene: SceneKind::Eval,
            eval: Some(scene),
            ..Self::for_task(task)
        }
    }

    pub fn for_task(task: TaskKind) -> Self {
        match task {
            TaskKind::Walk => Self::walk(),
            TaskKind::Recover => Self::recover(),
        }
    }

    /// Episode length of the configured task [s].
    pub fn episode_length(&self) -> f64 {
        match self.task {
            TaskKind::Walk => self.walk.episode_length,
            TaskKind::Recover => self.recover.episode_length,
        }
    }

    /// Checks every part; errors name the field.
    pub fn validate(&self) -> Result<(), EnvError> {
        self.sim.validate().map_err(ahc_sim::SimError::from)?;
        if self.scene == SceneKind::Grid {
            self.terrain.validate()?;
        }
        if self.scene == SceneKind::Eval {
            let Some(eval) = &self.eval else {
                return Err(EnvError::config(
                    "eval",
                    "(missing)",
                    "scene = \"eval\" needs an [eval] section (patch, task)",
                ));
            };
            eval.validate(self.task)?;
            if self.random_initial_episode_length {
                return Err(EnvError::config(
                    "random_initial_episode_length",
                    true,
                    "must be false in the eval scene (every episode runs its full length)",
                ));
            }
            if self.randomization.curriculum.enabled {
                return Err(EnvError::config(
                    "randomization.curriculum.enabled",
                    true,
                    "must be false in the eval scene (the ranges are the configured ones)",
                ));
            }
            if self.recover.force_curriculum.enabled {
                return Err(EnvError::config(
                    "recover.force_curriculum.enabled",
                    true,
                    "must be false in the eval scene (no help in an evaluation)",
                ));
            }
        }
        self.command.validate()?;
        self.recover
            .force_curriculum
            .validate(self.sim.action_scale)?;
        let max_delay_ms =
            (ahc_sim::robot_sim::TARGET_HISTORY - 1) as f64 * self.sim.policy_dt() * 1e3;
        self.randomization.validate(max_delay_ms)?;
        if self.history_len == 0 || self.history_len > 100 {
            return Err(EnvError::config(
                "history_len",
                self.history_len,
                "must be in 1..=100",
            ));
        }
        if !(self.soft_limit_factor > 0.0 && self.soft_limit_factor <= 1.0) {
            return Err(EnvError::config(
                "soft_limit_factor",
                self.soft_limit_factor,
                "must be in (0, 1]",
            ));
        }
        for (field, v) in [
            ("walk.episode_length", self.walk.episode_length),
            ("recover.episode_length", self.recover.episode_length),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(EnvError::config(field, v, "must be > 0 s"));
            }
        }
        self.walk
            .terms
            .validate()
            .map_err(|e| EnvError::config("walk.terms", e, "invalid"))?;
        self.recover
            .terms
            .validate()
            .map_err(|e| EnvError::config("recover.terms", e, "invalid"))?;
        let r = &self.recover;
        if !(r.unactuated >= 0.0 && r.unactuated < r.episode_length) {
            return Err(EnvError::config(
                "recover.unactuated",
                r.unactuated,
                "must be in [0, episode_length) s",
            ));
        }
        if !(0.0..=1.0).contains(&r.prone_share) {
            return Err(EnvError::config(
                "recover.prone_share",
                r.prone_share,
                "must be in [0, 1]",
            ));
        }
        if let Some(c) = r.clip_prone_share
            && !(0.0..=1.0).contains(&c)
        {
            return Err(EnvError::config(
                "recover.clip_prone_share",
                c,
                "must be in [0, 1]",
            ));
        }
        if !(0.0..=1.0).contains(&r.standing_start_crouch) {
            return Err(EnvError::config(
                "recover.standing_start_crouch",
                r.standing_start_crouch,
                "must be in [0, 1]",
            ));
        }
        if !(0.0..=1.0).contains(&r.standing_start_share) {
            return Err(EnvError::config(
                "recover.standing_start_share",
                r.standing_start_share,
                "must be in [0, 1]",
            ));
        }
        if !((0.0..=1.0).contains(&r.clip_start_share)
            && r.clip_start_share + r.standing_start_share <= 1.0)
        {
            return Err(EnvError::config(
                "recover.clip_start_share",
                r.clip_start_share,
                "must be in [0, 1] with recover.standing_start_share at most 1 in all",
            ));
        }
        if !((0.0..=1.0).contains(&r.replay_start_share)
            && r.replay_start_share + r.clip_start_share + r.standing_start_share <= 1.0)
        {
            return Err(EnvError::config(
                "recover.replay_start_share",
                r.replay_start_share,
                "must be in [0, 1] with recover.standing_start_share and clip_start_share at \
                 most 1 in all",
            ));
        }
        if r.replay_pool_size == 0 {
            return Err(EnvError::config(
                "recover.replay_pool_size",
                r.replay_pool_size,
                "must be at least 1",
            ));
        }
        let [lo, hi] = r.replay_start_head_band;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
            return Err(EnvError::config(
                "recover.replay_start_head_band",
                format!("{:?}", r.replay_start_head_band),
                "must be [lo, hi] m with 0 <= lo < hi",
            ));
        }
        if !(0.0..=2.0).contains(&r.clip_start_velocity) {
            return Err(EnvError::config(
                "recover.clip_start_velocity",
                r.clip_start_velocity,
                "must be in [0, 2] (a share of the clip's own velocities)",
            ));
        }
        let [lo, hi] = r.clip_start_phase;
        if !(0.0 <= lo && lo <= hi && hi <= 1.0) {
            return Err(EnvError::config(
                "recover.clip_start_phase",
                format!("{:?}", r.clip_start_phase),
                "must be [lo, hi] with 0 <= lo <= hi <= 1",
            ));
        }
        let cc = &r.clip_curriculum;
        cc.validate("recover.clip_curriculum")?;
        if cc.enabled && r.clip_start_share <= 0.0 {
            return Err(EnvError::config(
                "recover.clip_curriculum.enabled",
                true,
                "needs clip starts (recover.clip_start_share > 0)",
            ));
        }
        if !(r.fall_base_height > 0.0 && r.fall_base_height < r.terms.head_height_min) {
            return Err(EnvError::config(
                "recover.fall_base_height",
                r.fall_base_height,
                "must be in (0, recover.terms.head_height_min) m",
            ));
        }
        for (k, w) in &r.group_weights {
            if !["task", "style", "regularization", "post_task"].contains(&k.as_str()) {
                return Err(EnvError::config(
                    "recover.group_weights",
                    k,
                    "is not a group (task, style, regularization, post_task)",
                ));
            }
            if !w.is_finite() {
                return Err(EnvError::config(
                    &format!("recover.group_weights.{k}"),
                    w,
                    "must be finite",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_harness_rights_the_pelvis_and_pulls_it_over_the_feet() {
        let h = Harness {
            tilt_stiffness: 100.0,
            tilt_damping: 10.0,
            center_stiffness: 200.0,
            center_damping: 20.0,
            vertical_damping: 30.0,
        };
        let feet = [[0.3, 0.1, 0.0], [0.3, -0.1, 0.0]];
        // Upright, at rest, over the feet: nothing.
        let w = h.wrench(
            [0.3, 0.0, 0.7],
            [1.0, 0.0, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            feet,
        );
        assert!(w.iter().all(|v| v.abs() < 1e-12), "{w:?}");
        // Pitched forward by 0.5 rad about y (up axis toward +x), 0.2 m behind the feet,
        // moving backwards and up and pitching further forward.
        let (s, c) = (0.25f64.sin(), 0.25f64.cos());
        let w = h.wrench(
            [0.1, 0.0, 0.7],
            [c, 0.0, s, 0.0],
            [-0.5, 0.0, 0.4],
            [0.0, 1.0, 0.0],
            feet,
        );
        assert!((w[0] - (200.0 * 0.2 + 20.0 * 0.5)).abs() < 1e-9, "{w:?}");
        assert!(w[1].abs() < 1e-12 && w[5] == 0.0, "{w:?}");
        assert!((w[2] + 30.0 * 0.4).abs() < 1e-12, "rising is damped: {w:?}");
        // Torque about -y (pitching back): stiffness * sin(0.5) plus the damping of the
        // world pitch rate (body y is world y here).
        assert!(
            (w[4] - (-100.0 * 0.5f64.sin() - 10.0)).abs() < 1e-9,
            "{w:?}"
        );
        assert!(w[3].abs() < 1e-9, "{w:?}");
    }

    #[test]
    fn a_negative_harness_gain_is_an_error_naming_it() {
        let mut fc = ForceCurriculum::default();
        fc.harness = Some(Harness {
            tilt_stiffness: 1.0,
            tilt_damping: 1.0,
            center_stiffness: -1.0,
            center_damping: 1.0,
            vertical_damping: 0.0,
        });
        let err = fc.validate(1.0).unwrap_err().to_string();
        assert!(
            err.contains("recover.force_curriculum.harness.center_stiffness"),
            "{err}"
        );
    }
}
