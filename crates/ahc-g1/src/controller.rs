//! The deployment state machine, a pure function of events and time (seconds, any monotonic
//! origin): no clock, no I/O, so it is tested directly.
//!
//! ```text
//! ZeroTorque --first valid LowState--> MoveToDefault --move_to_default_s--> Hold
//! Hold --start()--> Run
//! any --stop(), policy fault, LowState older than watchdog_timeout--> Damping (final)
//! ```
//!
//! MoveToDefault interpolates linearly from the pose measured when it began to the default
//! pose; Hold holds the default pose; Run holds the policy's latest targets between policy
//! steps; Damping sends kp = 0, kd = `damping_kd`. Each [`tick`](Controller::tick) (the command
//! loop, 500 Hz) gives the LowCmd to publish: motors 0-28 in mode 1 with `dq = tau = 0`, targets
//! made safe by [`crate::safety::safe_target`], `mode_pr` / `mode_machine` echoed from the
//! latest LowState, CRC set. Nothing is published before the first valid LowState.

use crate::config::G1Config;
use crate::crc::low_cmd_crc;
use crate::motors::NUM_MOTORS;
use crate::msg::{LowCmd, LowState, MotorCmd};
use crate::policy::RobotObservation;
use crate::safety::{PdSite, check_targets, safe_target};

/// The runtime's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    ZeroTorque,
    MoveToDefault,
    Hold,
    Run,
    Damping,
}

/// One mode change.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// State-machine time [s].
    pub time: f64,
    pub from: Mode,
    pub to: Mode,
    pub reason: String,
    /// Age of the latest valid LowState at that moment [s] (None before the first).
    pub state_age: Option<f64>,
}

impl std::fmt::Display for Transition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t={:.4}s {:?} -> {:?}: {}",
            self.time, self.from, self.to, self.reason
        )
    }
}

#[derive(Clone, Debug)]
struct Latest {
    obs: RobotObservation,
    mode_pr: u8,
    mode_machine: u8,
    time: f64,
}

/// The state machine.
#[derive(Clone, Debug)]
pub struct Controller {
    config: G1Config,
    mode: Mode,
    latest: Option<Latest>,
    move_from: (f64, [f32; NUM_MOTORS]),
    targets: [f32; NUM_MOTORS],
    transitions: Vec<Transition>,
}

