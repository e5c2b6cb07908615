//! The `unitree_hg` messages in XCDR1 as DDS puts them on the wire, and back.
//!
//! [`Encode`] walks a message's fields in IDL order into a [`Sink`]: the CDR writer for the
//! wire, the C-layout writer for the CRC. Serialized sizes (header + body): LowCmd_ 4 + 1000
//! bytes, LowState_ 4 + 2088 bytes. Decoding checks the header and the exact body size; the
//! CRC is checked by the caller (see [`crate::crc`]).

use crate::cdr::{CdrError, CdrReader, CdrWriter, Sink, split_header};
use crate::motors::NUM_SLOTS;
use crate::msg::{ImuState, LowCmd, LowState, MotorCmd, MotorState};

/// XCDR1 body size of LowCmd_.
pub const LOW_CMD_CDR_SIZE: usize = 1000;
/// XCDR1 body size of LowState_.
pub const LOW_STATE_CDR_SIZE: usize = 2088;

/// A message that can be walked field by field in IDL order.
pub trait Encode {
    fn encode<S: Sink>(&self, s: &mut S);
}

impl Encode for MotorCmd {
    fn encode<S: Sink>(&self, s: &mut S) {
        s.begin_struct(4);
        s.u8(self.mode);
        s.f32(self.q);
        s.f32(self.dq);
        s.f32(self.tau);
        s.f32(self.kp);
        s.f32(self.kd);
        s.u32(self.reserve);
        s.end_struct(4);
    }
}

impl Encode for LowCmd {
    fn encode<S: Sink>(&self, s: &mut S) {
        s.begin_struct(4);
        s.u8(self.mode_pr);
        s.u8(self.mode_machine);
        for m in &self.motor_cmd {
            m.encode(s);
        }
        self.reserve.iter().for_each(|&v| s.u32(v));
        s.u32(self.crc);
        s.end_struct(4);
    }
}

impl Encode for ImuState {
    fn encode<S: Sink>(&self, s: &mut S) {
        s.begin_struct(4);
        self.quaternion.iter().for_each(|&v| s.f32(v));
        self.gyroscope.iter().for_each(|&v| s.f32(v));
        self.accelerometer.iter().for_each(|&v| s.f32(v));
        self.rpy.iter().for_each(|&v| s.f32(v));
        s.i16(self.temperature);
        s.end_struct(4);
    }
}

impl Encode for MotorState {
    fn encode<S: Sink>(&self, s: &mut S) {
        s.begin_struct(4);
        s.u8(self.mode);
        s.f32(self.q);
        s.f32(self.dq);
        s.f32(self.ddq);
        s.f32(self.tau_est);
        self.temperature.iter().for_each(|&v| s.i16(v));
        s.f32(self.vol);
        self.sensor.iter().for_each(|&v| s.u32(v));
        s.u32(self.motorstate);
        self.reserve.iter().for_each(|&v| s.u32(v));
        s.end_struct(4);
    }
}

impl Encode for LowState {
    fn encode<S: Sink>(&self, s: &mut S) {
        s.begin_struct(4);
        self.version.iter().for_each(|&v| s.u32(v));
        s.u8(self.mode_pr);
        s.u8(self.mode_machine);
        s.u32(self.tick);
        self.imu_state.encode(s);
        for m in &self.motor_state {
            m.encode(s);
        }
        self.wireless_remote.iter().for_each(|&v| s.u8(v));
        self.reserve.iter().for_each(|&v| s.u32(v));
        s.u32(self.crc);
        s.end_struct(4);
    }
}

/// The XCDR1 body (no header) of a message.
pub fn to_cdr_body<M: Encode>(msg: &M) -> Vec<u8> {
    let mut w = CdrWriter::body_only(LOW_STATE_CDR_SIZE);
    msg.encode(&mut w);
    w.finish()
}

/// The serialized payload (`CDR_LE` header + body) of a message.
pub fn to_wire<M: Encode>(msg: &M) -> Vec<u8> {
    let mut w = CdrWriter::with_header(LOW_STATE_CDR_SIZE);
    msg.encode(&mut w);
    w.finish()
}

fn check_size(type_name: &'static str, body: &[u8], expected: usize) -> Result<(), CdrError> {
    if body.len() != expected {
        return Err(CdrError::WrongSize {
            type_name,
            expected,
            got: body.len(),
        });
    }
    Ok(())
}

fn arr<const N: usize, T: Default + Copy>(mut f: impl FnMut() -> T) -> [T; N] {
    let mut out = [T::default(); N];
    out.iter_mut().for_each(|v| *v = f());
    out
}

fn read_motor_cmd(r: &mut CdrReader) -> MotorCmd {
    MotorCmd {
        mode: r.u8(),
        q: r.f32(),
        dq: r.f32(),
        tau: r.f32(),
        kp: r.f32(),
        kd: r.f32(),
        reserve: r.u32(),
    }
}

fn read_motor_state(r: &mut CdrReader) -> MotorState {
    MotorState {
        mode: r.u8(),
        q: r.f32(),
        dq: r.f32(),
        ddq: r.f32(),
        tau_est: r.f32(),
        temperature: arr(|| r.i16()),
        vol: r.f32(),
        sensor: arr(|| r.u32()),
        motorstate: r.u32(),
        reserve: arr(|| r.u32()),
    }
}

