//! Builds the paper's 20-DoF G1 from mjlab's 29-DoF `g1.xml` through MuJoCo's MjSpec editing API.
//!
//! Steps (each named in errors): load the XML; delete the `<exclude>` pairs that name locked
//! bodies; delete the waist and wrist joints; discard visual geoms and meshes; fuse the now static
//! bodies into their parents; set mjlab's collision set-up (sole capsules condim 3, priority 1,
//! the configured friction; other collision geoms condim 1); add the ground (a plane, a height
//! field standing on the plane, or a height field with pits alone: see `add_ground`); add one
//! `<motor>` per joint with its control range at the motor's effort limit (torques come from
//! the PD law in Rust, see `pd.rs`); set armature, time step and solver.

use std::sync::Arc;

use ahc_terrain::HeightField;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::{MjsGeom, MjtBuiltin, MjtLimited, SpecItem};

use crate::config::{Collisions, SimConfig};
use crate::error::SimError;
use crate::layout::Layout;
use crate::paths;
use crate::robot::{self, JOINTS, LOCKED_BODIES, LOCKED_JOINTS};

/// What the robot stands on.
#[derive(Clone, Copy, Debug)]
pub enum Ground<'a> {
    /// An infinite plane at z = 0.
    Plane,
    /// A height field (the training grid or the evaluation patches).
    Terrain(&'a HeightField),
}

/// Name of the G1's free joint in mjlab's file.
pub const FREE_JOINT: &str = "floating_base_joint";
/// Name of the ground geom: the plane, or the height field of a field with pits.
pub const GROUND_GEOM: &str = "ground";
/// Name of the height-field geom of a field without pits, which stands on the plane.
pub const TERRAIN_GEOM: &str = "terrain";
/// Name of the height-field asset.
pub const TERRAIN_HFIELD: &str = "terrain";
/// Thickness of the height field's base below its lowest point [m].
const HFIELD_BASE: f64 = 1.0;
/// How far a field on the plane has its flat (height 0) vertices sunk below the plane [m]: more
/// than a foot or a hand presses into the plane (5 mm standing, measured), so the plane alone
/// carries the robot on flat ground.
pub const FLAT_SINK: f64 = 0.02;

/// The compiled model and the indices resolved from it.
#[derive(Clone)]
pub struct G1Model {
    pub model: Arc<MjModel>,
    pub layout: Arc<Layout>,
}

fn build_err(step: &'static str) -> impl Fn(MjEditError) -> SimError {
    move |e| SimError::Build {
        step,
        reason: e.to_string(),
    }
}

/// Builds and compiles the 20-DoF G1 on `ground` with the rates and gains of `cfg`.
pub fn build_g1(cfg: &SimConfig, ground: Ground<'_>) -> Result<G1Model, SimError> {
    build(cfg, ground, false)
}

/// The same G1 with mjlab's visual meshes kept (group 2, no contacts, no mass), for rendering
/// only: its joints, bodies and `qpos` layout are those of [`build_g1`]'s model, so a state of
/// the lean training model can be drawn on it (copy `qpos`, run the kinematics).
pub fn build_g1_visual(cfg: &SimConfig, ground: Ground<'_>) -> Result<G1Model, SimError> {
    build(cfg, ground, true)
}

