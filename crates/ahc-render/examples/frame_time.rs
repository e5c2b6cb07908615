//! Measures the time per rendered frame of the G1 on the plane (tracking camera, default
//! options) at 320x240 and 640x480, and the time per frame of encoding those frames to MP4.
//!
//!   cargo run --release -p ahc-render --example frame_time -- [FRAMES]
//!
//! FRAMES (default 60) per size, after one warm-up frame; the robot topples meanwhile (zero
//! actions), so the frames differ.

use std::process::ExitCode;
use std::time::Instant;

use ahc_render::{Camera, Frame, Renderer, VideoWriter};
use ahc_sim::{Ground, NUM_JOINTS, RobotSim, SimConfig, build_g1, robot};

fn measure(width: u32, height: u32, frames: usize) -> Result<(), String> {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).map_err(|e| e.to_string())?;
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let mut r = Renderer::new(&g1.model, width, height).map_err(|e| e.to_string())?;
    let cam = Camera::tracking_named(&g1.model, robot::names::PELVIS).map_err(|e| e.to_string())?;
    r.render(sim.data(), &cam).map_err(|e| e.to_string())?;

    let mut rendered: Vec<Frame> = Vec::with_capacity(frames);
    let mut render_s = 0.0;
    for _ in 0..frames {
        sim.step(&[0.0; NUM_JOINTS]);
        let t = Instant::now();
        rendered.push(r.render(sim.data(), &cam).map_err(|e| e.to_string())?);
        render_s += t.elapsed().as_secs_f64();
    }

    let path = std::env::temp_dir().join(format!("ahc-frame-time-{width}x{height}.mp4"));
    let t = Instant::now();
    let mut video = VideoWriter::create(&path, 50.0).map_err(|e| e.to_string())?;
    for f in &rendered {
        video.push(f).map_err(|e| e.to_string())?;
    }
    video.finish().map_err(|e| e.to_string())?;
    let encode_s = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_file(&path);

    let n = frames as f64;
    println!(
        "{width}x{height}: render {:.1} ms/frame, mp4 encode {:.1} ms/frame ({frames} frames)",
        1e3 * render_s / n,
        1e3 * encode_s / n
    );
    Ok(())
}

fn main() -> ExitCode {
    let frames = match std::env::args().nth(1).map(|s| s.parse::<usize>()) {
        None => 60,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("frame_time: FRAMES must be a whole number > 0");
            return ExitCode::FAILURE;
        }
    };
    for (w, h) in [(320, 240), (640, 480)] {
        if let Err(e) = measure(w, h, frames) {
            eprintln!("frame_time: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
