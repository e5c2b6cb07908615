//! Simulator configuration: rates, solver, collisions, PD gains, default pose, divergence limits.
//!
//! Parsed with serde (`deny_unknown_fields`) and checked by [`SimConfig::validate`], whose errors
//! name the field and the value. Defaults are the paper's training set-up (dt 0.005 s x 4 = 50 Hz);
//! [`SimConfig::pd_500hz`] is the paper's deployment rate (dt 0.002 s x 10, PD at 500 Hz).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::robot::{self, GainGroup, NUM_JOINTS};

/// Which geoms collide (mjlab's three set-ups). Recovery needs [`Collisions::Full`]: a fallen body
/// touches the ground with torso, arms and knees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Collisions {
    /// Every collision geom against the ground and each other (self-collision on).
    Full,
    /// Every collision geom against the ground, no self-collision.
    FullWithoutSelf,
    /// Only the 14 sole capsules against the ground.
    FeetOnly,
}

/// Kp [N m/rad] and Kd [N m s/rad] of one gain group.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Gains {
    /// Stiffness [N m/rad].
    pub kp: f64,
    /// Damping [N m s/rad].
    pub kd: f64,
}

/// The paper's table "PD gains".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PdGains {
    pub hip: Gains,
    pub knee: Gains,
    pub ankle: Gains,
    pub shoulder: Gains,
    pub elbow: Gains,
}

impl Default for PdGains {
    fn default() -> Self {
        Self {
            hip: Gains { kp: 150.0, kd: 4.0 },
            knee: Gains { kp: 200.0, kd: 6.0 },
            ankle: Gains { kp: 40.0, kd: 2.0 },
            shoulder: Gains { kp: 40.0, kd: 4.0 },
            elbow: Gains { kp: 100.0, kd: 4.0 },
        }
    }
}

impl PdGains {
    pub fn of(&self, group: GainGroup) -> Gains {
        match group {
            GainGroup::Hip => self.hip,
            GainGroup::Knee => self.knee,
            GainGroup::Ankle => self.ankle,
            GainGroup::Shoulder => self.shoulder,
            GainGroup::Elbow => self.elbow,
        }
    }

    /// (Kp, Kd) per joint in paper order.
    pub fn per_joint(&self) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS]) {
        let kp = std::array::from_fn(|i| self.of(robot::JOINTS[i].group).kp);
        let kd = std::array::from_fn(|i| self.of(robot::JOINTS[i].group).kd);
        (kp, kd)
    }
}

/// Limits past which an environment counts as diverged and is reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceLimits {
    /// Largest plausible joint speed [rad/s] (motors peak at 37; tasks terminate far below,
    /// e.g. HoST at 300: this is the simulator's own safety net).
    pub max_joint_speed: f64,
    /// Largest plausible base linear speed [m/s].
    pub max_base_speed: f64,
    /// Largest plausible distance of the base from the world origin [m].
    pub max_base_distance: f64,
}

impl Default for DivergenceLimits {
    fn default() -> Self {
        Self {
            max_joint_speed: 1000.0,
            max_base_speed: 50.0,
            max_base_distance: 1.0e4,
        }
    }
}

/// How a policy action `a` becomes the joint targets of a policy step.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// `q_target = q_default + alpha * a`: the paper's Eq. 3 (read as a PD law).
    #[default]
    Default,
    /// `q_target = q + alpha * a`, `q` the joint positions when the action is applied (once per
    /// policy step; HoST recomputes it every substep, which makes the action a torque
    /// `Kp alpha a`). The action noise random-walks the posture; zero leaves only the damping,
    /// so a posture is held by actions that cancel gravity. HoST's recovery convention
    /// (reference-facts ambiguity 4). The student keeps `Default`; distillation
    /// converts a `Current` teacher's labels through the joint targets.
    Current,
    /// HoST's recovery convention as its code runs it: `q_target = q + alpha * a` with `q`
    /// re-read every physics substep, so the PD applies `tau = Kp alpha a - Kd qd` (a torque
    /// command in units of `Kp alpha`). Zero action leaves only the damping. With the force
    /// curriculum's `action_scale_step`, `alpha` is HoST's action bound `beta`, lowered per env
    /// as the robot learns (`ahc_env::ForceCurriculum`). [`SimConfig::joint_targets`] gives
    /// the targets at the instant the action is applied.
    Offset,
}

