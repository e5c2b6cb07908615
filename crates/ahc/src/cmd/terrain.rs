//! `ahc terrain`: build the training grid (or the evaluation patches) and draw it.

use std::path::PathBuf;

use ahc_terrain::{
    EvalTask, EvalTerrainConfig, TerrainGridConfig, build_eval, build_grid, write_terrain_png,
};
use anyhow::Result;
use clap::ValueEnum;

#[derive(Clone, Copy, ValueEnum)]
enum Layout {
    /// The 10 x 12 training grid (levels along x, terrain columns along y).
    Grid,
    /// The four evaluation patches for locomotion (3 hurdles).
    EvalLocomotion,
    /// The four evaluation patches for recovery (8 hurdles).
    EvalRecovery,
}

#[derive(clap::Args)]
pub struct Args {
    /// Write the height map here (one pixel per 0.1 m cell; dark blue = low, yellow = high).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Which terrain to build.
    #[arg(long, value_enum, default_value = "grid")]
    layout: Layout,
    /// Terrain seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Grid config (TOML, fields of `TerrainGridConfig`); defaults are the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let terrain = match args.layout {
        Layout::Grid => {
            let cfg: TerrainGridConfig = match &args.config {
                Some(p) => crate::io::read_toml(p)?,
                None => TerrainGridConfig::default(),
            };
            build_grid(&cfg, args.seed)?
        }
        Layout::EvalLocomotion => build_eval(
            &EvalTerrainConfig::default(),
            EvalTask::Locomotion,
            args.seed,
        )?,
        Layout::EvalRecovery => {
            build_eval(&EvalTerrainConfig::default(), EvalTask::Recovery, args.seed)?
        }
    };
    let f = &terrain.field;
    let (lo, hi) = f.min_max();
    let e = f.extent();
    println!(
        "terrain: {} x {} vertices, {} m cells, x {:.1}..{:.1} m, y {:.1}..{:.1} m, heights {:.3}..{:.3} m, {} patches",
        f.nx,
        f.ny,
        f.cell,
        e[0],
        e[2],
        e[1],
        e[3],
        lo,
        hi,
        terrain.patches.len()
    );
    for p in terrain
        .patches
        .iter()
        .filter(|p| p.level == 0 || terrain.patches.len() <= 4)
    {
        println!(
            "  column {:>2}: {:<8?} origin ({:.1}, {:.1}, {:.3}) m",
            p.column, p.kind, p.origin[0], p.origin[1], p.origin[2]
        );
    }
    if let Some(path) = &args.png {
        write_terrain_png(&terrain, path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
