//! `ahc robot`: the 20-DoF G1 as built, so a person can check joints, limits and gains.

use ahc_sim::mujoco_rs::prelude::*;
use ahc_sim::{Ground, JOINTS, SimConfig, build_g1};
use anyhow::Result;

#[derive(clap::Args)]
pub struct Args {
    /// Simulator config (TOML, fields of `SimConfig`); defaults are the paper's.
    #[arg(long)]
    config: Option<std::path::PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let cfg: SimConfig = match &args.config {
        Some(p) => crate::io::read_toml(p)?,
        None => SimConfig::default(),
    };
    let g1 = build_g1(&cfg, Ground::Plane)?;
    let m = g1.model.ffi();
    println!(
        "G1, 20 DoF: nq {} nv {} nu {} bodies {} geoms {}; mass {:.2} kg; dt {} s x {} = {:.0} Hz policy",
        m.nq,
        m.nv,
        m.nu,
        m.nbody,
        m.ngeom,
        g1.layout.mass,
        cfg.dt,
        cfg.decimation,
        1.0 / cfg.policy_dt()
    );
    println!(
        "{:>3} {:<27} {:>5} {:>17} {:>7} {:>8} {:>6} {:>5} {:>8}",
        "#", "joint", "motor", "range [rad]", "effort", "vel lim", "Kp", "Kd", "default"
    );
    let (kp, kd) = cfg.gains.per_joint();
    let default_q = cfg.default_q();
    for (i, j) in JOINTS.iter().enumerate() {
        let r = g1.layout.range[i];
        println!(
            "{i:>3} {:<27} {:>5} {:>8.4}..{:<7.4} {:>7.1} {:>8.1} {:>6.1} {:>5.1} {:>8.3}",
            j.name,
            j.motor_index,
            r[0],
            r[1],
            j.motor.effort,
            j.motor.velocity,
            kp[i],
            kd[i],
            default_q[i]
        );
    }
    let names: Vec<&str> = (1..m.nbody as usize)
        .filter_map(|b| g1.model.id_to_name(MjtObjBase::mjOBJ_BODY, b))
        .collect();
    println!("bodies: {}", names.join(", "));
    Ok(())
}
