//! The policy runtime: robot state + command -> joint position targets, with the training
//! env's own observation and action code.
//!
//! ```text
//! RawState { base_quat (w, x, y, z), base_ang_vel [rad/s, base frame], q [20], qd [20] }
//!   gravity = ahc_sim::math::quat_rotate_inverse(base_quat, (0, 0, -1))   as the simulator
//!   obs [69] = ahc_env::obs::write_proprio(state, command, last action, default_q, scales,
//!              noise off)                                                 as the env
//!   history  = ahc_env::history::History (reset with the first obs, then pushed), [10, 69]
//!   row [759] = history (oldest first, newest = obs) ++ obs                as the env's rows
//!   action [20] = PolicySpec::forward_into(row)                           the reference pass
//!   targets [20] = ahc_sim::pd::decode_action: default_q + alpha * action  [rad], alpha =
//!                  ahc_sim::pd::PostureScale (action_scale, or with sim.upright_action_scale
//!                  the scale of the posture, from gravity and q)            as the simulator
//! ```
//!
//! Joint vectors are in paper order. The runtime is deterministic and allocates nothing per
//! step: every buffer is sized at construction. Targets are not clipped here (the simulator
//! does not clip them either; the G1 bridge clamps them to the joint limits and torque band).

use ahc_onnx::{PolicySpec, Scratch};
use ahc_robot::history::History;
use ahc_robot::math::quat_rotate_inverse;
use ahc_robot::pd::{PostureScale, decode_action};
use ahc_robot::proprio::{ObsNoise, ObsScales, PROPRIO_DIM, write_proprio};
use ahc_robot::{NUM_JOINTS, RobotState};

use crate::bundle::Bundle;
use crate::error::{DeployError, Result};

/// Unit noise samples of zero: deployment adds no observation noise.
const NO_NOISE: [f64; PROPRIO_DIM] = [0.0; PROPRIO_DIM];
/// Largest accepted deviation of the base quaternion's norm from 1 (it is used as given, like
/// the simulator's `qpos[3..7]`, so a far-off norm would scale the gravity direction).
const QUAT_NORM_TOLERANCE: f64 = 1e-3;

/// The robot state the observation needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawState {
    /// Base (pelvis) orientation in the world, (w, x, y, z), unit norm.
    pub base_quat: [f64; 4],
    /// Base angular velocity in the base frame [rad/s] (the pelvis IMU's gyroscope).
    pub base_ang_vel: [f64; 3],
    /// Joint positions [rad], paper order.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities [rad/s], paper order.
    pub qd: [f64; NUM_JOINTS],
}

impl RawState {
    /// The part of a simulator read-out the observation uses.
    pub fn from_robot_state(s: &RobotState) -> Self {
        Self {
            base_quat: s.base_quat,
            base_ang_vel: s.base_ang_vel,
            q: s.q,
            qd: s.qd,
        }
    }

    /// Every value finite and the quaternion of unit norm; the error names the field.
    pub fn check(&self) -> Result<()> {
        let fields: [(&str, &[f64]); 4] = [
            ("base_quat", &self.base_quat),
            ("base_ang_vel", &self.base_ang_vel),
            ("q", &self.q),
            ("qd", &self.qd),
        ];
        for (name, values) in fields {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(DeployError::input(
                    format!("{name}[{i}]"),
                    values[i],
                    "must be finite",
                ));
            }
        }
        let norm = self.base_quat.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > QUAT_NORM_TOLERANCE {
            return Err(DeployError::input(
                "base_quat (norm)",
                norm,
                "must be 1 within 1e-3 (w, x, y, z unit quaternion)",
            ));
        }
        Ok(())
    }
}

/// Writes the policy's input row: `history [h * 69]` (oldest first) then `obs [69]`.
pub fn write_input_row(history: &[f32], obs: &[f32], row: &mut [f32]) {
    ahc_robot::rows::write_rows_into(&[history, obs], 1, row);
}

/// Runs a bundle's policy on raw robot states, step by step.
#[derive(Clone, Debug)]
pub struct PolicyRuntime {
    spec: PolicySpec,
    default_q: [f64; NUM_JOINTS],
    /// The action scale of each posture (training's `sim.action_scale` and
    /// `sim.upright_action_scale`).
    scale: PostureScale,
    scales: ObsScales,
    noise: ObsNoise,
    /// What `write_proprio` reads (base angular velocity, gravity, q, qd).
    state: RobotState,
    history: History,
    history_dim: usize,
    fresh: bool,
    obs: [f32; PROPRIO_DIM],
    row: Vec<f32>,
    action: [f32; NUM_JOINTS],
    last_action: [f64; NUM_JOINTS],
    targets: [f64; NUM_JOINTS],
    scratch: Scratch,
    steps: u64,
}

