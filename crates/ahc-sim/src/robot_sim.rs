//! One simulated G1: its own `MjData` over a shared (or its own) model, the PD loop at the physics
//! rate, the state read-out and divergence handling.
//!
//! PD with implicit damping: the model's joints carry a passive damper `D` (= the nominal Kd,
//! integrated implicitly by MuJoCo's `implicitfast`), and each substep sends
//! `ctrl = clamp(Kp (q_t - q) - Kd qd) + D qd`. At the current velocity the net joint torque is
//! exactly the clamped PD torque (the value reported in `tau`), while the integrator sees the
//! damping's derivative and stays stable at dt 0.005 for the light arm joints. Kd may be
//! randomized per env without a model copy: `D` only needs to be near Kd.
//!
//! Each physics substep runs `ctrl = PD(q, qd)`, `mj_step2`, `mj_step1`: the split keeps positions,
//! contacts and velocities-dependent quantities (`xpos`, `cvel`) consistent with the integrated
//! state at every read-out, at the cost of one `mj_step` per substep (MuJoCo's documented
//! pattern for controllers that need up-to-date kinematics).

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::config::{ActionMode, SimConfig};
use crate::divergence::{DivergenceReason, WarningCounts, check_state};
use crate::layout::Layout;
use crate::math::{quat_normalize, quat_rotate_inverse};
use crate::model::G1Model;
use crate::pd::{PdController, decode_action};
use crate::robot::{self, NUM_JOINTS};
use crate::state::{ResetState, RobotState};

/// Policy steps of target history kept for the action delay: delays up to
/// `(TARGET_HISTORY - 1) * decimation` substeps (100 ms at both of the paper's rates).
pub const TARGET_HISTORY: usize = 8;

/// Everything of a [`RobotSim`] that changes while it runs, for a resumed run to continue
/// bit for bit: MuJoCo's integration state (`mjSTATE_INTEGRATION`: time, positions,
/// velocities, controls, applied forces, the solver's warm start) and the PD loop's own state.
/// The model is not part of it: a randomized env re-derives its copy from the episode's
/// parameters before [`RobotSim::restore`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimSnapshot {
    pub mujoco: Vec<f64>,
    pub pd: PdController,
    pub reset_state: ResetState,
    pub targets: [[f64; NUM_JOINTS]; TARGET_HISTORY],
    pub history_head: usize,
    pub delay_substeps: usize,
    pub actuated: bool,
    pub state: RobotState,
    /// Absent in states written before the action scale could change per env.
    #[serde(default)]
    pub action_scale: Option<f64>,
}

/// One robot in its own `MjData`.
pub struct RobotSim {
    data: MjData<Arc<MjModel>>,
    layout: Arc<Layout>,
    /// PD law of this env (gains may be randomized per episode).
    pub pd: PdController,
    default_q: [f64; NUM_JOINTS],
    /// Passive joint damping in the model [N m s/rad], paper order (0 without implicit damping).
    model_damping: [f64; NUM_JOINTS],
    /// The action scale of each posture (`SimConfig::posture_scale`).
    scale: crate::pd::PostureScale,
    action_mode: ActionMode,
    decimation: usize,
    limits: crate::config::DivergenceLimits,
    reset_state: ResetState,
    /// The last [`TARGET_HISTORY`] policy targets, newest at `history_head`.
    targets: [[f64; NUM_JOINTS]; TARGET_HISTORY],
    history_head: usize,
    /// Actuation delay in physics substeps (action delay randomization; 0 = none).
    delay_substeps: usize,
    /// False: the motors apply no torque (HoST's unactuated start; the robot falls limp).
    actuated: bool,
    /// Damping ratio of the ground contacts faster than `bounce_threshold` (1: no
    /// restitution): [`Self::set_restitution`].
    bounce_zeta: f64,
    /// `SimConfig::bounce_threshold` [m/s].
    bounce_threshold: f64,
    state: RobotState,
    warnings: WarningCounts,
    /// Why the last step diverged (the env has been reset since), if it did.
    pub last_divergence: Option<DivergenceReason>,
}

