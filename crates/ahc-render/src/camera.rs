//! The viewpoint: a free camera that looks at a target (a body's position, followed each frame,
//! or a fixed point) from `distance` \[m\] at `azimuth` and `elevation` \[deg\].
//!
//! MuJoCo's convention: the camera looks along `(cos el cos az, cos el sin az, sin el)`, so
//! azimuth 0 looks along +x, 90 along +y; a negative elevation looks down. The camera sits at
//! `lookat - distance * forward`, where `lookat = target + offset` (world frame \[m\]).

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::error::{RenderError, Result};

/// What the camera looks at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A body's origin (`xpos`), followed in all three axes.
    Body(usize),
    /// A body's x and y, at a fixed height `z` \[m\] (the view does not dip when the robot falls).
    BodyXy { body: usize, z: f64 },
    /// A fixed point in the world frame \[m\].
    Point([f64; 3]),
}

/// A tracking (or fixed) free camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub target: Target,
    /// Added to the target's position \[m\] (e.g. to aim below the pelvis).
    pub offset: [f64; 3],
    /// Distance from the look-at point \[m\], > 0.
    pub distance: f64,
    /// Horizontal angle \[deg\]: 0 looks along +x, 90 along +y.
    pub azimuth: f64,
    /// Vertical angle \[deg\] in [-90, 90]; negative looks down.
    pub elevation: f64,
}

/// Default distance \[m\]: the standing G1 (1.3 m) fills about two thirds of the image height.
pub const DEFAULT_DISTANCE: f64 = 2.4;
/// Default azimuth \[deg\]: from the front right of a robot that faces +x.
pub const DEFAULT_AZIMUTH: f64 = 135.0;
/// Default elevation \[deg\].
pub const DEFAULT_ELEVATION: f64 = -15.0;
/// Default offset from a tracked pelvis \[m\]: aims near the middle of the standing robot.
pub const DEFAULT_OFFSET: [f64; 3] = [0.0, 0.0, -0.1];

impl Camera {
    /// Follows body `body` (all three axes) from the default distance and angles.
    pub fn tracking(body: usize) -> Self {
        Self {
            target: Target::Body(body),
            offset: DEFAULT_OFFSET,
            distance: DEFAULT_DISTANCE,
            azimuth: DEFAULT_AZIMUTH,
            elevation: DEFAULT_ELEVATION,
        }
    }

    /// Follows the body named `name` in `model`.
    pub fn tracking_named(model: &MjModel, name: &str) -> Result<Self> {
        let id = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, name)
            .ok_or_else(|| RenderError::UnknownBody {
                name: name.to_string(),
            })?;
        Ok(Self::tracking(id))
    }

    /// Looks at the fixed world point `point` \[m\] from the default distance and angles.
    pub fn fixed(point: [f64; 3]) -> Self {
        Self {
            target: Target::Point(point),
            offset: [0.0; 3],
            distance: DEFAULT_DISTANCE,
            azimuth: DEFAULT_AZIMUTH,
            elevation: DEFAULT_ELEVATION,
        }
    }

    pub fn with_distance(mut self, distance: f64) -> Self {
        self.distance = distance;
        self
    }

    /// Sets azimuth and elevation \[deg\].
    pub fn with_angles(mut self, azimuth: f64, elevation: f64) -> Self {
        self.azimuth = azimuth;
        self.elevation = elevation;
        self
    }

    pub fn with_offset(mut self, offset: [f64; 3]) -> Self {
        self.offset = offset;
        self
    }

    /// Checks distance and angles.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, expected| {
            Err(RenderError::BadCamera {
                field,
                value,
                expected,
            })
        };
        if !(self.distance.is_finite() && self.distance > 0.0) {
            return bad("distance", self.distance, "a finite distance > 0 m");
        }
        if !self.azimuth.is_finite() {
            return bad("azimuth", self.azimuth, "finite degrees");
        }
        if !(self.elevation.is_finite() && (-90.0..=90.0).contains(&self.elevation)) {
            return bad("elevation", self.elevation, "degrees in [-90, 90]");
        }
        for v in self.offset {
            if !v.is_finite() {
                return bad("offset", v, "finite metres");
            }
        }
        Ok(())
    }

    /// The world point \[m\] the camera looks at, given the kinematics in `data`.
    pub fn lookat<M: ModelType>(&self, data: &MjData<M>) -> Result<[f64; 3]> {
        let nbody = data.model().ffi().nbody as usize;
        let body_pos = |id: usize| {
            data.xpos()
                .get(id)
                .copied()
                .ok_or(RenderError::BodyOutOfRange { id, nbody })
        };
        let base = match self.target {
            Target::Body(id) => body_pos(id)?,
            Target::BodyXy { body, z } => {
                let p = body_pos(body)?;
                [p[0], p[1], z]
            }
            Target::Point(p) => p,
        };
        Ok(std::array::from_fn(|i| base[i] + self.offset[i]))
    }

    /// MuJoCo's free camera for this viewpoint, looking at `lookat` \[m\].
    pub(crate) fn to_mjv(self, lookat: [f64; 3]) -> MjvCamera {
        MjvCamera {
            type_: MjtCamera::mjCAMERA_FREE as i32,
            lookat,
            distance: self.distance,
            azimuth: self.azimuth,
            elevation: self.elevation,
            ..MjvCamera::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_bad_field() {
        assert!(Camera::fixed([0.0; 3]).validate().is_ok());
        let err = Camera::fixed([0.0; 3])
            .with_distance(0.0)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("distance = 0"), "{err}");
        let err = Camera::tracking(1)
            .with_angles(0.0, 95.0)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("elevation = 95"), "{err}");
    }

    #[test]
    fn mjv_camera_is_free_with_the_given_pose() {
        let cam = Camera::fixed([1.0, 2.0, 3.0]).with_angles(90.0, -30.0);
        let m = cam.to_mjv([1.0, 2.0, 3.0]);
        assert_eq!(m.type_, MjtCamera::mjCAMERA_FREE as i32);
        assert_eq!(m.lookat, [1.0, 2.0, 3.0]);
        assert_eq!((m.azimuth, m.elevation), (90.0, -30.0));
        assert_eq!(m.distance, DEFAULT_DISTANCE);
    }
}