/// Decodes a LowCmd_ body (no header).
pub fn low_cmd_from_body(body: &[u8], little: bool) -> Result<LowCmd, CdrError> {
    check_size("LowCmd_", body, LOW_CMD_CDR_SIZE)?;
    let mut r = CdrReader::new(body, little);
    let mode_pr = r.u8();
    let mode_machine = r.u8();
    let mut motor_cmd = [MotorCmd::default(); NUM_SLOTS];
    motor_cmd
        .iter_mut()
        .for_each(|m| *m = read_motor_cmd(&mut r));
    Ok(LowCmd {
        mode_pr,
        mode_machine,
        motor_cmd,
        reserve: arr(|| r.u32()),
        crc: r.u32(),
    })
}

/// Decodes a LowState_ body (no header).
pub fn low_state_from_body(body: &[u8], little: bool) -> Result<LowState, CdrError> {
    check_size("LowState_", body, LOW_STATE_CDR_SIZE)?;
    let mut r = CdrReader::new(body, little);
    let version = arr(|| r.u32());
    let mode_pr = r.u8();
    let mode_machine = r.u8();
    let tick = r.u32();
    let imu_state = ImuState {
        quaternion: arr(|| r.f32()),
        gyroscope: arr(|| r.f32()),
        accelerometer: arr(|| r.f32()),
        rpy: arr(|| r.f32()),
        temperature: r.i16(),
    };
    let mut motor_state = [MotorState::default(); NUM_SLOTS];
    motor_state
        .iter_mut()
        .for_each(|m| *m = read_motor_state(&mut r));
    Ok(LowState {
        version,
        mode_pr,
        mode_machine,
        tick,
        imu_state,
        motor_state,
        wireless_remote: arr(|| r.u8()),
        reserve: arr(|| r.u32()),
        crc: r.u32(),
    })
}

/// Decodes a serialized LowCmd_ payload (header + body).
pub fn low_cmd_from_wire(payload: &[u8]) -> Result<LowCmd, CdrError> {
    let (little, body) = split_header(payload)?;
    low_cmd_from_body(body, little)
}

/// Decodes a serialized LowState_ payload (header + body).
pub fn low_state_from_wire(payload: &[u8]) -> Result<LowState, CdrError> {
    let (little, body) = split_header(payload)?;
    low_state_from_body(body, little)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_state() -> LowState {
        let mut s = LowState {
            version: [3, 4],
            mode_pr: 1,
            mode_machine: 5,
            tick: 123_456,
            ..LowState::default()
        };
        s.imu_state.quaternion = [1.0, 0.1, -0.2, 0.3];
        s.imu_state.temperature = -7;
        for (i, m) in s.motor_state.iter_mut().enumerate() {
            m.mode = i as u8;
            m.q = i as f32 * 0.5;
            m.temperature = [i as i16, -(i as i16)];
            m.reserve = [i as u32; 4];
        }
        s.wireless_remote[39] = 0xab;
        s.crc = 0x0102_0304;
        s
    }

    #[test]
    fn sizes_and_offsets_follow_xcdr1() {
        let cmd = LowCmd::default();
        assert_eq!(to_wire(&cmd).len(), 4 + LOW_CMD_CDR_SIZE);
        let state = sample_state();
        let wire = to_wire(&state);
        assert_eq!(wire.len(), 4 + LOW_STATE_CDR_SIZE);
        assert_eq!(&wire[..4], &[0, 1, 0, 0]);
        // tick at body offset 12 (version 0..8, octets 8, 9, pad to 12).
        assert_eq!(&wire[4 + 12..4 + 16], &123_456u32.to_le_bytes());
        // IMU temperature at 68; motor 0's mode right after it at 70 (no struct alignment).
        assert_eq!(&wire[4 + 68..4 + 70], &(-7i16).to_le_bytes());
        // Motor 1's mode: motor 0's q at 72 + 52 more bytes of motor 0.
        assert_eq!(wire[4 + 124], 1);
        assert_eq!(&wire[wire.len() - 4..], &0x0102_0304u32.to_le_bytes());
    }

    #[test]
    fn round_trips() {
        let state = sample_state();
        assert_eq!(low_state_from_wire(&to_wire(&state)).unwrap(), state);
        let mut cmd = LowCmd {
            mode_machine: 5,
            crc: 77,
            ..LowCmd::default()
        };
        cmd.motor_cmd[34].kd = 2.5;
        cmd.motor_cmd[0].mode = 1;
        assert_eq!(low_cmd_from_wire(&to_wire(&cmd)).unwrap(), cmd);
    }

    #[test]
    fn wrong_sizes_are_rejected_with_the_type_named() {
        let mut wire = to_wire(&sample_state());
        wire.truncate(wire.len() - 8);
        let err = low_state_from_wire(&wire).unwrap_err();
        assert_eq!(
            err,
            CdrError::WrongSize {
                type_name: "LowState_",
                expected: 2088,
                got: 2080
            }
        );
        let cmd_wire = to_wire(&LowCmd::default());
        assert!(matches!(
            low_state_from_wire(&cmd_wire),
            Err(CdrError::WrongSize { got: 1000, .. })
        ));
    }
}