impl RobotSim {
    /// A robot standing in the default pose at `origin` (world frame [m]).
    pub fn new(g1: &G1Model, cfg: &SimConfig, origin: [f64; 3]) -> Self {
        let (kp, kd) = cfg.gains.per_joint();
        let default_q = cfg.default_q();
        let model_damping = std::array::from_fn(|i| g1.model.dof_damping()[g1.layout.dof_adr[i]]);
        let mut sim = Self {
            model_damping,
            data: MjData::new(g1.model.clone()),
            layout: g1.layout.clone(),
            pd: {
                let pd = PdController::new(kp, kd, robot::effort_limits());
                if cfg.torque_speed_limit {
                    pd.with_velocity_limits(robot::velocity_limits())
                } else {
                    pd
                }
            },
            default_q,
            scale: cfg.posture_scale(),
            action_mode: cfg.action_mode,
            decimation: cfg.decimation,
            limits: cfg.divergence.clone(),
            reset_state: ResetState::standing(origin, cfg.standing_height, default_q),
            targets: [default_q; TARGET_HISTORY],
            history_head: 0,
            delay_substeps: 0,
            actuated: true,
            bounce_zeta: 1.0,
            bounce_threshold: cfg.bounce_threshold,
            state: RobotState::new(g1.layout.nbody),
            warnings: WarningCounts::default(),
            last_divergence: None,
        };
        let reset = sim.reset_state.clone();
        sim.reset(&reset);
        sim
    }

    /// The state read out after the last step or reset.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// Default joint angles [rad], paper order.
    pub fn default_q(&self) -> &[f64; NUM_JOINTS] {
        &self.default_q
    }

    /// The state this env returns to after a divergence.
    pub fn set_reset_state(&mut self, state: ResetState) {
        self.reset_state = state;
    }

    pub fn reset_state(&self) -> &ResetState {
        &self.reset_state
    }

    /// MuJoCo's data, for what the API does not cover (applied forces in tests, rendering).
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    pub fn data_mut(&mut self) -> &mut MjData<Arc<MjModel>> {
        &mut self.data
    }

    /// Swaps in another model (a randomized copy of the shared one); the state is kept.
    pub fn set_model(&mut self, model: Arc<MjModel>) {
        self.data.swap_model(model);
    }

    /// The model this env steps (shared, or its own randomized copy).
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// The state to save ([`SimSnapshot`]).
    pub fn snapshot(&self) -> SimSnapshot {
        SimSnapshot {
            mujoco: self
                .data
                .state(MjtState::mjSTATE_INTEGRATION as u32)
                .into_vec(),
            pd: self.pd.clone(),
            reset_state: self.reset_state.clone(),
            targets: self.targets,
            history_head: self.history_head,
            delay_substeps: self.delay_substeps,
            actuated: self.actuated,
            state: self.state.clone(),
            action_scale: Some(self.scale.alpha),
        }
    }

    /// Puts back a saved state (on the same model: swap a randomized copy in first). The
    /// next step continues exactly as the saved sim's next step would have.
    pub fn restore(&mut self, s: &SimSnapshot) -> Result<(), crate::SimError> {
        let spec = MjtState::mjSTATE_INTEGRATION as u32;
        let n = self.data.model().state_size(spec);
        if s.mujoco.len() != n || s.history_head >= TARGET_HISTORY {
            return Err(crate::SimError::Argument(format!(
                "a saved sim state of {} values (head {}) for a model whose state has {n}: \
                 saved with another model",
                s.mujoco.len(),
                s.history_head
            )));
        }
        self.data
            .set_state(&s.mujoco, spec)
            .map_err(|e| crate::SimError::Argument(format!("saved sim state: {e}")))?;
        // What the split step keeps between substeps: positions, contacts and velocities
        // derived from the integrated state (`mj_step1`, as after every substep).
        self.data.step1();
        self.warnings = WarningCounts::read(&self.data);
        self.pd = s.pd.clone();
        self.reset_state = s.reset_state.clone();
        self.targets = s.targets;
        self.history_head = s.history_head;
        self.set_delay_substeps(s.delay_substeps)?;
        self.actuated = s.actuated;
        if let Some(alpha) = s.action_scale {
            self.set_action_scale(alpha)?;
        }
        self.state = s.state.clone();
        self.last_divergence = None;
        Ok(())
    }

