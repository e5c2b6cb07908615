//! A user-defined task outside the G1 code: a point mass on a table (two slide joints in MuJoCo)
//! pushed by a 2-D force toward a random target. It implements `ahc_rl::env::VecEnvironment`,
//! which is all a trainer needs. Used by `examples/point_mass/main.rs` and by the PPO learning test.
//!
//! Observation `[4]`: target - position [m] (x, y), velocity [m/s] (x, y).
//! Action `[2]`: force [N] = 10 * clamp(a, -1, 1) against a damping of 10 N s/m, so the action
//! is close to a velocity command [m/s] (a first-order system: the optimal policy is linear). Reward (one group): `-|target - position|`
//! per step [m], times dt. Episodes: 2 s (100 steps at 50 Hz), time-out only.

use ahc_rl::env::VecEnvironment;
use ahc_sim::mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

const XML: &str = r#"
<mujoco model="point_mass">
  <option timestep="0.01"/>
  <worldbody>
    <body name="mass">
      <joint name="x" type="slide" axis="1 0 0" damping="10"/>
      <joint name="y" type="slide" axis="0 1 0" damping="10"/>
      <geom type="sphere" size="0.05" mass="1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="x" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="y" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>"#;

/// Physics steps per policy step (0.01 s x 2 = 50 Hz).
const DECIMATION: usize = 2;
/// Policy steps per episode.
const EPISODE: usize = 100;

pub struct PointMass {
    data: Vec<MjData<Arc<MjModel>>>,
    targets: Vec<[f64; 2]>,
    steps: Vec<usize>,
    rng: Pcg64Mcg,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
}

impl PointMass {
    pub fn new(n: usize, seed: u64) -> Self {
        let model = Arc::new(MjModel::from_xml_string(XML).expect("the point-mass XML compiles"));
        let mut env = Self {
            data: (0..n).map(|_| MjData::new(model.clone())).collect(),
            targets: vec![[0.0; 2]; n],
            steps: vec![0; n],
            rng: Pcg64Mcg::seed_from_u64(seed),
            obs: vec![0.0; n * 4],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
        };
        env.reset();
        env
    }

    fn reset_one(&mut self, i: usize) {
        let d = &mut self.data[i];
        d.reset();
        d.qpos_mut()[0] = self.rng.random_range(-0.5..0.5);
        d.qpos_mut()[1] = self.rng.random_range(-0.5..0.5);
        d.forward();
        self.targets[i] = [
            self.rng.random_range(-0.5..0.5),
            self.rng.random_range(-0.5..0.5),
        ];
        self.steps[i] = 0;
    }

    fn write_obs(&mut self, i: usize) {
        let (q, v) = (self.data[i].qpos(), self.data[i].qvel());
        let t = self.targets[i];
        self.obs[i * 4..(i + 1) * 4].copy_from_slice(&[
            (t[0] - q[0]) as f32,
            (t[1] - q[1]) as f32,
            v[0] as f32,
            v[1] as f32,
        ]);
    }

    /// Mean distance to the target over the envs [m].
    pub fn mean_distance(&self) -> f64 {
        let n = self.data.len();
        (0..n)
            .map(|i| f64::from(self.obs[i * 4].hypot(self.obs[i * 4 + 1])))
            .sum::<f64>()
            / n as f64
    }
}

impl VecEnvironment for PointMass {
    fn num_envs(&self) -> usize {
        self.data.len()
    }
    fn actor_obs_dim(&self) -> usize {
        4
    }
    fn critic_obs_dim(&self) -> usize {
        4
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn group_names(&self) -> Vec<String> {
        vec!["reach".into()]
    }
    fn reset(&mut self) {
        for i in 0..self.data.len() {
            self.reset_one(i);
            self.write_obs(i);
        }
    }
    fn step(&mut self, actions: &[f32]) -> Result<(), String> {
        let n = self.data.len();
        if actions.len() != n * 2 {
            return Err(format!("{} actions for {n} envs x 2", actions.len()));
        }
        for i in 0..n {
            let d = &mut self.data[i];
            d.ctrl_mut()[0] = f64::from(actions[2 * i]).clamp(-1.0, 1.0);
            d.ctrl_mut()[1] = f64::from(actions[2 * i + 1]).clamp(-1.0, 1.0);
            for _ in 0..DECIMATION {
                d.step();
            }
            self.steps[i] += 1;
            let (q, t) = (d.qpos(), self.targets[i]);
            let dist = (t[0] - q[0]).hypot(t[1] - q[1]);
            self.rewards[i] = (-dist * 0.02) as f32;
            self.terminated[i] = false;
            self.truncated[i] = self.steps[i] >= EPISODE;
            if self.truncated[i] {
                self.reset_one(i);
            }
            self.write_obs(i);
        }
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        &self.obs
    }
    fn critic_obs(&self) -> &[f32] {
        &self.obs
    }
    fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    fn truncated(&self) -> &[bool] {
        &self.truncated
    }
}
