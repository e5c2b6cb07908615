//! The `unitree_hg::msg::dds_` IDL types of the G1's low-level interface, field for field in
//! the IDL's order and types (unitree_sdk2 `include/unitree/idl/hg/*.hpp`, the same as
//! unitree_sdk2_python's `unitree_sdk2py/idl/unitree_hg/msg/dds_/*.py`). All are `@final`
//! structs, so on the wire they are plain XCDR1 (see [`crate::codec`]).
//!
//! IDL `octet` = `u8`, `unsigned long` = `u32`, `short` = `i16`, `float` = `f32`.
//! Units: positions rad, velocities rad/s, torques N m, quaternion (w, x, y, z), gyroscope rad/s,
//! accelerometer m/s^2, `tick` ms.

use crate::motors::NUM_SLOTS;

/// DDS type name of [`LowCmd`] as unitree_sdk2 registers it.
pub const LOW_CMD_TYPE: &str = "unitree_hg::msg::dds_::LowCmd_";
/// DDS type name of [`LowState`].
pub const LOW_STATE_TYPE: &str = "unitree_hg::msg::dds_::LowState_";
/// Topic the commands are published on.
pub const LOW_CMD_TOPIC: &str = "rt/lowcmd";
/// Topic the robot publishes its state on.
pub const LOW_STATE_TOPIC: &str = "rt/lowstate";

/// `unitree_hg::msg::dds_::MotorCmd_`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotorCmd {
    /// 0: disabled, 1: enabled (PD + feed-forward).
    pub mode: u8,
    pub q: f32,
    pub dq: f32,
    pub tau: f32,
    pub kp: f32,
    pub kd: f32,
    pub reserve: u32,
}

/// `unitree_hg::msg::dds_::LowCmd_`.
#[derive(Clone, Debug, PartialEq)]
pub struct LowCmd {
    /// Parallel mechanism (ankle, waist) mode: 0 PR, 1 AB.
    pub mode_pr: u8,
    /// Robot type, echoed from LowState.
    pub mode_machine: u8,
    pub motor_cmd: [MotorCmd; NUM_SLOTS],
    pub reserve: [u32; 4],
    /// Unitree's CRC32 over the struct without this field (see [`crate::crc`]).
    pub crc: u32,
}

impl Default for LowCmd {
    fn default() -> Self {
        LowCmd {
            mode_pr: 0,
            mode_machine: 0,
            motor_cmd: [MotorCmd::default(); NUM_SLOTS],
            reserve: [0; 4],
            crc: 0,
        }
    }
}

/// `unitree_hg::msg::dds_::IMUState_`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuState {
    /// (w, x, y, z).
    pub quaternion: [f32; 4],
    pub gyroscope: [f32; 3],
    pub accelerometer: [f32; 3],
    pub rpy: [f32; 3],
    pub temperature: i16,
}

/// `unitree_hg::msg::dds_::MotorState_`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotorState {
    pub mode: u8,
    pub q: f32,
    pub dq: f32,
    pub ddq: f32,
    pub tau_est: f32,
    /// Surface and winding temperature.
    pub temperature: [i16; 2],
    /// Terminal voltage [V].
    pub vol: f32,
    pub sensor: [u32; 2],
    pub motorstate: u32,
    pub reserve: [u32; 4],
}

/// `unitree_hg::msg::dds_::LowState_`.
#[derive(Clone, Debug, PartialEq)]
pub struct LowState {
    pub version: [u32; 2],
    pub mode_pr: u8,
    pub mode_machine: u8,
    /// Milliseconds, incremented by the robot.
    pub tick: u32,
    pub imu_state: ImuState,
    pub motor_state: [MotorState; NUM_SLOTS],
    pub wireless_remote: [u8; 40],
    pub reserve: [u32; 4],
    pub crc: u32,
}

impl Default for LowState {
    fn default() -> Self {
        LowState {
            version: [0; 2],
            mode_pr: 0,
            mode_machine: 0,
            tick: 0,
            imu_state: ImuState::default(),
            motor_state: [MotorState::default(); NUM_SLOTS],
            wireless_remote: [0; 40],
            reserve: [0; 4],
            crc: 0,
        }
    }
}
