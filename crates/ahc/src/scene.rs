//! The scenes the commands run in: the plane, or the training terrain grid with env origins
//! spread over its patches.

use ahc_sim::{G1Model, Ground, SimConfig, build_g1};
use ahc_terrain::{Terrain, TerrainGridConfig, build_grid};
use anyhow::Result;
use clap::ValueEnum;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SceneKind {
    /// An infinite plane.
    Plane,
    /// The paper's 10 x 12 training grid of 8 m patches (height field, 0.1 m cells).
    Grid,
}

/// A built scene: the model and one origin per env.
pub struct Scene {
    pub g1: G1Model,
    pub origins: Vec<[f64; 3]>,
    pub terrain: Option<Terrain>,
}

/// Builds `kind` for `num_envs` envs. On the grid, env i starts at the origin of patch
/// (level i / columns % levels, column i % columns).
pub fn build(kind: SceneKind, cfg: &SimConfig, num_envs: usize, seed: u64) -> Result<Scene> {
    match kind {
        SceneKind::Plane => Ok(Scene {
            g1: build_g1(cfg, Ground::Plane)?,
            origins: vec![[0.0; 3]; num_envs],
            terrain: None,
        }),
        SceneKind::Grid => {
            let terrain = build_grid(&TerrainGridConfig::default(), seed)?;
            let g1 = build_g1(cfg, Ground::Terrain(&terrain.field))?;
            let origins = (0..num_envs)
                .map(|i| {
                    let column = i % terrain.columns;
                    let level = (i / terrain.columns) % terrain.levels;
                    terrain.env_origin(level, column).map(f64::from)
                })
                .collect();
            Ok(Scene {
                g1,
                origins,
                terrain: Some(terrain),
            })
        }
    }
}
