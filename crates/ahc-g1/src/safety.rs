//! The safety checks between the wire, the policy and the motors.
//!
//! - [`accept_state`]: a LowState payload is used only if it decodes (XCDR1, exact size), its
//!   CRC matches and the 29 motors' q, dq and the IMU are finite; otherwise the reason.
//! - [`check_targets`]: a policy output is a fault if a target is non-finite or further than
//!   `margin` [rad] outside its joint limits.
//! - [`safe_target`]: the target actually sent: clamped into the joint limits, then so that the
//!   PD torque `kp (q_t - q) - kd dq` at the measured state stays within the torque limit.

use crate::cdr::CdrError;
use crate::codec::low_state_from_wire;
use crate::crc::low_state_crc;
use crate::motors::{MOTORS, NUM_MOTORS};
use crate::msg::LowState;

/// Why a LowState was not used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rejected {
    #[error("malformed LowState: {0}")]
    Malformed(#[from] CdrError),
    #[error(
        "LowState tick {tick}: bad CRC: carries {carried:#010x}, contents give {computed:#010x}"
    )]
    BadCrc {
        tick: u32,
        carried: u32,
        computed: u32,
    },
    #[error("LowState tick {tick}: non-finite {what}")]
    NonFinite { tick: u32, what: String },
}

/// Decodes and checks a serialized LowState (header + body).
pub fn accept_state(payload: &[u8]) -> Result<LowState, Rejected> {
    let state = low_state_from_wire(payload)?;
    let computed = low_state_crc(&state);
    if computed != state.crc {
        return Err(Rejected::BadCrc {
            tick: state.tick,
            carried: state.crc,
            computed,
        });
    }
    let tick = state.tick;
    for (i, m) in state.motor_state[..NUM_MOTORS].iter().enumerate() {
        if !(m.q.is_finite() && m.dq.is_finite()) {
            let what = format!("q/dq of motor {i} ({}): {}, {}", MOTORS[i].name, m.q, m.dq);
            return Err(Rejected::NonFinite { tick, what });
        }
    }
    let imu = &state.imu_state;
    if !imu
        .quaternion
        .iter()
        .chain(&imu.gyroscope)
        .all(|v| v.is_finite())
    {
        let what = format!(
            "IMU quaternion {:?} / gyroscope {:?}",
            imu.quaternion, imu.gyroscope
        );
        return Err(Rejected::NonFinite { tick, what });
    }
    Ok(state)
}

/// Checks a policy's 29 targets against the joint limits widened by `margin`.
pub fn check_targets(
    targets: &[f32; NUM_MOTORS],
    limits: &[[f32; 2]; NUM_MOTORS],
    margin: f32,
) -> Result<(), String> {
    for (i, (&t, &[lo, hi])) in targets.iter().zip(limits).enumerate() {
        if !t.is_finite() {
            return Err(format!("target of motor {i} ({}) is {t}", MOTORS[i].name));
        }
        if t < lo - margin || t > hi + margin {
            return Err(format!(
                "target of motor {i} ({}) = {t} rad is outside [{lo}, {hi}] by more than {margin} rad",
                MOTORS[i].name
            ));
        }
    }
    Ok(())
}

/// The PD state of one motor that a target is made safe for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdSite {
    /// Measured position [rad] and velocity [rad/s].
    pub q: f32,
    pub dq: f32,
    pub kp: f32,
    pub kd: f32,
    pub limits: [f32; 2],
    pub tau_max: f32,
}

/// Clamps `target` into the joint limits, then into the band where
/// `|kp (q_t - q) - kd dq| <= tau_max`. With kp = 0 the target does not matter and is returned
/// clamped to the limits only. The torque bound wins where the two disagree.
pub fn safe_target(target: f32, site: &PdSite) -> f32 {
    let mut t = target.clamp(site.limits[0], site.limits[1]);
    if site.kp > 0.0 {
        let center = site.q + site.kd * site.dq / site.kp;
        let half = site.tau_max / site.kp;
        t = t.clamp(center - half, center + half);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::to_wire;
    use crate::crc::low_state_crc;

    fn site() -> PdSite {
        PdSite {
            q: 0.0,
            dq: 0.0,
            kp: 100.0,
            kd: 2.0,
            limits: [-1.0, 1.0],
            tau_max: 25.0,
        }
    }

    fn torque(t: f32, s: &PdSite) -> f32 {
        s.kp * (t - s.q) - s.kd * s.dq
    }

    #[test]
    fn targets_are_clamped_to_limits_and_torque() {
        let s = site();
        // Joint limit: 5 -> 1, then torque 100 * 1 = 100 > 25 -> 0.25.
        assert_eq!(safe_target(5.0, &s), 0.25);
        assert_eq!(safe_target(0.1, &s), 0.1);
        let moving = PdSite {
            q: 0.5,
            dq: -4.0,
            ..s
        };
        let t = safe_target(1.0, &moving);
        assert!((torque(t, &moving).abs() - 25.0).abs() < 1e-3, "{t}");
        let lim = PdSite { kp: 1.0, ..s };
        assert_eq!(safe_target(-3.0, &lim), -1.0);
        let limp = PdSite { kp: 0.0, ..s };
        assert_eq!(safe_target(9.0, &limp), 1.0);
    }

    #[test]
    fn policy_outputs_out_of_range_or_nan_are_faults() {
        let limits = MOTORS.map(|m| m.range);
        let mut t = [0.0f32; NUM_MOTORS];
        t[3] = 0.5;
        assert!(check_targets(&t, &limits, 0.5).is_ok());
        t[3] = 3.2; // knee upper 2.8798 + 0.5 = 3.38: inside the margin
        assert!(check_targets(&t, &limits, 0.5).is_ok());
        t[3] = 3.5;
        let err = check_targets(&t, &limits, 0.5).unwrap_err();
        assert!(err.contains("motor 3 (left_knee_joint) = 3.5"), "{err}");
        t[3] = 0.5;
        t[20] = f32::NAN;
        let err = check_targets(&t, &limits, 0.5).unwrap_err();
        assert!(
            err.contains("motor 20 (left_wrist_pitch_joint) is NaN"),
            "{err}"
        );
    }

    #[test]
    fn states_with_bad_crc_or_nan_are_rejected_with_reason() {
        let mut s = LowState {
            tick: 42,
            ..LowState::default()
        };
        s.imu_state.quaternion = [1.0, 0.0, 0.0, 0.0];
        s.crc = low_state_crc(&s);
        assert_eq!(accept_state(&to_wire(&s)).unwrap(), s);
        let mut bad = s.clone();
        bad.crc ^= 1;
        let err = accept_state(&to_wire(&bad)).unwrap_err();
        assert!(matches!(err, Rejected::BadCrc { tick: 42, .. }), "{err}");
        assert!(err.to_string().contains("bad CRC"));
        let mut nan = s.clone();
        nan.motor_state[7].dq = f32::NAN;
        nan.crc = low_state_crc(&nan);
        let err = accept_state(&to_wire(&nan)).unwrap_err().to_string();
        assert!(err.contains("motor 7 (right_hip_roll_joint)"), "{err}");
        let short = accept_state(&to_wire(&s)[..100]).unwrap_err().to_string();
        assert!(
            short.contains("malformed LowState") && short.contains("expected 2088"),
            "{short}"
        );
    }
}
