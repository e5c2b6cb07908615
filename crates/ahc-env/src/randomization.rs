//! Domain randomization: the 12 terms of the paper's table, resampled at every episode, each
//! switchable and with its range in config; random pushes as an option.
//!
//! Where each lands: friction, base CoM offset, payload and link mass on the env's own model
//! copy (`ahc_sim::physics`); restitution in its sim's ground contacts faster than the bounce
//! threshold (`RobotSim::set_restitution`, `sim.bounce_threshold`); Kp, Kd, motor strength and
//! actuation offset in its PD controller (per joint); the action delay in its target history;
//! the initial joint angle scale and offset in its reset state.

use ahc_sim::physics::PhysicsParams;
use ahc_sim::{NUM_JOINTS, layout::Layout};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::EnvError;
use crate::level_curriculum::{LevelCurriculum, LevelDefaults};

/// One randomized quantity: on/off and its uniform range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Uniform {
    pub enabled: bool,
    /// [low, high], in the unit of the field's doc.
    pub range: [f64; 2],
}

impl Uniform {
    const fn on(lo: f64, hi: f64) -> Self {
        Self {
            enabled: true,
            range: [lo, hi],
        }
    }

    /// A sample, or `nominal` when switched off. `level` in [0, 1] (the curriculum's) narrows
    /// the range towards `nominal`: the sample is `nominal + level * (x - nominal)` with `x`
    /// uniform in `range`, so level 1 is the full range and level 0 the nominal value.
    pub fn sample(&self, rng: &mut impl Rng, nominal: f64, level: f64) -> f64 {
        if self.enabled {
            let x = self.range[0] + (self.range[1] - self.range[0]) * rng.random::<f64>();
            nominal + level * (x - nominal)
        } else {
            nominal
        }
    }
}

/// A curriculum for the randomization ranges: every range starts narrowed to `initial_level`
/// of its width about the nominal robot (see [`Uniform::sample`]) and widens by `step`
/// whenever at least `up_share` of a window of finished episodes succeeded (walk: reached
/// the time-out; recover: reached it standing); it narrows by `step` when fewer than
/// `down_share` did. A window is `num_envs` finished episodes (the first, shortened episodes
/// of a random initial length do not count). The level is saved with every checkpoint.
///
/// Why: with the paper's full table from the first iteration (0-100 ms of delay, friction
/// down to 0.1, Kp x strength down to 0.64) the walker never learned to stand on 2 cores;
/// without randomization it did (docs/results, "Standing").
pub type RandomizationCurriculum = LevelCurriculum<RandomizationLevel>;

/// The randomization curriculum's defaults: off; from level 0 (the nominal robot), 0.1 per
/// window, wider at 80 % success, narrower below 50 %.
#[derive(Clone, Copy, Debug, Default, PartialEq, schemars::JsonSchema)]
pub struct RandomizationLevel;

impl LevelDefaults for RandomizationLevel {
    const INITIAL_LEVEL: f64 = 0.0;
    const STEP: f64 = 0.1;
    const UP_SHARE: f64 = 0.8;
    const DOWN_SHARE: f64 = 0.5;
}

/// Random pushes: a velocity kick of the base every `interval` seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PushConfig {
    pub enabled: bool,
    /// Seconds between pushes.
    pub interval: f64,
    /// Largest horizontal velocity change [m/s].
    pub max_speed: f64,
}

impl Default for PushConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            interval: 8.0,
            max_speed: 0.5,
        }
    }
}

/// The paper's table "Domain Randomization Settings".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RandomizationConfig {
    /// Coefficient of restitution of the ground [-].
    pub restitution: Uniform,
    /// Friction coefficient of soles and ground [-].
    pub friction: Uniform,
    /// Base CoM offset per axis [m].
    pub com_offset: Uniform,
    /// Mass added to the base [kg].
    pub payload: Uniform,
    /// Scale of every link's mass [x default].
    pub link_mass: Uniform,
    /// Scale of Kp [x default], per joint.
    pub kp: Uniform,
    /// Scale of Kd [x default], per joint.
    pub kd: Uniform,
    /// Torque offset [N m], per joint.
    pub actuation_offset: Uniform,
    /// Scale of the motor torque [x], per joint.
    pub motor_strength: Uniform,
    /// Action delay [ms], rounded to physics substeps.
    pub action_delay_ms: Uniform,
    /// Scale of the initial joint angles [x default], per joint.
    pub init_joint_scale: Uniform,
    /// Offset of the initial joint angles [rad], per joint.
    pub init_joint_offset: Uniform,
    /// Random pushes (off by default).
    pub push: PushConfig,
    /// Narrow ranges first, the table's once the policy copes (off by default; the cpu
    /// presets turn it on).
    pub curriculum: RandomizationCurriculum,
}

impl RandomizationConfig {
    /// Switches every term of the table on or off (pushes keep their own switch).
    pub fn set_all(&mut self, enabled: bool) {
        for (_, u) in self.terms_mut() {
            u.enabled = enabled;
        }
    }
}

impl Default for RandomizationConfig {
    fn default() -> Self {
        Self {
            restitution: Uniform::on(0.0, 1.0),
            friction: Uniform::on(0.1, 1.0),
            com_offset: Uniform::on(-0.03, 0.03),
            payload: Uniform::on(-2.0, 5.0),
            link_mass: Uniform::on(0.8, 1.2),
            kp: Uniform::on(0.8, 1.25),
            kd: Uniform::on(0.8, 1.25),
            actuation_offset: Uniform::on(-0.05, 0.05),
            motor_strength: Uniform::on(0.8, 1.2),
            action_delay_ms: Uniform::on(0.0, 100.0),
            init_joint_scale: Uniform::on(0.85, 1.15),
            init_joint_offset: Uniform::on(-0.1, 0.1),
            push: PushConfig::default(),
            curriculum: RandomizationCurriculum::default(),
        }
    }
}