    /// Puts the robot in `reset` with zero applied forces and recomputes everything derived.
    pub fn reset(&mut self, reset: &ResetState) {
        self.data.reset();
        let l = &self.layout;
        {
            let qpos = self.data.qpos_mut();
            if l.free_base {
                qpos[0..3].copy_from_slice(&reset.base_pos);
                qpos[3..7].copy_from_slice(&quat_normalize(reset.base_quat));
            }
            for i in 0..NUM_JOINTS {
                qpos[l.qpos_adr[i]] = reset.q[i];
            }
        }
        {
            let qvel = self.data.qvel_mut();
            if l.free_base {
                qvel[0..6].copy_from_slice(&reset.base_vel);
            }
            for i in 0..NUM_JOINTS {
                qvel[l.dof_adr[i]] = reset.qd[i];
            }
        }
        self.data.forward();
        self.warnings = WarningCounts::read(&self.data);
        self.state.q_target = reset.q;
        // Offset mode keeps offsets from q in the history: none pending after a reset.
        self.targets = if self.action_mode == ActionMode::Offset {
            [[0.0; NUM_JOINTS]; TARGET_HISTORY]
        } else {
            [reset.q; TARGET_HISTORY]
        };
        self.state.tau = [0.0; NUM_JOINTS];
        self.read_contacts();
        self.read_kinematics();
    }

    /// Applies `action` (paper order, policy units) for one policy step: `decimation` physics
    /// substeps of PD control toward `q_default + alpha * action` (or `q + alpha * action` in
    /// `ActionMode::Current`, `q` the joint positions now), `alpha` the scale of the posture the
    /// step starts in (`SimConfig::upright_action_scale`). On divergence the env is reset
    /// to its reset state and the reason returned (also kept in `last_divergence`).
    pub fn step(&mut self, action: &[f32]) -> Option<DivergenceReason> {
        debug_assert_eq!(action.len(), NUM_JOINTS);
        self.last_divergence = None;
        if let Some(joint) = action.iter().position(|a| !a.is_finite()) {
            return self.diverged(DivergenceReason::NonFiniteAction { joint });
        }
        let mut target = [0.0; NUM_JOINTS];
        let alpha = self
            .scale
            .at(&self.state.q, &self.default_q, &self.state.gravity);
        if self.action_mode == ActionMode::Offset {
            decode_action(&[0.0; NUM_JOINTS], alpha, action, &mut target);
            return self.step_commands(&target, true);
        }
        let base = self.action_mode.base(&self.default_q, &self.state.q);
        decode_action(base, alpha, action, &mut target);
        self.step_targets(&target)
    }

    /// The action scale `alpha` [rad per unit action] of this env.
    pub fn action_scale(&self) -> f64 {
        self.scale.alpha
    }

    /// Sets the action scale `alpha` (HoST's per-env action bound in `ActionMode::Offset`);
    /// errors unless finite and > 0.
    pub fn set_action_scale(&mut self, alpha: f64) -> Result<(), crate::SimError> {
        if !(alpha > 0.0 && alpha.is_finite()) {
            return Err(crate::SimError::Argument(format!(
                "action scale {alpha} must be finite and > 0"
            )));
        }
        self.scale.alpha = alpha;
        Ok(())
    }

