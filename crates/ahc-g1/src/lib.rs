//! Unitree G1 low-level bridge (DDS), deployment state machine and safety checks.