/// What one episode got.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRandomization {
    pub physics: PhysicsParams,
    /// Whether `physics` differs from the shared model (then the env needs its own copy).
    pub needs_model_copy: bool,
    pub kp_scale: [f64; NUM_JOINTS],
    pub kd_scale: [f64; NUM_JOINTS],
    pub strength: [f64; NUM_JOINTS],
    pub offset: [f64; NUM_JOINTS],
    pub delay_substeps: usize,
    pub init_scale: [f64; NUM_JOINTS],
    pub init_offset: [f64; NUM_JOINTS],
}

impl RandomizationConfig {
    /// Every term off (the nominal robot).
    pub fn off() -> Self {
        let mut c = Self::default();
        c.set_all(false);
        c
    }

    /// The terms by name, to change.
    pub fn terms_mut(&mut self) -> [(&'static str, &mut Uniform); 12] {
        [
            ("restitution", &mut self.restitution),
            ("friction", &mut self.friction),
            ("com_offset", &mut self.com_offset),
            ("payload", &mut self.payload),
            ("link_mass", &mut self.link_mass),
            ("kp", &mut self.kp),
            ("kd", &mut self.kd),
            ("actuation_offset", &mut self.actuation_offset),
            ("motor_strength", &mut self.motor_strength),
            ("action_delay_ms", &mut self.action_delay_ms),
            ("init_joint_scale", &mut self.init_joint_scale),
            ("init_joint_offset", &mut self.init_joint_offset),
        ]
    }

    /// The terms by name, for printing and validation.
    pub fn terms(&self) -> [(&'static str, Uniform); 12] {
        let mut c = self.clone();
        c.terms_mut().map(|(n, u)| (n, *u))
    }

    /// Checks ranges: ordered, finite, and physical where it matters.
    pub fn validate(&self, max_delay_ms: f64) -> Result<(), EnvError> {
        for (name, u) in self.terms() {
            let [lo, hi] = u.range;
            let field = format!("randomization.{name}.range");
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(EnvError::config(
                    &field,
                    format!("{:?}", u.range),
                    "must be [low, high] with low <= high",
                ));
            }
            let positive = matches!(
                name,
                "friction" | "link_mass" | "kp" | "kd" | "motor_strength" | "init_joint_scale"
            );
            if positive && lo <= 0.0 {
                return Err(EnvError::config(
                    &field,
                    format!("{:?}", u.range),
                    "must be > 0",
                ));
            }
            if name == "restitution" && !(lo >= 0.0 && hi <= 1.0) {
                return Err(EnvError::config(
                    &field,
                    format!("{:?}", u.range),
                    "must lie in [0, 1]",
                ));
            }
            if name == "action_delay_ms" && !(lo >= 0.0 && hi <= max_delay_ms) {
                return Err(EnvError::config(
                    &field,
                    format!("{:?}", u.range),
                    &format!("must lie in [0, {max_delay_ms}] ms"),
                ));
            }
        }
        self.curriculum.validate("randomization.curriculum")?;
        if self.push.enabled && !(self.push.interval > 0.0 && self.push.max_speed >= 0.0) {
            return Err(EnvError::config(
                "randomization.push",
                format!("{:?}", self.push),
                "interval must be > 0",
            ));
        }
        Ok(())
    }

    /// Draws one episode's parameters. `friction` is the model's nominal sole friction, `dt` the
    /// physics step [s], `level` the curriculum's share of each range (1 = the full ranges).
    pub fn sample(
        &self,
        rng: &mut impl Rng,
        layout: &Layout,
        friction: f64,
        dt: f64,
        level: f64,
    ) -> EpisodeRandomization {
        let mut physics = PhysicsParams::nominal(layout, friction);
        physics.friction = self.friction.sample(rng, friction, level);
        physics.restitution = self.restitution.sample(rng, 0.0, level);
        physics.com_offset = std::array::from_fn(|_| self.com_offset.sample(rng, 0.0, level));
        physics.payload = self.payload.sample(rng, 0.0, level);
        for s in physics.link_mass_scale.iter_mut().skip(1) {
            *s = self.link_mass.sample(rng, 1.0, level);
        }
        // Restitution acts in the sim's contacts, not the model (`RobotSim::set_restitution`).
        let needs_model_copy = [self.friction, self.com_offset, self.payload, self.link_mass]
            .iter()
            .any(|u| u.enabled)
            && level > 0.0;
        let per_joint = |u: &Uniform, nominal: f64, rng: &mut dyn rand::RngCore| {
            let mut r = rng;
            std::array::from_fn(|_| u.sample(&mut r, nominal, level))
        };
        EpisodeRandomization {
            physics,
            needs_model_copy,
            kp_scale: per_joint(&self.kp, 1.0, rng),
            kd_scale: per_joint(&self.kd, 1.0, rng),
            strength: per_joint(&self.motor_strength, 1.0, rng),
            offset: per_joint(&self.actuation_offset, 0.0, rng),
            delay_substeps: (self.action_delay_ms.sample(rng, 0.0, level) * 1e-3 / dt).round()
                as usize,
            init_scale: per_joint(&self.init_joint_scale, 1.0, rng),
            init_offset: per_joint(&self.init_joint_offset, 0.0, rng),
        }
    }
}