    /// Sets the actuation delay [physics substeps]: the PD tracks the target commanded that many
    /// substeps earlier. Errors past what the target history holds.
    pub fn set_delay_substeps(&mut self, delay: usize) -> Result<(), crate::SimError> {
        let max = (TARGET_HISTORY - 1) * self.decimation;
        if delay > max {
            return Err(crate::SimError::Argument(format!(
                "action delay of {delay} substeps exceeds the maximum {max}"
            )));
        }
        self.delay_substeps = delay;
        Ok(())
    }

    /// Sets the ground's coefficient of restitution (the episode's randomization; 0 = none):
    /// ground contacts whose normal speed exceeds `SimConfig::bounce_threshold` take the
    /// damping ratio [`crate::physics::damping_ratio`] of it, slower ones stay as the model
    /// has them. Errors outside [0, 1].
    pub fn set_restitution(&mut self, restitution: f64) -> Result<(), crate::SimError> {
        if !(0.0..=1.0).contains(&restitution) {
            return Err(crate::SimError::Argument(format!(
                "restitution {restitution} must lie in [0, 1]"
            )));
        }
        self.bounce_zeta = crate::physics::damping_ratio(restitution);
        Ok(())
    }

    /// Restitution above the bounce threshold on MuJoCo's soft contacts, for the constraint rows
    /// the last `mj_step1` (or `mj_forward`) made, before `mj_step2` solves them. MuJoCo's
    /// reference acceleration of a contact row is `aref = -B v - K I (pos - margin)` with `B =
    /// 2 / (dmax tc)` and `K = 1 / (dmax^2 tc^2 zeta^2)` from the contact's `solref = [tc, zeta]`;
    /// a ground contact (one side the world body) whose normal speed `|v_n|` exceeds the
    /// threshold gets `K` at the episode's `bounce_zeta` instead: its stiffness times `(zeta /
    /// bounce_zeta)^2`, its damping as it was, so it bounces like a contact of that damping
    /// ratio. `v_n` is the mean of the contact's pyramid rows' velocities (each pair is `v_n +-
    /// mu v_t`), or its first row on an elliptic cone. Direct (negative) `solref`s are left.
    fn apply_restitution(&mut self) {
        if self.bounce_zeta >= 1.0 {
            return;
        }
        let pyramidal = self.data.model().ffi().opt.cone == MjtCone::mjCONE_PYRAMIDAL as i32;
        let layout = &self.layout;
        let threshold = self.bounce_threshold;
        let zeta = self.bounce_zeta;
        // SAFETY: the contact and efc arrays hold `ncon` and `nefc` entries after the
        // `mj_step1`/`mj_forward` that filled them; every row index below is checked against
        // `nefc`, and nothing else touches the data meanwhile.
        unsafe {
            let d = self.data.ffi_mut();
            let nefc = d.nefc as usize;
            for i in 0..d.ncon as usize {
                let c = &*d.contact.add(i);
                if c.exclude != 0 || c.efc_address < 0 || !layout.touches_ground(c.geom1, c.geom2) {
                    continue;
                }
                if !(c.solref[0] > 0.0 && c.solref[1] > 0.0) {
                    continue;
                }
                let dim = c.dim.max(1) as usize;
                let rows = if dim == 1 {
                    1
                } else if pyramidal {
                    2 * (dim - 1)
                } else {
                    dim
                };
                let a = c.efc_address as usize;
                if a + rows > nefc {
                    continue;
                }
                let vel = std::slice::from_raw_parts(d.efc_vel.add(a), rows);
                let v_n = if pyramidal {
                    vel.iter().sum::<f64>() / rows as f64
                } else {
                    vel[0]
                };
                if v_n.abs() <= threshold {
                    continue;
                }
                let stiffer = (c.solref[1] / zeta).powi(2) - 1.0;
                for j in a..a + rows {
                    let kbip = std::slice::from_raw_parts(d.efc_KBIP.add(4 * j), 4);
                    let spring = kbip[0] * kbip[2] * (*d.efc_pos.add(j) - *d.efc_margin.add(j));
                    *d.efc_aref.add(j) -= spring * stiffer;
                }
            }
        }
    }

