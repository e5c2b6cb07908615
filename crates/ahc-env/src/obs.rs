//! The privileged observation (teachers and critics only), `[f32; 51]`: friction 1, Kp scale
//! 20, Kd scale 20, payload [kg] 1, CoM shift [m] 3 (the paper's four), then base linear
//! velocity (base frame, x2) 3, base height above the terrain [m] 1, foot contacts 2.
//!
//! The proprioception (69 values, the policy's input on the robot too) is defined in
//! `ahc_robot::proprio` and re-exported here, so training and deployment share one definition.

pub use ahc_robot::proprio::{
    ObsNoise, ObsScales, PROPRIO_DIM, PROPRIO_LAYOUT, last_action_slots, slice_start, write_proprio,
};
use ahc_sim::{NUM_JOINTS, RobotState};

/// Length of the privileged observation.
pub const PRIVILEGED_DIM: usize = 1 + 2 * NUM_JOINTS + 1 + 3 + 3 + 1 + 2;

/// The named slices of the privileged observation.
pub const PRIVILEGED_LAYOUT: [(&str, usize); 8] = [
    ("friction", 1),
    ("kp_scale", 20),
    ("kd_scale", 20),
    ("payload", 1),
    ("com_shift", 3),
    ("base_lin_vel", 3),
    ("base_height", 1),
    ("foot_contact", 2),
];

/// The privileged slices by their start ([`PRIVILEGED_LAYOUT`], at compile time).
const FRICTION: usize = slice_start(&PRIVILEGED_LAYOUT, "friction");
const KP_SCALE: usize = slice_start(&PRIVILEGED_LAYOUT, "kp_scale");
const KD_SCALE: usize = slice_start(&PRIVILEGED_LAYOUT, "kd_scale");
const PAYLOAD: usize = slice_start(&PRIVILEGED_LAYOUT, "payload");
const COM_SHIFT: usize = slice_start(&PRIVILEGED_LAYOUT, "com_shift");
const BASE_LIN_VEL: usize = slice_start(&PRIVILEGED_LAYOUT, "base_lin_vel");
const BASE_HEIGHT: usize = slice_start(&PRIVILEGED_LAYOUT, "base_height");
const FOOT_CONTACT: usize = slice_start(&PRIVILEGED_LAYOUT, "foot_contact");

/// The least std [in the slice's unit] a teacher's normalizer divides each privileged value by:
/// for the randomized parameters (friction, Kp and Kd scales, payload, CoM shift) the std of a
/// uniform draw over the configured range, `(hi - lo) / sqrt(12)` (whether the term is on or
/// not, as an evaluation may switch it on); 0 for the rest. Why: a run whose randomization
/// curriculum starts at the nominal robot sees these values constant, its running std stays
/// ~0, and once the range widens a 5 % gain change reads as 5 standard units (the clip): the
/// recovery teacher trained at level 0 fell from 0.31 to 0.02 under per-joint Kd x 0.8-1.25,
/// and kept 0.36 when handed the nominal values instead (docs/results, session 24).
pub fn privileged_std_floor(
    r: &crate::randomization::RandomizationConfig,
) -> [f64; PRIVILEGED_DIM] {
    let std = |u: &crate::randomization::Uniform| (u.range[1] - u.range[0]).abs() / 12f64.sqrt();
    let mut out = [0.0; PRIVILEGED_DIM];
    let mut at = 0;
    for (name, n) in PRIVILEGED_LAYOUT {
        let floor = match name {
            "friction" => std(&r.friction),
            "kp_scale" => std(&r.kp),
            "kd_scale" => std(&r.kd),
            "payload" => std(&r.payload),
            "com_shift" => std(&r.com_offset),
            _ => 0.0,
        };
        out[at..at + n].fill(floor);
        at += n;
    }
    out
}

/// What the privileged observation reports about the episode's randomization.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrivilegedInfo {
    pub friction: f64,
    pub kp_scale: [f64; NUM_JOINTS],
    pub kd_scale: [f64; NUM_JOINTS],
    pub payload: f64,
    pub com_shift: [f64; 3],
}

/// Writes the privileged observation (see the module doc for the layout).
pub fn write_privileged(
    s: &RobotState,
    info: &PrivilegedInfo,
    base_height: f64,
    contact: [bool; 2],
    scales: &ObsScales,
    out: &mut [f32],
) {
    debug_assert_eq!(out.len(), PRIVILEGED_DIM);
    out[FRICTION] = info.friction as f32;
    for i in 0..NUM_JOINTS {
        out[KP_SCALE + i] = info.kp_scale[i] as f32;
        out[KD_SCALE + i] = info.kd_scale[i] as f32;
    }
    out[PAYLOAD] = info.payload as f32;
    for k in 0..3 {
        out[COM_SHIFT + k] = info.com_shift[k] as f32;
        out[BASE_LIN_VEL + k] = (s.base_lin_vel[k] * scales.lin_vel) as f32;
    }
    out[BASE_HEIGHT] = base_height as f32;
    out[FOOT_CONTACT] = f32::from(u8::from(contact[0]));
    out[FOOT_CONTACT + 1] = f32::from(u8::from(contact[1]));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn privileged_floors_are_the_ranges_stds() {
        let r = crate::randomization::RandomizationConfig::default();
        let f = privileged_std_floor(&r);
        // Kp and Kd x 0.8-1.25: 0.45 / sqrt(12); friction 0.1-1.0; payload -2..5 kg; CoM +-3 cm.
        assert!((f[1] - 0.129_904).abs() < 1e-6 && f[1..41].iter().all(|v| *v == f[1]));
        assert!((f[0] - 0.259_808).abs() < 1e-6, "{}", f[0]);
        assert!((f[41] - 2.020_726).abs() < 1e-6, "{}", f[41]);
        assert!((f[42] - 0.017_321).abs() < 1e-6 && f[44] == f[42]);
        assert!(
            f[45..].iter().all(|v| *v == 0.0),
            "no floor past the CoM shift"
        );
    }

    #[test]
    fn privileged_slices_start_where_the_table_says() {
        assert_eq!([FRICTION, KP_SCALE, KD_SCALE, PAYLOAD], [0, 1, 21, 41]);
        assert_eq!(
            [COM_SHIFT, BASE_LIN_VEL, BASE_HEIGHT, FOOT_CONTACT],
            [42, 45, 48, 49]
        );
    }

    #[test]
    fn the_privileged_layout_adds_up() {
        assert_eq!(
            PRIVILEGED_LAYOUT.iter().map(|(_, n)| n).sum::<usize>(),
            PRIVILEGED_DIM
        );
    }
}
