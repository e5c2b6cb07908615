//! Unitree G1 low-level bridge: the `unitree_hg` LowCmd / LowState messages, their XCDR1 wire
//! form and Unitree's CRC, a DDS transport (RustDDS) to `rt/lowcmd` / `rt/lowstate`, and the
//! deployment runtime: a pure state machine (ZeroTorque -> MoveToDefault -> Hold -> Run ->
//! Damping) with its safety checks, driven by a 500 Hz command loop and a 50 Hz policy loop.
//!
//! ```text
//! robot (Cyclone DDS) --rt/lowstate--> transport --> safety::accept_state --> Controller
//!                                                         policy loop (50 Hz) <--+--> Policy::act
//! robot <--rt/lowcmd-- transport <-- Controller::tick (500 Hz, safe targets, CRC)
//! ```
//!
//! Motor indices are the robot's 29-motor order ([`motors`]); the policy gets and returns all
//! 29 and the caller fills the held waist / wrist joints with their hold pose.

pub mod cdr;
pub mod codec;
pub mod config;
pub mod controller;
pub mod crc;
pub mod log;
pub mod motors;
pub mod msg;
pub mod policy;
pub mod runner;
pub mod safety;
pub mod signals;
pub mod transport;

pub use config::{ConfigError, G1Config};
pub use controller::{Controller, Mode, Transition};
pub use msg::{ImuState, LowCmd, LowState, MotorCmd, MotorState};
pub use policy::{Policy, RobotObservation};
pub use runner::{Control, RunReport, run, spawn_stdin_keys};
pub use signals::stop_on_signals;
pub use transport::{Transport, TransportError};