    /// Switches the motors on or off. Off, every joint torque is zero (the control still
    /// cancels the model's implicit damper, so the joints are really limp).
    pub fn set_actuated(&mut self, on: bool) {
        self.actuated = on;
    }

    /// The target in force at substep `k` of this policy step, given the delay: the one commanded
    /// `ceil((delay - k) / decimation)` policy steps ago when `delay > k`, else the newest.
    fn delayed_target(&self, k: usize) -> &[f64; NUM_JOINTS] {
        let back = if self.delay_substeps > k {
            (self.delay_substeps - k).div_ceil(self.decimation)
        } else {
            0
        };
        &self.targets[(self.history_head + TARGET_HISTORY - back) % TARGET_HISTORY]
    }

    /// Like [`Self::step`] with joint position targets [rad] instead of actions.
    pub fn step_targets(&mut self, target: &[f64; NUM_JOINTS]) -> Option<DivergenceReason> {
        self.step_commands(target, false)
    }

    /// One policy step toward `command` [rad]: the joint targets, or with `offset` the
    /// targets' offsets from the joint positions of each substep (`ActionMode::Offset`). The
    /// delay acts on the commands either way.
    fn step_commands(
        &mut self,
        command: &[f64; NUM_JOINTS],
        offset: bool,
    ) -> Option<DivergenceReason> {
        let target = command;
        self.last_divergence = None;
        self.history_head = (self.history_head + 1) % TARGET_HISTORY;
        self.targets[self.history_head] = *target;
        let mut tau = [0.0; NUM_JOINTS];
        let mut ctrl_now = [0.0; NUM_JOINTS];
        for k in 0..self.decimation {
            let mut target = *self.delayed_target(k);
            {
                let (qpos, qvel) = (self.data.qpos(), self.data.qvel());
                if offset {
                    for i in 0..NUM_JOINTS {
                        target[i] += qpos[self.layout.qpos_adr[i]];
                    }
                }
                self.state.q_target = target;
                for i in 0..NUM_JOINTS {
                    let qd = qvel[self.layout.dof_adr[i]];
                    tau[i] = if self.actuated {
                        self.pd
                            .torque(i, target[i], qpos[self.layout.qpos_adr[i]], qd)
                    } else {
                        0.0
                    };
                    ctrl_now[i] = tau[i] + self.model_damping[i] * qd;
                }
            }
            let ctrl = self.data.ctrl_mut();
            for i in 0..NUM_JOINTS {
                ctrl[self.layout.actuator[i]] = ctrl_now[i];
            }
            self.apply_restitution();
            self.data.step2();
            if k + 1 == self.decimation {
                self.read_contacts();
            }
            self.data.step1();
            let now = WarningCounts::read(&self.data);
            if let Some(warning) = now.new_since(&self.warnings) {
                self.warnings = now;
                return self.diverged(DivergenceReason::MujocoWarning { warning });
            }
        }
        self.state.tau = tau;
        self.read_kinematics();
        match check_state(&self.state, &self.limits) {
            Some(reason) => self.diverged(reason),
            None => None,
        }
    }

    fn diverged(&mut self, reason: DivergenceReason) -> Option<DivergenceReason> {
        let reset = self.reset_state.clone();
        self.reset(&reset);
        self.last_divergence = Some(reason.clone());
        Some(reason)
    }

    /// The deepest reach of the robot into the ground [m] among the current contacts: the most
    /// negative contact distance of a contact with the world body (the plane or height field),
    /// 0 when none penetrates. Valid after [`Self::reset`] (it runs a forward pass).
    pub fn ground_penetration(&self) -> f64 {
        self.data
            .contact()
            .iter()
            .filter(|c| self.layout.touches_ground(c.geom1, c.geom2))
            .map(|c| c.dist)
            .fold(0.0, f64::min)
    }