impl PolicyRuntime {
    /// A runtime at the start of an episode (empty history, zero last action).
    pub fn new(bundle: &Bundle) -> Self {
        let sc = &bundle.sidecar;
        let mut noise = sc.obs_noise.clone();
        noise.enabled = false;
        Self {
            scratch: Scratch::new(&bundle.spec),
            spec: bundle.spec.clone(),
            default_q: sc.default_q(),
            scale: PostureScale {
                alpha: sc.action_scale,
                ..sc.sim.posture_scale()
            },
            scales: sc.obs_scales.clone(),
            noise,
            state: RobotState::new(0),
            history: History::new(sc.history_len, PROPRIO_DIM),
            history_dim: sc.history_len * PROPRIO_DIM,
            fresh: true,
            obs: [0.0; PROPRIO_DIM],
            row: vec![0.0; sc.input_dim],
            action: [0.0; NUM_JOINTS],
            last_action: [0.0; NUM_JOINTS],
            targets: sc.default_q(),
            steps: 0,
        }
    }

    /// Starts a new episode: the next step refills the history with its observation and the
    /// last action is zero (as the env's reset).
    pub fn reset(&mut self) {
        self.fresh = true;
        self.last_action = [0.0; NUM_JOINTS];
        self.action = [0.0; NUM_JOINTS];
        self.targets = self.default_q;
        self.steps = 0;
    }

    /// The proprioception `[69]` of `raw` and `command` with the current last action, as the
    /// env writes it; history and last action are not touched.
    ///
    /// `command` is (vx, vy [m/s] in the heading frame, wz [rad/s]).
    pub fn observe(&mut self, raw: &RawState, command: [f64; 3]) -> Result<&[f32; PROPRIO_DIM]> {
        raw.check()?;
        if let Some(i) = command.iter().position(|c| !c.is_finite()) {
            return Err(DeployError::input(
                format!("command[{i}]"),
                command[i],
                "must be finite",
            ));
        }
        self.state.base_quat = raw.base_quat;
        self.state.base_ang_vel = raw.base_ang_vel;
        self.state.gravity = quat_rotate_inverse(&raw.base_quat, &[0.0, 0.0, -1.0]);
        self.state.q = raw.q;
        self.state.qd = raw.qd;
        write_proprio(
            &self.state,
            &command,
            &self.last_action,
            &self.default_q,
            &self.scales,
            &self.noise,
            &NO_NOISE,
            &mut self.obs,
        );
        Ok(&self.obs)
    }

    /// One policy step: observation, history, forward pass, targets [rad] (paper order).
    pub fn step(&mut self, raw: &RawState, command: [f64; 3]) -> Result<&[f64; NUM_JOINTS]> {
        self.observe(raw, command)?;
        if self.fresh {
            self.history.reset(&self.obs);
            self.fresh = false;
        } else {
            self.history.push(&self.obs);
        }
        self.history.write(&mut self.row[..self.history_dim]);
        self.row[self.history_dim..].copy_from_slice(&self.obs);
        self.spec
            .forward_into(&self.row, &mut self.scratch, &mut self.action)?;
        if let Some(i) = self.action.iter().position(|a| !a.is_finite()) {
            return Err(DeployError::input(
                format!("action[{i}] (policy output)"),
                self.action[i],
                "must be finite",
            ));
        }
        for (last, &a) in self.last_action.iter_mut().zip(&self.action) {
            *last = f64::from(a);
        }
        let alpha = self
            .scale
            .at(&self.state.q, &self.default_q, &self.state.gravity);
        decode_action(&self.default_q, alpha, &self.action, &mut self.targets);
        self.steps += 1;
        Ok(&self.targets)
    }

    /// The policy's input row `[input_dim]` of the last step.
    pub fn input_row(&self) -> &[f32] {
        &self.row
    }

    /// The action mean `[20]` of the last step (policy units).
    pub fn action(&self) -> &[f32; NUM_JOINTS] {
        &self.action
    }

    /// The joint targets `[20]` [rad] of the last step (`default_q` before the first).
    pub fn targets(&self) -> &[f64; NUM_JOINTS] {
        &self.targets
    }

    /// Steps since the last reset.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The network.
    pub fn spec(&self) -> &PolicySpec {
        &self.spec
    }
}