impl ActionMode {
    /// What `alpha a` is added to: the default pose or the joint positions `q` now [rad].
    pub fn base<'a>(
        self,
        default_q: &'a [f64; NUM_JOINTS],
        q: &'a [f64; NUM_JOINTS],
    ) -> &'a [f64; NUM_JOINTS] {
        match self {
            Self::Default => default_q,
            Self::Current | Self::Offset => q,
        }
    }
}

/// Everything the simulator needs to build and step the G1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Path of mjlab's `g1.xml`; empty = the copy that `make setup` installs under `.deps/`
    /// (or `$AHC_G1_XML` when set).
    pub model_path: PathBuf,
    /// Physics time step [s].
    pub dt: f64,
    /// Physics steps per policy step (policy rate = 1 / (dt * decimation)).
    pub decimation: usize,
    /// Constraint solver iterations.
    pub solver_iterations: i32,
    /// Line-search iterations of the solver.
    pub ls_iterations: i32,
    /// Which geoms collide.
    pub collisions: Collisions,
    /// Sliding friction of the sole capsules (they take priority over the ground's).
    pub foot_friction: f64,
    /// Action scale alpha in `q_target = q_default + alpha * a` (or `q + alpha * a`, see
    /// `action_mode`) [rad per unit action]. The paper gives no value; 0.25 is legged_gym's and
    /// HoST's final one.
    pub action_scale: f64,
    /// The action scale in the standing posture [rad per unit action]; `None` (the
    /// default): `action_scale` in every posture. Set, the scale moves linearly from
    /// `action_scale` while down to this one standing ([`crate::pd::PostureScale`]): the
    /// pelvis upright (`upright_band`, of the cosine of its tilt, what the IMU measures) and
    /// the legs near the default pose (`upright_leg_band`). For recovery: large actions and
    /// noise to rise from the ground, small ones to balance once up (docs/results).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upright_action_scale: Option<f64>,
    /// Pelvis uprightness band [cos of the tilt] over which the action scale moves from
    /// `action_scale` to `upright_action_scale`.
    pub upright_band: [f64; 2],
    /// RMS deviation of the 12 leg joints from the default pose [rad] over which the action
    /// scale moves from `upright_action_scale` (at `[0]` and below) back to `action_scale` (at
    /// `[1]` and above): an upright robot that sits or kneels keeps the large scale.
    pub upright_leg_band: [f64; 2],
    /// Shin uprightness band [cos of the shins' tilt from the vertical, mean of the two legs,
    /// [`crate::pd::shin_uprightness`]] over which the action scale moves from
    /// `action_scale` (at `[0]` and below) to `upright_action_scale` (at `[1]` and above);
    /// `None` (the default): no shin weight. The default pose has 0.94, a deep squat about
    /// 0.6, sitting or kneeling (shins near horizontal) 0.2 or less: set, a robot that sits
    /// upright keeps the large scale even with its legs near the default pose's deviation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upright_shin_band: Option<[f64; 2]>,
    /// What an action is relative to: the default pose (the paper's convention, every walking
    /// teacher and the student) or the current joint positions (HoST's recovery convention).
    pub action_mode: ActionMode,
    /// PD gains per joint group.
    pub gains: PdGains,
    /// Default joint angles [rad] by joint name; joints not named are 0. Defaults: mjlab's G1
    /// "knees bent" pose.
    pub default_pose: BTreeMap<String, f64>,
    /// Base height [m] above the ground for the standing reset in the default pose.
    pub standing_height: f64,
    /// Set the joints' armature to the motors' reflected inertia (stabilizes stiff PD).
    pub armature: bool,
    /// Integrate the PD damping implicitly (see `robot_sim.rs`): without it, Kd 4 on the light
    /// shoulder-yaw joint is unstable at dt 0.005 (Kd dt / I > 2), and the arms chatter.
    pub implicit_damping: bool,
    /// Limit the PD torque to the motors' torque-speed envelope (see `pd.rs`): full torque at
    /// rest, none in the direction of motion at the no-load speed, full braking torque.
    pub torque_speed_limit: bool,
    /// Normal contact speed [m/s] above which a ground contact takes the episode's restitution
    /// (`physics::damping_ratio`); slower contacts keep the model's critically damped contact.
    /// PhysX, the paper's simulator, applies restitution only above its bounce threshold
    /// (legged_gym sets 0.5 m/s), so a robot standing or stepping slowly does not bounce; 0
    /// gives every ground contact the restitution.
    pub bounce_threshold: f64,
    /// Weld the pelvis to the world where it is built (legged_gym's `fix_base_link`): for tests
    /// and gain tuning. Static bodies are then not fused (the pelvis would fuse into the world).
    pub fixed_base: bool,
    /// Divergence limits.
    pub divergence: DivergenceLimits,
}

