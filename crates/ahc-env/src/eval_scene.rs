//! The evaluation scene (the paper's Table 1): the four-patch strip of
//! [`ahc_terrain::build_eval`], every env starting at one patch's start point
//! ([`ahc_terrain::Patch::start`]) facing +x.
//!
//! - Locomotion (`task = walk`): the command is a forward speed `vx ~ U(speed)` [m/s] drawn once
//!   per episode, with no lateral or yaw command and no resampling. The walk task's fall
//!   terminations apply only when `fall_terminates` (single-behavior policies); a multi-behavior
//!   policy may fall, get up and go on.
//! - Recovery (`task = recover`): the recover task's fallen start (supine or prone, limp for
//!   `recover.unactuated`) at the patch's recovery start point, facing +x.
//!
//! In this scene an env runs one episode: when it ends (or [`crate::VecEnv::halt`] ends it) the
//! env is frozen, not reset. Everything else (observations, history, privileged observation,
//! randomization, rewards) is the training code path.

use ahc_terrain::{EvalTask, EvalTerrainConfig, TerrainKind};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::config::TaskKind;
use crate::error::EnvError;

/// Which evaluation patch and protocol the envs of an eval-scene `VecEnv` run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EvalSceneConfig {
    /// The patch every env starts on (flat = the paper's plane).
    pub patch: TerrainKind,
    /// Locomotion or recovery: picks the strip's hurdle count and the start points; must match
    /// the env's task (locomotion = walk, recovery = recover).
    pub task: EvalTask,
    /// The evaluation strip (paper's patches by default).
    pub terrain: EvalTerrainConfig,
    /// Range of the per-episode forward speed command [m/s] (paper: U(0.4, 1.0)).
    pub speed: [f64; 2],
    /// Whether the walk task's fall terminations end an episode (false for multi-behavior
    /// policies, which may get up again).
    pub fall_terminates: bool,
}

impl Default for EvalSceneConfig {
    fn default() -> Self {
        Self {
            patch: TerrainKind::Flat,
            task: EvalTask::Locomotion,
            terrain: EvalTerrainConfig::default(),
            speed: [0.4, 1.0],
            fall_terminates: true,
        }
    }
}

impl EvalSceneConfig {
    /// The env task this protocol runs.
    pub fn env_task(&self) -> TaskKind {
        match self.task {
            EvalTask::Locomotion => TaskKind::Walk,
            EvalTask::Recovery => TaskKind::Recover,
        }
    }

