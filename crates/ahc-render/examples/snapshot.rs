//! Renders one PNG of the G1 standing on the plane in its default pose.
//!
//!   cargo run --release -p ahc-render --example snapshot -- [OUT.png] [WIDTH] [HEIGHT]
//!
//! Defaults: `g1-snapshot.png`, 640 x 480. Needs `make setup` (MuJoCo, the G1 model) and
//! `scripts/setup-render.sh` (EGL, Mesa).

use std::process::ExitCode;

use ahc_render::{Camera, Renderer, write_png};
use ahc_sim::{Ground, RobotSim, SimConfig, build_g1, robot};

fn parse_side(arg: Option<String>, name: &str, default: u32) -> Result<u32, String> {
    match arg {
        None => Ok(default),
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name} must be a whole number of pixels, got '{s}'")),
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "g1-snapshot.png".to_string());
    let width = parse_side(args.next(), "WIDTH", 640)?;
    let height = parse_side(args.next(), "HEIGHT", 480)?;

    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).map_err(|e| e.to_string())?;
    let sim = RobotSim::new(&g1, &cfg, [0.0, 0.0, 0.0]);
    let mut renderer = Renderer::new(&g1.model, width, height).map_err(|e| e.to_string())?;
    let camera =
        Camera::tracking_named(&g1.model, robot::names::PELVIS).map_err(|e| e.to_string())?;
    let frame = renderer
        .render(sim.data(), &camera)
        .map_err(|e| e.to_string())?;
    let path = write_png(&frame, &out).map_err(|e| e.to_string())?;
    println!("wrote {} ({width}x{height})", path.display());
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("snapshot: {e}");
            ExitCode::FAILURE
        }
    }
}