impl Default for SimConfig {
    fn default() -> Self {
        // mjlab's G1 "knees bent" pose (hands clear of the hips, unlike its "home" pose).
        let pose = [
            ("left_hip_pitch_joint", -0.312),
            ("right_hip_pitch_joint", -0.312),
            ("left_knee_joint", 0.669),
            ("right_knee_joint", 0.669),
            ("left_ankle_pitch_joint", -0.363),
            ("right_ankle_pitch_joint", -0.363),
            ("left_shoulder_pitch_joint", 0.2),
            ("right_shoulder_pitch_joint", 0.2),
            ("left_shoulder_roll_joint", 0.2),
            ("right_shoulder_roll_joint", -0.2),
            ("left_elbow_joint", 0.6),
            ("right_elbow_joint", 0.6),
        ];
        Self {
            model_path: PathBuf::new(),
            dt: 0.005,
            decimation: 4,
            solver_iterations: 10,
            ls_iterations: 20,
            collisions: Collisions::Full,
            foot_friction: 0.6,
            action_scale: 0.25,
            upright_action_scale: None,
            upright_band: [0.5, 0.9],
            upright_leg_band: [0.2, 0.5],
            upright_shin_band: None,
            action_mode: ActionMode::Default,
            gains: PdGains::default(),
            default_pose: pose.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
            standing_height: 0.76,
            armature: true,
            implicit_damping: true,
            torque_speed_limit: true,
            bounce_threshold: 0.5,
            fixed_base: false,
            divergence: DivergenceLimits::default(),
        }
    }
}

impl SimConfig {
    /// The paper's deployment rates: dt 0.002 s, decimation 10 (PD at 500 Hz, policy at 50 Hz).
    pub fn pd_500hz() -> Self {
        Self {
            dt: 0.002,
            decimation: 10,
            ..Self::default()
        }
    }

    /// The action scale of a posture ([`crate::pd::PostureScale`]).
    pub fn posture_scale(&self) -> crate::pd::PostureScale {
        crate::pd::PostureScale {
            alpha: self.action_scale,
            upright: self.upright_action_scale,
            tilt_band: self.upright_band,
            leg_band: self.upright_leg_band,
            shin_band: self.upright_shin_band,
        }
    }

    /// These settings with `policy`'s action convention: how an action becomes joint targets
    /// (`action_mode`, `default_pose`, `action_scale` and its posture schedule), so that a
    /// policy trained under `policy` acts in this simulator as it was trained to.
    pub fn with_actions_of(&self, policy: &SimConfig) -> SimConfig {
        SimConfig {
            action_mode: policy.action_mode,
            default_pose: policy.default_pose.clone(),
            action_scale: policy.action_scale,
            upright_action_scale: policy.upright_action_scale,
            upright_band: policy.upright_band,
            upright_leg_band: policy.upright_leg_band,
            upright_shin_band: policy.upright_shin_band,
            ..self.clone()
        }
    }

    /// The joint targets `action` asks for in this config's convention, at joint positions `q`
    /// (`ActionMode`, `upright_action_scale`) and base-frame gravity direction `gravity` [rad].
    pub fn joint_targets(
        &self,
        q: &[f64; NUM_JOINTS],
        gravity: &[f64; 3],
        action: &[f32],
    ) -> [f64; NUM_JOINTS] {
        let default_q = self.default_q();
        let mut t = [0.0; NUM_JOINTS];
        let base = self.action_mode.base(&default_q, q);
        let alpha = self.posture_scale().at(q, &default_q, gravity);
        crate::pd::decode_action(base, alpha, action, &mut t);
        t
    }

    /// The action that asks for the joint `targets` in this config's convention at joint
    /// positions `q` and gravity direction `gravity`: the inverse of
    /// [`SimConfig::joint_targets`].
    pub fn action_for(
        &self,
        q: &[f64; NUM_JOINTS],
        gravity: &[f64; 3],
        targets: &[f64; NUM_JOINTS],
    ) -> [f32; NUM_JOINTS] {
        let default_q = self.default_q();
        let base = self.action_mode.base(&default_q, q);
        let alpha = self.posture_scale().at(q, &default_q, gravity);
        std::array::from_fn(|i| ((targets[i] - base[i]) / alpha) as f32)
    }