    /// Checks the fields against the env's `task`; errors name the field (`eval.*`).
    pub fn validate(&self, task: TaskKind) -> Result<(), EnvError> {
        if task != self.env_task() {
            return Err(EnvError::config(
                "eval.task",
                format!("{:?}", self.task).to_lowercase(),
                &format!(
                    "does not match task = {:?} (locomotion needs walk, recovery needs recover)",
                    task
                ),
            ));
        }
        let [lo, hi] = self.speed;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(EnvError::config(
                "eval.speed",
                format!("{:?}", self.speed),
                "must be [low, high] with low <= high, finite",
            ));
        }
        self.terrain.validate()?;
        Ok(())
    }

    /// One episode's command `[vx, 0, 0]` (vx [m/s] uniform in `speed`).
    pub fn sample_command(&self, rng: &mut impl Rng) -> [f64; 3] {
        let [lo, hi] = self.speed;
        [lo + (hi - lo) * rng.random::<f64>(), 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::randomization::RandomizationConfig;
    use crate::{EnvConfig, SceneKind, VecEnv};

    fn eval_env(patch: TerrainKind, task: EvalTask, envs: usize) -> VecEnv {
        let mut cfg = EnvConfig::eval(EvalSceneConfig {
            patch,
            task,
            ..EvalSceneConfig::default()
        });
        cfg.randomization = RandomizationConfig::off();
        VecEnv::new(cfg, envs, 1, 5).unwrap()
    }

    #[test]
    fn envs_start_at_the_patch_start_facing_x_with_a_fixed_command() {
        let mut env = eval_env(TerrainKind::Slope, EvalTask::Locomotion, 3);
        let patch = env.eval_patch().expect("eval patch").clone();
        assert_eq!(patch.kind, TerrainKind::Slope);
        let start = patch.start().map(f64::from);
        let commands: Vec<[f64; 3]> = env.slots().iter().map(|s| s.command).collect();
        for (s, h) in env.slots().iter().zip(env.base_heights()) {
            let st = s.sim.state();
            assert!((st.base_pos[0] - start[0]).abs() < 1e-6);
            assert!((st.base_pos[1] - start[1]).abs() < 1e-6);
            // Facing +x: no yaw (the walk start is upright, so the quaternion is the identity).
            assert!((st.base_quat[0] - 1.0).abs() < 1e-9, "{:?}", st.base_quat);
            // Base height above the slope's ground, not world z.
            assert!((f64::from(h) - 0.76).abs() < 1e-3, "{h}");
            assert!((0.4..=1.0).contains(&s.command[0]) && s.command[1..] == [0.0, 0.0]);
        }
        // Halt env 0; the others fall under zero actions and are halted, not reset.
        env.halt(0).unwrap();
        let frozen = env.slots()[0].sim.state().base_pos;
        let zeros = vec![0.0f32; 3 * 20];
        for _ in 0..250 {
            env.step(&zeros).unwrap();
        }
        assert_eq!(env.slots()[0].sim.state().base_pos, frozen);
        assert!((0..3).all(|i| env.is_halted(i)));
        for s in &env.slots()[1..] {
            // Stepped until its fall only, and left where it fell (a reset would put it back).
            assert!(s.steps < 250, "{}", s.steps);
            let p = s.sim.state().base_pos;
            let moved = (p[0] - start[0]).hypot(p[1] - start[1]) + (p[2] - start[2] - 0.76).abs();
            assert!(moved > 0.05, "fell, not reset: {p:?}");
        }
        let st = env.drain_episodes();
        assert_eq!(
            (st.count, st.failures),
            (2, 2),
            "one episode per env: {st:?}"
        );
        let now: Vec<[f64; 3]> = env.slots().iter().map(|s| s.command).collect();
        assert_eq!(now, commands, "the command is kept for the episode");
    }

    #[test]
    fn multi_behavior_scene_keeps_fallen_robots_running() {
        let mut cfg = EnvConfig::eval(EvalSceneConfig {
            fall_terminates: false,
            ..EvalSceneConfig::default()
        });
        cfg.randomization = RandomizationConfig::off();
        let mut env = VecEnv::new(cfg, 1, 1, 5).unwrap();
        let zeros = vec![0.0f32; 20];
        let mut lowest = f32::INFINITY;
        for _ in 0..150 {
            env.step(&zeros).unwrap();
            lowest = lowest.min(env.base_heights()[0]);
        }
        assert!(lowest < 0.4, "the robot fell: {lowest}");
        assert!(!env.is_halted(0) && !env.terminated[0]);
    }

    #[test]
    fn recovery_scene_starts_fallen_at_the_recovery_point() {
        let env = eval_env(TerrainKind::Hurdle, EvalTask::Recovery, 2);
        let patch = env.eval_patch().unwrap();
        let [cx, cy] = patch.centre();
        for s in env.slots() {
            let st = s.sim.state();
            assert!((st.base_pos[0] - f64::from(cx)).abs() < 1e-5);
            assert!((st.base_pos[1] - f64::from(cy)).abs() < 1e-5);
            // Lying (supine or prone), yaw 0: gravity along the base's x axis.
            assert!((st.gravity[0].abs() - 1.0).abs() < 1e-9, "{:?}", st.gravity);
        }
        let bars = patch.info.obstacles.len();
        assert_eq!(bars, 8, "the recovery hurdle patch has 8 bars");
    }

    #[test]
    fn scene_config_errors_and_plane_heights() {
        let mut cfg = EnvConfig::walk();
        cfg.scene = SceneKind::Eval;
        let e = VecEnv::new(cfg, 1, 1, 0).err().unwrap().to_string();
        assert!(e.contains("eval"), "{e}");
        let mut cfg = EnvConfig::eval(EvalSceneConfig::default());
        cfg.task = TaskKind::Recover;
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains("eval.task"), "{e}");
        let mut env = VecEnv::new(EnvConfig::walk(), 2, 1, 0).unwrap();
        assert!(env.halt(0).is_err(), "halt is for the eval scene");
        let h = env.base_heights();
        for (s, h) in env.slots().iter().zip(h) {
            assert_eq!(h, s.sim.state().base_pos[2] as f32, "plane: base z");
        }
    }

    #[test]
    fn commands_are_forward_only_and_in_range() {
        let cfg = EvalSceneConfig::default();
        let mut rng = ahc_sim::rng::stream(3, 0, "eval-command");
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..1000 {
            let c = cfg.sample_command(&mut rng);
            assert!((0.4..=1.0).contains(&c[0]), "{c:?}");
            assert_eq!([c[1], c[2]], [0.0, 0.0]);
            lo = lo.min(c[0]);
            hi = hi.max(c[0]);
        }
        // 1000 uniform draws cover the range to within a few thousandths.
        assert!(lo < 0.41 && hi > 0.99, "{lo} {hi}");
    }

    #[test]
    fn validation_names_the_field() {
        let cfg = EvalSceneConfig::default();
        let e = cfg.validate(TaskKind::Recover).unwrap_err().to_string();
        assert!(e.contains("eval.task"), "{e}");
        let bad = EvalSceneConfig {
            speed: [1.0, 0.4],
            ..EvalSceneConfig::default()
        };
        let e = bad.validate(TaskKind::Walk).unwrap_err().to_string();
        assert!(e.contains("eval.speed"), "{e}");
        assert!(cfg.validate(TaskKind::Walk).is_ok());
    }
}
