//! `ahc play --view`: MuJoCo's interactive viewer on a live trial, under Xvfb (Debian's xvfb,
//! installed by scripts/setup-render.sh). The screen is grabbed with ffmpeg's x11grab while the
//! viewer holds the trial's final state, and the grab must show the robot: the G1's silver
//! meshes are the only bright grey in the scene (the sky is blue, the floor dark grey).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Kills the child when the test ends, however it ends.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

const W: u32 = 1280;
const H: u32 = 800;

fn start_xvfb() -> (Killed, String) {
    // A display number of this process's own, so parallel test runs do not meet.
    let n = 100 + std::process::id() % 400;
    let display = format!(":{n}");
    let xvfb = Command::new("Xvfb")
        .args([&display, "-screen", "0", &format!("{W}x{H}x24"), "-nolisten", "tcp"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb (Debian package xvfb): run scripts/setup-render.sh");
    let socket = format!("/tmp/.X11-unix/X{n}");
    let t0 = Instant::now();
    while !Path::new(&socket).exists() {
        assert!(t0.elapsed() < Duration::from_secs(20), "Xvfb {display} did not start");
        std::thread::sleep(Duration::from_millis(100));
    }
    (Killed(xvfb), display)
}

/// Share of the scene's pixels that are bright and grey (the robot's colour): columns
/// 200..920 of the screen, between the viewer's own menu (200 px on the left) and the
/// "ahc play" panel (top right), whose text is bright grey too.
fn robot_share(png: &Path) -> f64 {
    let dec = png::Decoder::new(std::fs::File::open(png).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let (x0, x1) = (200, 920);
    let n = (x1 - x0) * info.height as usize;
    let grey = px
        .chunks(ch)
        .enumerate()
        .filter(|(i, _)| (x0..x1).contains(&(i % info.width as usize)))
        .map(|(_, p)| p)
        .filter(|p| {
            let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
            r.min(g).min(b) > 150 && r.max(g).max(b) - r.min(g).min(b) < 25
        })
        .count();
    grey as f64 / n as f64
}

#[test]
fn the_viewer_shows_the_robot_under_xvfb() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (_xvfb, display) = start_xvfb();
    let mut play = Killed(
        Command::new(env!("CARGO_BIN_EXE_ahc"))
            .args(["play", "--policy"])
            .arg(root.join("policies/walk-teacher"))
            .args(["--randomization", "off", "--view", "--seconds", "0.5", "--hold", "20"])
            .env("DISPLAY", &display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    // Wait for the trial to end: the viewer then holds its final state on screen.
    let stderr = BufReader::new(play.0.stderr.take().unwrap());
    let mut said = String::new();
    for line in stderr.lines() {
        let line = line.unwrap();
        said.push_str(&line);
        said.push('\n');
        if line.starts_with("trial over:") {
            break;
        }
    }
    assert!(said.contains("trial over: "), "ahc play --view said:\n{said}");
    assert!(said.contains("x real time"), "{said}");
    let out = std::env::temp_dir().join(format!("ahc-viewer-{}.png", std::process::id()));
    let grab = Command::new("ffmpeg")
        .args(["-loglevel", "error", "-y", "-f", "x11grab"])
        .args(["-video_size", &format!("{W}x{H}"), "-i", &display])
        .args(["-frames:v", "1"])
        .arg(&out)
        .status()
        .expect("ffmpeg (scripts/setup-render.sh)");
    assert!(grab.success(), "x11grab of {display} failed");
    let share = robot_share(&out);
    eprintln!("bright grey pixels: {:.2} % of the scene", 100.0 * share);
    // Measured: 1.75 % with the robot in the default view after 0.5 s, 0.01 % with the
    // camera looking 30 m away from it.
    assert!(
        share > 0.005,
        "{}: {:.2} % bright grey pixels: no robot in view\n{said}",
        out.display(),
        100.0 * share
    );
    std::fs::remove_file(&out).ok();
}

#[test]
fn without_a_display_the_viewer_says_so_and_points_at_video() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new(env!("CARGO_BIN_EXE_ahc"))
        .args(["play", "--policy"])
        .arg(root.join("policies/walk-teacher"))
        .args(["--view", "--seconds", "0.2"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("needs a display") && err.contains("--video"),
        "{err}"
    );
}