    /// Contact forces per body and per foot, world frame (valid right after the solver ran).
    fn read_contacts(&mut self) {
        let s = &mut self.state;
        s.body_force.iter_mut().for_each(|f| *f = [0.0; 3]);
        s.body_contacts.iter_mut().for_each(|c| *c = 0);
        s.body_ground_contacts.iter_mut().for_each(|c| *c = 0);
        let contacts = self.data.contact();
        s.ncon = contacts.len();
        for (id, c) in contacts.iter().enumerate() {
            let f = self.data.contact_force(id);
            let fr = &c.frame;
            // Contact frame rows: normal (from geom1 to geom2), tangent 1, tangent 2. The force
            // acts on geom2's body, its opposite on geom1's.
            let world: [f64; 3] =
                std::array::from_fn(|k| f[0] * fr[k] + f[1] * fr[3 + k] + f[2] * fr[6 + k]);
            let b1 = self.layout.geom_body[c.geom1 as usize];
            let b2 = self.layout.geom_body[c.geom2 as usize];
            for k in 0..3 {
                s.body_force[b1][k] -= world[k];
                s.body_force[b2][k] += world[k];
            }
            s.body_contacts[b1] = s.body_contacts[b1].saturating_add(1);
            s.body_contacts[b2] = s.body_contacts[b2].saturating_add(1);
            // The terrain (plane or height field) belongs to the world body 0.
            if b1 == 0 {
                s.body_ground_contacts[b2] = s.body_ground_contacts[b2].saturating_add(1);
            }
            if b2 == 0 {
                s.body_ground_contacts[b1] = s.body_ground_contacts[b1].saturating_add(1);
            }
        }
        s.body_force[0] = [0.0; 3];
        s.body_contacts[0] = 0;
        for foot in 0..2 {
            s.feet_force[foot] = s.body_force[self.layout.feet[foot]];
        }
    }

    /// Base, joint, head and foot kinematics of the current state.
    fn read_kinematics(&mut self) {
        let (l, d, s) = (&self.layout, &self.data, &mut self.state);
        let qpos = d.qpos();
        let qvel = d.qvel();
        let qacc = d.qacc();
        s.time = d.time();
        if l.free_base {
            s.base_pos.copy_from_slice(&qpos[0..3]);
            s.base_quat.copy_from_slice(&qpos[3..7]);
            s.base_lin_vel_world.copy_from_slice(&qvel[0..3]);
            s.base_ang_vel.copy_from_slice(&qvel[3..6]);
        } else {
            s.base_pos = d.xpos()[l.pelvis];
            s.base_quat = d.xquat()[l.pelvis];
        }
        s.base_lin_vel = quat_rotate_inverse(&s.base_quat, &s.base_lin_vel_world);
        s.gravity = quat_rotate_inverse(&s.base_quat, &[0.0, 0.0, -1.0]);
        for i in 0..NUM_JOINTS {
            s.q[i] = qpos[l.qpos_adr[i]];
            s.qd[i] = qvel[l.dof_adr[i]];
            s.qdd[i] = qacc[l.dof_adr[i]];
        }
        s.head_height = d.geom_xpos()[l.head_geom][2];
        for (k, &thigh) in l.thighs.iter().enumerate() {
            s.thigh_gravity[k] = quat_rotate_inverse(&d.xquat()[thigh], &[0.0, 0.0, -1.0]);
        }
        for foot in 0..2 {
            let site = l.foot_sites[foot];
            s.feet_pos[foot] = d.site_xpos()[site];
            let v = d.object_velocity(MjtObjBase::mjOBJ_SITE, site, false);
            s.feet_vel[foot] = [v[3], v[4], v[5]];
        }
    }
}