    /// Policy step [s].
    pub fn policy_dt(&self) -> f64 {
        self.dt * self.decimation as f64
    }

    /// Default joint angles [rad] in paper order.
    pub fn default_q(&self) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| {
            self.default_pose
                .get(robot::JOINTS[i].name)
                .copied()
                .unwrap_or(0.0)
        })
    }

    /// Checks every field; the error names the field and the bad value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field: &str, value: String, why: &str| {
            Err(ConfigError {
                field: field.to_string(),
                value,
                reason: why.to_string(),
            })
        };
        if !(self.dt > 0.0 && self.dt <= 0.02) {
            return bad("dt", self.dt.to_string(), "must be in (0, 0.02] s");
        }
        if self.decimation == 0 || self.decimation > 100 {
            return bad(
                "decimation",
                self.decimation.to_string(),
                "must be in 1..=100",
            );
        }
        if self.solver_iterations < 1 {
            return bad(
                "solver_iterations",
                self.solver_iterations.to_string(),
                "must be >= 1",
            );
        }
        if !(self.bounce_threshold >= 0.0 && self.bounce_threshold.is_finite()) {
            return bad(
                "bounce_threshold",
                self.bounce_threshold.to_string(),
                "must be finite and >= 0 m/s",
            );
        }
        if self.ls_iterations < 1 {
            return bad(
                "ls_iterations",
                self.ls_iterations.to_string(),
                "must be >= 1",
            );
        }
        if !(self.foot_friction > 0.0 && self.foot_friction.is_finite()) {
            return bad(
                "foot_friction",
                self.foot_friction.to_string(),
                "must be > 0",
            );
        }
        if !(self.action_scale > 0.0 && self.action_scale.is_finite()) {
            return bad("action_scale", self.action_scale.to_string(), "must be > 0");
        }
        if let Some(up) = self.upright_action_scale {
            if !(up > 0.0 && up.is_finite()) {
                return bad("upright_action_scale", up.to_string(), "must be > 0");
            }
        }
        let [lo, hi] = self.upright_band;
        if !(-1.0 <= lo && lo < hi && hi <= 1.0) {
            return bad(
                "upright_band",
                format!("{:?}", self.upright_band),
                "must be [lo, hi] with -1 <= lo < hi <= 1 (cosines of the pelvis tilt)",
            );
        }
        let [lo, hi] = self.upright_leg_band;
        if !(0.0 <= lo && lo < hi && hi.is_finite()) {
            return bad(
                "upright_leg_band",
                format!("{:?}", self.upright_leg_band),
                "must be [lo, hi] with 0 <= lo < hi [rad, RMS leg deviation]",
            );
        }
        if let Some(band @ [lo, hi]) = self.upright_shin_band {
            if !(-1.0 <= lo && lo < hi && hi <= 1.0) {
                return bad(
                    "upright_shin_band",
                    format!("{band:?}"),
                    "must be [lo, hi] with -1 <= lo < hi <= 1 (cosines of the shins' tilt)",
                );
            }
        }
        for (name, g) in [
            ("hip", self.gains.hip),
            ("knee", self.gains.knee),
            ("ankle", self.gains.ankle),
            ("shoulder", self.gains.shoulder),
            ("elbow", self.gains.elbow),
        ] {
            if !(g.kp >= 0.0 && g.kd >= 0.0 && g.kp.is_finite() && g.kd.is_finite()) {
                return bad(
                    &format!("gains.{name}"),
                    format!("{g:?}"),
                    "kp and kd must be finite and >= 0",
                );
            }
        }
        for (name, angle) in &self.default_pose {
            if robot::joint_index(name).is_none() {
                return bad(
                    "default_pose",
                    name.clone(),
                    "is not one of the 20 joints (see `ahc env --help` or robot.rs for the names)",
                );
            }
            if !angle.is_finite() {
                return bad(
                    &format!("default_pose.{name}"),
                    angle.to_string(),
                    "must be finite",
                );
            }
        }
        if !(self.standing_height > 0.3 && self.standing_height < 2.0) {
            return bad(
                "standing_height",
                self.standing_height.to_string(),
                "must be in (0.3, 2.0) m",
            );
        }
        let d = &self.divergence;
        if !(d.max_joint_speed > 0.0 && d.max_base_speed > 0.0 && d.max_base_distance > 0.0) {
            return bad("divergence", format!("{d:?}"), "limits must be > 0");
        }
        Ok(())
    }
}