impl Controller {
    /// A controller in ZeroTorque; `config` must have been validated.
    pub fn new(config: G1Config) -> Self {
        let targets = config.default_pose;
        Controller {
            config,
            mode: Mode::ZeroTorque,
            latest: None,
            move_from: (0.0, targets),
            targets,
            transitions: Vec::new(),
        }
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn config(&self) -> &G1Config {
        &self.config
    }

    /// Every transition so far, oldest first.
    pub fn transitions(&self) -> &[Transition] {
        &self.transitions
    }

    /// The latest valid LowState as the policy sees it.
    pub fn observation(&self) -> Option<RobotObservation> {
        self.latest.as_ref().map(|l| l.obs)
    }

    /// State-machine time of the latest valid LowState.
    pub fn last_state_time(&self) -> Option<f64> {
        self.latest.as_ref().map(|l| l.time)
    }

    fn go(&mut self, now: f64, to: Mode, reason: String) {
        if self.mode == to {
            return;
        }
        let state_age = self.latest.as_ref().map(|l| now - l.time);
        self.transitions.push(Transition {
            time: now,
            from: self.mode,
            to,
            reason,
            state_age,
        });
        self.mode = to;
    }

    /// A LowState that passed [`crate::safety::accept_state`] arrived at `now`.
    pub fn on_state(&mut self, now: f64, state: &LowState) {
        let mut obs = RobotObservation {
            q: [0.0; NUM_MOTORS],
            dq: [0.0; NUM_MOTORS],
            quaternion: state.imu_state.quaternion,
            gyroscope: state.imu_state.gyroscope,
            tick: state.tick,
        };
        for i in 0..NUM_MOTORS {
            obs.q[i] = state.motor_state[i].q;
            obs.dq[i] = state.motor_state[i].dq;
        }
        self.latest = Some(Latest {
            obs,
            mode_pr: state.mode_pr,
            mode_machine: state.mode_machine,
            time: now,
        });
        if self.mode == Mode::ZeroTorque {
            self.move_from = (now, obs.q);
            let reason = format!(
                "first valid LowState (tick {}, mode_machine {})",
                state.tick, state.mode_machine
            );
            self.go(now, Mode::MoveToDefault, reason);
        }
    }

    /// The operator's start: Hold -> Run. Elsewhere refused, with the reason.
    pub fn start(&mut self, now: f64) -> Result<(), String> {
        if self.mode != Mode::Hold {
            return Err(format!(
                "start refused in {:?}: Run starts from Hold",
                self.mode
            ));
        }
        self.targets = self.config.default_pose;
        self.go(now, Mode::Run, "start command".into());
        Ok(())
    }

    /// Stop or fault: Damping, for good.
    pub fn damp(&mut self, now: f64, reason: impl Into<String>) {
        self.go(now, Mode::Damping, reason.into());
    }

    /// A policy step's result (ignored outside Run): a fault or invalid targets damp.
    pub fn on_policy(&mut self, now: f64, result: Result<[f32; NUM_MOTORS], String>) {
        if self.mode != Mode::Run {
            return;
        }
        let checked = result
            .map_err(|e| format!("policy error: {e}"))
            .and_then(|t| {
                let limits = &self.config.joint_limits;
                check_targets(&t, limits, self.config.target_margin)
                    .map(|()| t)
                    .map_err(|e| format!("policy output rejected: {e}"))
            });
        match checked {
            Ok(t) => self.targets = t,
            Err(reason) => self.damp(now, reason),
        }
    }

    /// The command loop's step at `now`: watchdog, timed transitions, then the command.
    pub fn tick(&mut self, now: f64) -> Option<LowCmd> {
        let latest = self.latest.clone()?;
        let age = now - latest.time;
        // 1 us of slack absorbs rounding of the f32 timeout and of clock arithmetic.
        if self.mode != Mode::Damping && age > f64::from(self.config.watchdog_timeout) + 1e-6 {
            let reason = format!(
                "watchdog: LowState is {:.1} ms old (limit {:.1} ms)",
                age * 1e3,
                self.config.watchdog_timeout * 1e3
            );
            self.damp(now, reason);
        }
        if self.mode == Mode::MoveToDefault {
            let (t0, _) = self.move_from;
            if now - t0 >= f64::from(self.config.move_to_default_s) {
                self.go(now, Mode::Hold, "default pose reached".into());
            }
        }
        Some(self.command(now, &latest))
    }

    fn desired(&self, now: f64, i: usize) -> f32 {
        let c = &self.config;
        match self.mode {
            Mode::MoveToDefault => {
                let (t0, from) = self.move_from;
                let alpha = ((now - t0) / f64::from(c.move_to_default_s)).clamp(0.0, 1.0) as f32;
                from[i] + alpha * (c.default_pose[i] - from[i])
            }
            Mode::Hold => c.default_pose[i],
            Mode::Run => self.targets[i],
            Mode::ZeroTorque | Mode::Damping => f32::NAN,
        }
    }

    fn command(&self, now: f64, latest: &Latest) -> LowCmd {
        let c = &self.config;
        let mut cmd = LowCmd {
            mode_pr: latest.mode_pr,
            mode_machine: latest.mode_machine,
            ..LowCmd::default()
        };
        for i in 0..NUM_MOTORS {
            let (q, dq) = (latest.obs.q[i], latest.obs.dq[i]);
            let (kp, kd, target) = match self.mode {
                Mode::ZeroTorque => (0.0, 0.0, q),
                Mode::Damping => (0.0, c.damping_kd, q),
                _ => (c.kp[i], c.kd[i], self.desired(now, i)),
            };
            let site = PdSite {
                q,
                dq,
                kp,
                kd,
                limits: c.joint_limits[i],
                tau_max: c.torque_limits[i],
            };
            cmd.motor_cmd[i] = MotorCmd {
                mode: 1,
                q: safe_target(target, &site),
                dq: 0.0,
                tau: 0.0,
                kp,
                kd,
                reserve: 0,
            };
        }
        cmd.crc = low_cmd_crc(&cmd);
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(tick: u32, q: f32) -> LowState {
        let mut s = LowState {
            tick,
            mode_pr: 0,
            mode_machine: 5,
            ..LowState::default()
        };
        s.imu_state.quaternion = [1.0, 0.0, 0.0, 0.0];
        for m in &mut s.motor_state[..NUM_MOTORS] {
            m.q = q;
        }
        s
    }

    /// Feeds a state every 2 ms from `t0` to `t1` and ticks after each.
    fn run(c: &mut Controller, t0: f64, t1: f64) -> Option<LowCmd> {
        let steps = ((t1 - t0) / 0.002).round() as u32;
        let mut last = None;
        for k in 0..=steps {
            let t = t0 + f64::from(k) * 0.002;
            c.on_state(t, &state((t * 1e3) as u32, 0.0));
            last = c.tick(t);
        }
        last
    }

    #[test]
    fn nothing_is_sent_before_the_first_state() {
        let mut c = Controller::new(G1Config::default());
        assert_eq!(c.tick(0.0), None);
        assert_eq!(c.tick(5.0), None);
        assert_eq!(c.mode(), Mode::ZeroTorque);
    }

    #[test]
    fn moves_to_default_linearly_then_holds_then_runs() {
        let cfg = G1Config::default();
        let mut c = Controller::new(cfg.clone());
        c.on_state(1.0, &state(0, 0.0));
        assert_eq!(c.mode(), Mode::MoveToDefault);
        // Halfway (t = 2.0 of 1.0 .. 3.0): knee target = 0.669 / 2 (torque allows it).
        c.on_state(2.0, &state(1000, 0.0));
        let cmd = c.tick(2.0).unwrap();
        assert!(
            (cmd.motor_cmd[3].q - 0.669 / 2.0).abs() < 1e-5,
            "{}",
            cmd.motor_cmd[3].q
        );
        assert_eq!(cmd.motor_cmd[3].kp, 200.0);
        assert_eq!(cmd.mode_machine, 5);
        assert_eq!(cmd.crc, low_cmd_crc(&cmd));
        assert!(
            cmd.motor_cmd[..NUM_MOTORS]
                .iter()
                .all(|m| m.mode == 1 && m.dq == 0.0 && m.tau == 0.0)
        );
        assert_eq!(cmd.motor_cmd[29], MotorCmd::default());
        run(&mut c, 2.002, 3.0);
        assert_eq!(c.mode(), Mode::Hold);
        assert!(c.start(3.01).is_ok());
        assert_eq!(c.mode(), Mode::Run);
        let mut t = cfg.default_pose;
        t[0] = -0.4;
        c.on_policy(3.02, Ok(t));
        c.on_state(3.02, &state(3020, -0.4));
        let cmd = c.tick(3.02).unwrap();
        assert_eq!(cmd.motor_cmd[0].q, -0.4);
        let modes: Vec<Mode> = c.transitions().iter().map(|t| t.to).collect();
        assert_eq!(modes, vec![Mode::MoveToDefault, Mode::Hold, Mode::Run]);
        assert!((c.transitions()[1].time - 3.0).abs() < 0.0021);
    }

    #[test]
    fn start_is_refused_outside_hold() {
        let mut c = Controller::new(G1Config::default());
        assert!(c.start(0.0).unwrap_err().contains("ZeroTorque"));
        c.on_state(0.0, &state(0, 0.0));
        assert!(c.start(0.1).unwrap_err().contains("MoveToDefault"));
        assert_eq!(c.mode(), Mode::MoveToDefault);
    }

    #[test]
    fn watchdog_damps_one_command_period_after_the_timeout() {
        let mut c = Controller::new(G1Config::default());
        run(&mut c, 0.0, 1.0);
        // Last state at t = 1.0; ticks go on without states.
        c.tick(1.010);
        c.tick(1.020);
        assert_eq!(c.mode(), Mode::MoveToDefault, "20 ms old is still fresh");
        let cmd = c.tick(1.022).unwrap();
        assert_eq!(c.mode(), Mode::Damping);
        let last = c.transitions().last().unwrap();
        assert!(
            last.reason.contains("watchdog") && last.reason.contains("22.0 ms"),
            "{last}"
        );
        assert!(
            cmd.motor_cmd[..NUM_MOTORS]
                .iter()
                .all(|m| m.kp == 0.0 && m.kd == 8.0)
        );
        // Damping is final: fresh states do not bring the robot back.
        run(&mut c, 1.03, 4.0);
        assert_eq!(c.mode(), Mode::Damping);
        assert!(c.start(4.1).is_err());
    }

    #[test]
    fn bad_policy_outputs_and_stop_damp() {
        for (bad, expect) in [
            (Err("onnx failed".to_string()), "policy error: onnx failed"),
            (Ok([f32::NAN; NUM_MOTORS]), "is NaN"),
            (Ok([4.0; NUM_MOTORS]), "outside"),
        ] {
            let mut c = Controller::new(G1Config::default());
            run(&mut c, 0.0, 2.1);
            c.start(2.1).unwrap();
            c.on_policy(2.12, bad);
            assert_eq!(c.mode(), Mode::Damping);
            let reason = &c.transitions().last().unwrap().reason;
            assert!(reason.contains(expect), "{reason}");
        }
        let mut c = Controller::new(G1Config::default());
        run(&mut c, 0.0, 0.5);
        c.damp(0.5, "stop command");
        let cmd = c.tick(0.502).unwrap();
        assert_eq!(cmd.motor_cmd[3].kp, 0.0);
        assert_eq!(c.transitions().last().unwrap().reason, "stop command");
    }

    #[test]
    fn run_targets_are_clamped_into_limits_and_torque() {
        let mut c = Controller::new(G1Config::default());
        run(&mut c, 0.0, 2.1);
        c.start(2.1).unwrap();
        let mut t = c.config().default_pose;
        t[5] = 0.6; // ankle roll limit 0.2618, within the 0.5 margin
        t[16] = 2.0; // left shoulder roll, 25 N m / 40 -> at most 0.625 rad from q = 0
        c.on_policy(2.12, Ok(t));
        assert_eq!(c.mode(), Mode::Run);
        let cmd = c.tick(2.12).unwrap();
        assert_eq!(cmd.motor_cmd[5].q, 0.2618);
        assert!(
            (cmd.motor_cmd[16].q - 0.625).abs() < 1e-6,
            "{}",
            cmd.motor_cmd[16].q
        );
    }
}
