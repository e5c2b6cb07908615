//! Indices into MuJoCo's arrays, resolved once from the compiled model by name, so the step loop
//! never looks a name up (MuJoCo name look-ups allocate).

use mujoco_rs::prelude::*;

use crate::error::SimError;
use crate::model::{GROUND_GEOM, TERRAIN_GEOM};
use crate::robot::{self, NUM_JOINTS, names};

/// Where each named part of the G1 sits in the compiled model.
#[derive(Clone, Debug)]
pub struct Layout {
    /// `qpos` address of each joint, paper order.
    pub qpos_adr: [usize; NUM_JOINTS],
    /// `qvel` address of each joint, paper order.
    pub dof_adr: [usize; NUM_JOINTS],
    /// Actuator id of each joint, paper order.
    pub actuator: [usize; NUM_JOINTS],
    /// Joint ranges [rad], paper order, read from the model.
    pub range: [[f64; 2]; NUM_JOINTS],
    /// Body id of the pelvis (the floating base).
    pub pelvis: usize,
    /// Whether the pelvis has its free joint (`qpos[0..7]`, `qvel[0..6]`); false for a fixed base.
    pub free_base: bool,
    /// Body ids of the feet, left then right.
    pub feet: [usize; 2],
    /// Body ids of the thighs, left then right.
    pub thighs: [usize; 2],
    /// Site ids under the soles, left then right.
    pub foot_sites: [usize; 2],
    /// Geom id of the head sphere.
    pub head_geom: usize,
    /// Geom ids of the 14 sole capsules.
    pub foot_geoms: Vec<usize>,
    /// Geom ids of the ground: the plane, the plane and the height field standing on it, or a
    /// height field alone (see `model::add_ground`).
    pub ground_geoms: Vec<usize>,
    /// Body of each geom (copy of `geom_bodyid`).
    pub geom_body: Vec<usize>,
    /// Number of bodies (world included).
    pub nbody: usize,
    /// Body names, by id.
    pub body_names: Vec<String>,
    /// Total robot mass [kg].
    pub mass: f64,
}

fn find(model: &MjModel, kind: MjtObjBase, name: &str) -> Result<usize, SimError> {
    model.name_to_id(kind, name).ok_or(SimError::Build {
        step: "resolve layout",
        reason: format!("the compiled model has no {kind:?} '{name}'"),
    })
}

impl Layout {
    pub fn resolve(model: &MjModel) -> Result<Self, SimError> {
        let mut qpos_adr = [0; NUM_JOINTS];
        let mut dof_adr = [0; NUM_JOINTS];
        let mut actuator = [0; NUM_JOINTS];
        let mut range = [[0.0; 2]; NUM_JOINTS];
        for (i, joint) in robot::JOINTS.iter().enumerate() {
            let id = find(model, MjtObjBase::mjOBJ_JOINT, joint.name)?;
            qpos_adr[i] = model.jnt_qposadr()[id] as usize;
            dof_adr[i] = model.jnt_dofadr()[id] as usize;
            range[i] = model.jnt_range()[id];
            let act_name = format!("{}_motor", joint.name.trim_end_matches("_joint"));
            actuator[i] = find(model, MjtObjBase::mjOBJ_ACTUATOR, &act_name)?;
        }
        let nbody = model.ffi().nbody as usize;
        let body_names = (0..nbody)
            .map(|b| {
                model
                    .id_to_name(MjtObjBase::mjOBJ_BODY, b)
                    .unwrap_or("")
                    .to_string()
            })
            .collect();
        Ok(Self {
            qpos_adr,
            dof_adr,
            actuator,
            range,
            pelvis: find(model, MjtObjBase::mjOBJ_BODY, names::PELVIS)?,
            free_base: model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, crate::model::FREE_JOINT)
                .is_some(),
            feet: [
                find(model, MjtObjBase::mjOBJ_BODY, names::FEET[0])?,
                find(model, MjtObjBase::mjOBJ_BODY, names::FEET[1])?,
            ],
            thighs: [
                find(model, MjtObjBase::mjOBJ_BODY, names::THIGHS[0])?,
                find(model, MjtObjBase::mjOBJ_BODY, names::THIGHS[1])?,
            ],
            foot_sites: [
                find(model, MjtObjBase::mjOBJ_SITE, names::FOOT_SITES[0])?,
                find(model, MjtObjBase::mjOBJ_SITE, names::FOOT_SITES[1])?,
            ],
            head_geom: find(model, MjtObjBase::mjOBJ_GEOM, names::HEAD_GEOM)?,
            ground_geoms: std::iter::once(find(model, MjtObjBase::mjOBJ_GEOM, GROUND_GEOM)?)
                .chain(find(model, MjtObjBase::mjOBJ_GEOM, TERRAIN_GEOM).ok())
                .collect(),
            foot_geoms: (0..model.ffi().ngeom as usize)
                .filter(|&g| {
                    model
                        .id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                        .is_some_and(crate::model::is_foot_geom)
                })
                .collect(),
            geom_body: model.geom_bodyid().iter().map(|b| *b as usize).collect(),
            nbody,
            body_names,
            mass: model.body_mass().iter().sum(),
        })
    }

    /// Whether a contact between geoms `geom1` and `geom2` touches the world body (the plane
    /// or height field): a ground contact, not one of the robot with itself.
    pub fn touches_ground(&self, geom1: i32, geom2: i32) -> bool {
        [geom1, geom2]
            .iter()
            .any(|&g| g >= 0 && self.geom_body[g as usize] == 0)
    }

    /// Body id by name (slow: for set-up code, not the step loop).
    pub fn body(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|n| n == name)
    }
}