fn build(cfg: &SimConfig, ground: Ground<'_>, visual: bool) -> Result<G1Model, SimError> {
    cfg.validate()?;
    let path = if cfg.model_path.as_os_str().is_empty() {
        paths::default_g1_xml()
    } else {
        cfg.model_path.clone()
    };
    if !path.is_file() {
        return Err(SimError::ModelNotFound { path });
    }
    let mut spec = MjSpec::from_xml(&path).map_err(|e| SimError::ModelInvalid {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    for name in JOINTS
        .iter()
        .map(|j| j.name)
        .chain(LOCKED_JOINTS)
        .chain(LOCKED_BODIES.iter().copied())
    {
        let found = spec.joint(name).is_some() || spec.body(name).is_some();
        if !found {
            return Err(SimError::ModelInvalid {
                path,
                reason: format!("it has no joint or body '{name}'"),
            });
        }
    }

    delete_locked(&mut spec)?;
    if !visual {
        spec.discard_visual()
            .map_err(build_err("discard visual geoms"))?;
    }
    if cfg.fixed_base {
        let base = spec.joint_mut(FREE_JOINT).ok_or(SimError::Build {
            step: "fix the base",
            reason: format!("no joint '{FREE_JOINT}'"),
        })?;
        // SAFETY: the free joint is deleted once and its handle not used afterwards.
        unsafe { base.delete() }.map_err(build_err("fix the base"))?;
        // The pelvis is 0.793 m above the world origin in mjlab's file; lift it to the
        // standing height so a grounded foot does not collide with the plane.
        if let Some(pelvis) = spec.body_mut(robot::names::PELVIS) {
            pelvis.pos_mut()[2] = cfg.standing_height + 0.2;
        }
    } else {
        spec.fuse_static()
            .map_err(build_err("fuse static bodies"))?;
    }
    set_collisions(&mut spec, cfg);
    add_ground(&mut spec, ground);
    if visual {
        add_scenery(&mut spec)?;
    }
    add_motors(&mut spec, cfg)?;
    set_options(&mut spec, cfg);

    let mut model = spec.compile().map_err(build_err("compile"))?;
    if visual {
        // A lit scene: MuJoCo's headlight (at the camera) brighter than its default 0.1 / 0.4.
        let h = &mut model.vis_mut().headlight;
        h.ambient = [0.35; 3];
        h.diffuse = [0.55; 3];
        h.specular = [0.2; 3];
    }
    let layout = Layout::resolve(&model)?;
    Ok(G1Model {
        model: Arc::new(model),
        layout: Arc::new(layout),
    })
}

/// Deletes the `<exclude>` pairs that name locked bodies, then the locked joints.
fn delete_locked(spec: &mut MjSpec) -> Result<(), SimError> {
    loop {
        let mut deleted = false;
        for exclude in spec.exclude_iter_mut() {
            let names_locked = LOCKED_BODIES.contains(&exclude.bodyname1())
                || LOCKED_BODIES.contains(&exclude.bodyname2());
            if names_locked {
                // SAFETY: the element is deleted once, and the iterator is dropped right after
                // (we break out and restart the scan).
                unsafe { exclude.delete() }.map_err(build_err("delete exclude pairs"))?;
                deleted = true;
                break;
            }
        }
        if !deleted {
            break;
        }
    }
    for name in LOCKED_JOINTS {
        let joint = spec.joint_mut(name).ok_or(SimError::Build {
            step: "delete locked joints",
            reason: format!("no joint '{name}'"),
        })?;
        // SAFETY: each locked joint is deleted once and its handle is not used afterwards.
        unsafe { joint.delete() }.map_err(build_err("delete locked joints"))?;
    }
    Ok(())
}

/// Whether a geom is one of the 14 sole capsules (`left_foot1_collision` ...).
pub fn is_foot_geom(name: &str) -> bool {
    robot::names::FOOT_GEOM_PREFIXES
        .iter()
        .any(|p| name.starts_with(p) && name.ends_with("_collision"))
}

/// mjlab's collision set-ups: soles condim 3 with priority over the ground and the configured
/// friction; everything else condim 1 (or no collision at all for `FeetOnly`).
fn set_collisions(spec: &mut MjSpec, cfg: &SimConfig) {
    for geom in spec.geom_iter_mut() {
        let name = geom.name().to_string();
        if is_foot_geom(&name) {
            geom.set_condim(3);
            geom.set_priority(1);
            geom.friction_mut()[0] = cfg.foot_friction;
            geom.set_contype(if cfg.collisions == Collisions::Full {
                1
            } else {
                0
            });
            geom.set_conaffinity(1);
        } else if name.ends_with("_collision") {
            geom.set_condim(1);
            match cfg.collisions {
                Collisions::Full => {
                    geom.set_contype(1);
                    geom.set_conaffinity(1);
                }
                Collisions::FullWithoutSelf => {
                    geom.set_contype(0);
                    geom.set_conaffinity(1);
                }
                Collisions::FeetOnly => {
                    geom.set_contype(0);
                    geom.set_conaffinity(0);
                }
            }
        }
    }
}

/// Name of the ground's checker material in the visual model.
pub const GROUND_MATERIAL: &str = "ground_checker";

/// What the visual model adds around the robot: a sky gradient and a 1 m checker on the
/// ground (plane or height field), so motion and terrain show in a video.
/// The visual copy's camera that follows the robot (`trackcom` on the pelvis) from the
/// renderer's default view: 2.4 m away, azimuth 135 deg (front right), elevation -15 deg. In
/// MuJoCo's viewer `]` switches to it.
pub const FOLLOW_CAMERA: &str = "follow";

fn add_follow_camera(spec: &mut MjSpec) -> Result<(), SimError> {
    use crate::math::{quat_from_axis_angle, quat_mul};
    let (d, az, el) = (2.4f64, 135f64.to_radians(), (-15f64).to_radians());
    let forward = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
    // MuJoCo's camera looks along its -z with +y up: a quarter turn about x looks along +y,
    // tilted by the elevation, then turned about z to the azimuth.
    let tilt = quat_from_axis_angle([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2 + el);
    let turn = quat_from_axis_angle([0.0, 0.0, 1.0], az - std::f64::consts::FRAC_PI_2);
    let pelvis = spec.body_mut(robot::names::PELVIS).ok_or(SimError::Build {
        step: "add the follow camera",
        reason: format!("no body '{}'", robot::names::PELVIS),
    })?;
    pelvis
        .add_camera()
        .with_name(FOLLOW_CAMERA)
        .with_mode(MjtCamLight::mjCAMLIGHT_TRACKCOM)
        .with_pos([-d * forward[0], -d * forward[1], -d * forward[2] - 0.1])
        .with_quat(quat_mul(&turn, &tilt));
    Ok(())
}

fn add_scenery(spec: &mut MjSpec) -> Result<(), SimError> {
    add_follow_camera(spec)?;
    spec.add_texture()
        .with_name("sky")
        .with_type(MjtTexture::mjTEXTURE_SKYBOX)
        .with_builtin(MjtBuiltin::mjBUILTIN_GRADIENT)
        .with_rgb1([0.62, 0.74, 0.86])
        .with_rgb2([0.12, 0.16, 0.22])
        .with_width(512)
        .with_height(3072);
    spec.add_texture()
        .with_name(GROUND_MATERIAL)
        .with_type(MjtTexture::mjTEXTURE_2D)
        .with_builtin(MjtBuiltin::mjBUILTIN_CHECKER)
        .with_rgb1([0.36, 0.40, 0.44])
        .with_rgb2([0.26, 0.29, 0.33])
        .with_width(256)
        .with_height(256);
    let mat = spec
        .add_material()
        .with_name(GROUND_MATERIAL)
        .with_texrepeat([0.5, 0.5])
        .with_texuniform(true);
    mat.set_texture(MjtTextureRoleBase::mjTEXROLE_RGB, GROUND_MATERIAL);
    let ground = spec.geom_mut(GROUND_GEOM).ok_or(SimError::Build {
        step: "add scenery",
        reason: format!("no geom '{GROUND_GEOM}'"),
    })?;
    ground.set_material(GROUND_MATERIAL);
    if let Some(terrain) = spec.geom_mut(TERRAIN_GEOM) {
        terrain.set_material(GROUND_MATERIAL);
    }
    Ok(())
}

fn ground_geom_common(geom: &mut MjsGeom) {
    geom.set_contype(1);
    geom.set_conaffinity(1);
    geom.set_condim(3);
    geom.friction_mut()[0] = 1.0;
}

fn add_ground(spec: &mut MjSpec, ground: Ground<'_>) {
    let field = match ground {
        Ground::Plane => {
            add_plane(spec);
            return;
        }
        Ground::Terrain(field) => field,
    };
    // MuJoCo collides a height field as a union of prisms: on flat ground it reports two to five
    // times a plane's contacts, a fifth to a half of them with normals ~10 degrees off vertical,
    // more the finer the cells (`examples/ground_compare.rs`); a recovery policy trained on the
    // plane succeeds half as often on a flat field. A field without pits (no vertex below 0)
    // therefore stands on a plane at z = 0 with its flat vertices sunk `FLAT_SINK` below it:
    // the plane carries every contact on flat ground, the field those on its raised features.
    // A field with pits (the training grid's down-slopes) stays a height field alone.
    let on_plane = field.min_max().0 >= 0.0;
    if on_plane {
        add_plane(spec);
    }
    let heights: Vec<f64> = field
        .heights
        .iter()
        .map(|&h| {
            if on_plane && h <= 0.0 {
                -FLAT_SINK
            } else {
                f64::from(h)
            }
        })
        .collect();
    // MuJoCo normalizes elevation data to [0, 1] and scales it by size[2]; we hand it normalized
    // data and place the geom at the lowest point.
    let lo = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let range = (hi - lo).max(1e-3);
    let data: Vec<f32> = heights.iter().map(|h| ((h - lo) / range) as f32).collect();
    let half_x = 0.5 * f64::from(field.cell) * (field.nx - 1) as f64;
    let half_y = 0.5 * f64::from(field.cell) * (field.ny - 1) as f64;
    let hfield = spec.add_hfield();
    hfield.set_name(TERRAIN_HFIELD).expect("unique hfield name");
    hfield.set_nrow(field.ny as i32);
    hfield.set_ncol(field.nx as i32);
    *hfield.size_mut() = [half_x, half_y, range, HFIELD_BASE];
    hfield.set_userdata(&data);
    let geom = spec.world_body_mut().add_geom();
    let name = if on_plane { TERRAIN_GEOM } else { GROUND_GEOM };
    geom.set_name(name).expect("unique ground name");
    geom.set_type(MjtGeomBase::mjGEOM_HFIELD);
    geom.set_hfieldname(TERRAIN_HFIELD);
    *geom.pos_mut() = [
        f64::from(field.origin[0]) + half_x,
        f64::from(field.origin[1]) + half_y,
        lo,
    ];
    ground_geom_common(geom);
}

/// MuJoCo's infinite plane at z = 0, named [`GROUND_GEOM`].
fn add_plane(spec: &mut MjSpec) {
    let geom = spec.world_body_mut().add_geom();
    geom.set_name(GROUND_GEOM).expect("unique ground name");
    geom.set_type(MjtGeomBase::mjGEOM_PLANE);
    *geom.size_mut() = [0.0, 0.0, 0.05];
    ground_geom_common(geom);
}

/// One torque motor per joint, control range = effort limit; armature from the motor specs.
fn add_motors(spec: &mut MjSpec, cfg: &SimConfig) -> Result<(), SimError> {
    for joint in JOINTS {
        let j = spec.joint_mut(joint.name).ok_or(SimError::Build {
            step: "add motors",
            reason: format!("no joint '{}'", joint.name),
        })?;
        if cfg.armature {
            j.set_armature(joint.motor.armature);
        }
        if cfg.implicit_damping {
            j.damping_mut()[0] = cfg.gains.of(joint.group).kd;
        }
        let act = spec.add_actuator();
        act.set_name(&format!("{}_motor", joint.name.trim_end_matches("_joint")))
            .map_err(build_err("add motors"))?;
        act.set_to_motor();
        act.set_trntype(MjtTrn::mjTRN_JOINT);
        act.set_target(joint.name);
        // The PD torque is clamped at the effort limit in Rust; the range records the limit.
        // With implicit damping the control also carries the damping that the joint's passive
        // damper takes back out, so it may exceed the limit: the range is then not enforced.
        let limited = if cfg.implicit_damping {
            MjtLimited::mjLIMITED_FALSE
        } else {
            MjtLimited::mjLIMITED_TRUE
        };
        act.set_ctrllimited(limited);
        *act.ctrlrange_mut() = [-joint.motor.effort, joint.motor.effort];
    }
    Ok(())
}

fn set_options(spec: &mut MjSpec, cfg: &SimConfig) {
    let opt = spec.option_mut();
    opt.timestep = cfg.dt;
    opt.integrator = MjtIntegrator::mjINT_IMPLICITFAST as i32;
    opt.iterations = cfg.solver_iterations;
    opt.ls_iterations = cfg.ls_iterations;
}
