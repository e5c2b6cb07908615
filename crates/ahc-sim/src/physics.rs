//! Physical parameters randomized per episode that live in the model (friction, base CoM,
//! payload, link masses): applied to a copy of the shared model, which the env then
//! owns. Gains, motor strength, actuation offset and action delay live in the PD controller and
//! need no copy (see `pd.rs`, `robot_sim.rs`).
//!
//! Restitution does not live in the model: MuJoCo contacts are springs-dampers (`solref =
//! [timeconst, dampratio]`); a coefficient of restitution `e` maps to the damping ratio of a
//! damped oscillator that keeps a fraction `e` of its speed over a bounce: `zeta = -ln e /
//! sqrt(pi^2 + ln^2 e)` (e -> 0 gives zeta = 1, critical damping, MuJoCo's default). The ratio
//! is floored at [`MIN_DAMPING_RATIO`]: a nearly undamped contact spring blows up at dt 0.005
//! (measured: with e up to 1, random actions diverged 18 episodes in 4800 steps; none with the
//! floor), so restitutions above about 0.44 all map to the floor. The env's `RobotSim` gives
//! that ratio to the ground contacts faster than `SimConfig::bounce_threshold` only, as PhysX
//! applies restitution above its bounce threshold (`RobotSim::set_restitution`); a damping
//! ratio set on the geoms would make every contact underdamped, a standing foot's included.
//! MuJoCo's soft contacts cannot bounce elastically; treat this term as "contact damping
//! randomization" when comparing with PhysX's restitution.

use mujoco_rs::prelude::*;

use crate::error::SimError;
use crate::layout::Layout;

/// Model-side parameters of one episode.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhysicsParams {
    /// Sliding friction of the soles and the ground.
    pub friction: f64,
    /// Coefficient of restitution of the ground contacts, in [0, 1): not applied to the model
    /// (see the module doc; the env hands it to `RobotSim::set_restitution`).
    pub restitution: f64,
    /// Offset of the pelvis centre of mass [m], base frame.
    pub com_offset: [f64; 3],
    /// Mass added to the pelvis [kg] (negative removes).
    pub payload: f64,
    /// Scale of each body's mass and inertia, by body id (1 = nominal; index 0, the world, unused).
    pub link_mass_scale: Vec<f64>,
}

impl PhysicsParams {
    /// The model as built.
    pub fn nominal(layout: &Layout, friction: f64) -> Self {
        Self {
            friction,
            restitution: 0.0,
            com_offset: [0.0; 3],
            payload: 0.0,
            link_mass_scale: vec![1.0; layout.nbody],
        }
    }
}

/// The lowest contact damping ratio used (see the module doc).
pub const MIN_DAMPING_RATIO: f64 = 0.25;

/// Damping ratio for a coefficient of restitution (see the module doc).
pub fn damping_ratio(restitution: f64) -> f64 {
    if restitution <= 1e-6 {
        return 1.0;
    }
    let l = restitution.min(0.99).ln();
    (-l / (std::f64::consts::PI.powi(2) + l * l).sqrt()).max(MIN_DAMPING_RATIO)
}

/// A copy of `base` with `p` applied.
pub fn apply(base: &MjModel, layout: &Layout, p: &PhysicsParams) -> Result<MjModel, SimError> {
    if p.link_mass_scale.len() != layout.nbody {
        return Err(SimError::Argument(format!(
            "link_mass_scale has {} entries for {} bodies",
            p.link_mass_scale.len(),
            layout.nbody
        )));
    }
    let mut m = base.clone();
    for &g in layout.foot_geoms.iter().chain(&layout.ground_geoms) {
        m.geom_friction_mut()[g][0] = p.friction;
    }
    for b in 1..layout.nbody {
        let s = p.link_mass_scale[b];
        m.body_mass_mut()[b] *= s;
        for k in 0..3 {
            m.body_inertia_mut()[b][k] *= s;
        }
    }
    let pelvis = layout.pelvis;
    let mass = m.body_mass()[pelvis];
    if mass + p.payload <= 0.1 {
        return Err(SimError::Argument(format!(
            "payload {} kg leaves the pelvis without mass",
            p.payload
        )));
    }
    // A payload scales the pelvis inertia with its mass (a point mass at the CoM would add none;
    // scaling keeps the ratio of inertia to mass).
    let k = (mass + p.payload) / mass;
    m.body_mass_mut()[pelvis] = mass + p.payload;
    for i in 0..3 {
        m.body_inertia_mut()[pelvis][i] *= k;
        m.body_ipos_mut()[pelvis][i] += p.com_offset[i];
    }
    Ok(m)
}
