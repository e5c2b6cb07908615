//! `ahc play --view`: MuJoCo's interactive viewer on a live trial, under Xvfb (Debian's xvfb,
//! installed by scripts/setup-render.sh). The screen is grabbed with ffmpeg's x11grab: it must
//! show the robot (the G1's silver meshes are the only bright grey in the scene: the sky is
//! blue, the floor dark grey); keys and the mouse come from xdotool, as a person would give
//! them: `]` follows the robot, space pauses, and a Ctrl + Alt drag on the torso pushes the
//! walker over.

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

fn start_xvfb(k: u32) -> (Killed, String) {
    // A display number no other X server holds (its lock file names it), starting from one of
    // this process's own (and test's own), so parallel runs do not meet.
    let mut n = 100 + (std::process::id() % 200) * 2 + k;
    while Path::new(&format!("/tmp/.X{n}-lock")).exists()
        || Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
    {
        n += 2;
    }
    let display = format!(":{n}");
    let xvfb = Command::new("Xvfb")
        .args([
            &display,
            "-screen",
            "0",
            &format!("{W}x{H}x24"),
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb (Debian package xvfb): run scripts/setup-render.sh");
    let socket = format!("/tmp/.X11-unix/X{n}");
    let t0 = Instant::now();
    while !Path::new(&socket).exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "Xvfb {display} did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    (Killed(xvfb), display)
}

/// Share of the scene's pixels that are bright and grey (the robot's colour): columns
/// 200..920 of the screen, between the viewer's own menu (200 px on the left) and the
/// "ahc play" panel (top right), whose text is bright grey too.
fn robot_share(png: &Path) -> f64 {
    grey_share(&std::fs::read(png).unwrap(), 200, 920, 150)
}

/// Share of the grey pixels brighter than `min` (of 255) in columns `x0..x1` of a PNG image.
fn grey_share(png: &[u8], x0: usize, x1: usize, min: i32) -> f64 {
    let dec = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let x1 = x1.min(info.width as usize);
    let n = (x1 - x0) * info.height as usize;
    let grey = px
        .chunks(ch)
        .enumerate()
        .filter(|(i, _)| (x0..x1).contains(&(i % info.width as usize)))
        .map(|(_, p)| p)
        .filter(|p| {
            let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
            r.min(g).min(b) > min && r.max(g).max(b) - r.min(g).min(b) < 25
        })
        .count();
    grey as f64 / n as f64
}

/// `ahc play --view` of the shipped walker (nominal robot) on `display`, stderr piped.
fn play_in_viewer(display: &str, seconds: &str, hold: &str) -> Killed {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Killed(
        Command::new(env!("CARGO_BIN_EXE_ahc"))
            .args(["play", "--policy"])
            .arg(root.join("policies/walk-teacher"))
            .args(["--randomization", "off", "--view"])
            .args(["--seconds", seconds, "--hold", hold])
            .env("DISPLAY", display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    )
}

#[test]
fn the_viewer_shows_the_robot_under_xvfb() {
    let (_xvfb, display) = start_xvfb(0);
    let mut play = play_in_viewer(&display, "0.5", "20");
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
    assert!(
        said.contains("trial over: "),
        "ahc play --view said:\n{said}"
    );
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

fn xdotool(display: &str, args: &[&str]) -> String {
    let out = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .expect("xdotool (Debian package xdotool): run scripts/setup-render.sh");
    assert!(
        out.status.success(),
        "xdotool {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The "ahc play" panel (top right of the 1280 x 720 window) as PNG bytes.
fn grab_panel(display: &str) -> Vec<u8> {
    grab(display, "crop=340:170:928:12")
}

/// A region of the screen (ffmpeg's `crop=w:h:x:y`) as PNG bytes.
fn grab(display: &str, crop: &str) -> Vec<u8> {
    let out = Command::new("ffmpeg")
        .args(["-loglevel", "error", "-f", "x11grab"])
        .args(["-video_size", &format!("{W}x{H}"), "-i", display])
        .args(["-frames:v", "1", "-vf", crop, "-f", "image2pipe"])
        .args(["-vcodec", "png", "-"])
        .output()
        .expect("ffmpeg");
    assert!(
        out.status.success() && !out.stdout.is_empty(),
        "x11grab failed"
    );
    out.stdout
}

/// Whether the panel stands still over a second (the trial is paused).
fn panel_still(display: &str) -> bool {
    let a = grab_panel(display);
    std::thread::sleep(Duration::from_millis(1000));
    grab_panel(display) == a
}

/// Presses `key` once and waits up to 10 s for `done` to say it took effect: under a loaded
/// machine the viewer draws a few frames per second and handles the key a while later.
fn press_and_wait(display: &str, key: &str, done: impl Fn() -> bool) -> bool {
    xdotool(display, &["key", key]);
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(10) {
        if done() {
            return true;
        }
    }
    false
}

#[test]
fn keys_and_the_mouse_follow_pause_and_push_the_robot() {
    let (_xvfb, display) = start_xvfb(1);
    // Each viewer run leaves room for two or three pushes inside the trial's 20 s of
    // simulated time (at 0.6-0.9 x real time); a run whose pushes all failed ends `time_out`
    // and a fresh run tries again.
    // Undisturbed, this walker reaches the protocol's 20 s time-out (`time_out`; measured with
    // the perturbation left out of the trial): a `terminated` trial is the push's doing.
    let mut ends = Vec::new();
    for _ in 0..3 {
        let over = push_in_a_fresh_viewer(&display);
        let pushed_over = over.contains("terminated");
        ends.push(over);
        if pushed_over {
            return;
        }
    }
    panic!("no push ended a trial in 3 viewer runs: {ends:?}");
}

/// One `ahc play --view` run on `display`: follows the robot (`]`), pauses (space), selects
/// the chest and pulls it sideways (Ctrl + Alt drag) until the trial ends; returns its
/// "trial over:" line.
fn push_in_a_fresh_viewer(display: &str) -> String {
    let mut play = play_in_viewer(display, "60", "0");
    let stderr = BufReader::new(play.0.stderr.take().unwrap());
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in stderr.lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let wid = xdotool(display, &["search", "--sync", "--name", "ahc play"]);
    let wid = wid.lines().next().expect("the viewer's window").to_string();
    std::thread::sleep(Duration::from_secs(1));
    // No window manager under Xvfb: give the window the keyboard focus by hand.
    xdotool(display, &["windowfocus", "--sync", &wid]);
    xdotool(display, &["mousemove", "640", "400"]);
    std::thread::sleep(Duration::from_millis(500));
    // The follow camera keeps the chest at (640, 250) of the window: wait until it is there
    // (measured: grey at 145-156 of 255 there in the follow view; sky or a dark floor in the
    // free view).
    let chest = || grey_share(&grab(display, "crop=40:40:620:230"), 0, 40, 120) > 0.5;
    assert!(
        press_and_wait(display, "bracketright", chest),
        "] did not switch to the follow camera"
    );
    assert!(
        press_and_wait(display, "space", || panel_still(display)),
        "space did not pause the trial"
    );
    // Select the chest while the trial is paused (simulated time stands still, so a slow
    // machine spends none of the trial's 20 s on it), resume, then pull the chest sideways by
    // 600 px and hold it there for 3 s (on a fresh VM a 300 px pull held for 2 s leaned the
    // walker without felling it in all 33 pushes of 11 viewer runs, the selection shown by the
    // viewer's red pull line; 600 px for 3 s felled it at the first push). The viewer times a
    // double click (250 ms) when it handles the events, once per frame: on a loaded machine a
    // frame can fall between the two clicks, so a push that ends nothing is tried again from a
    // new pause and a new selection.
    for attempt in 0..3 {
        // The trial may have reached its time-out during the last attempt's wait.
        if let Some(over) = trial_over(&rx, Duration::ZERO) {
            return over;
        }
        if attempt > 0 {
            assert!(
                press_and_wait(display, "space", || panel_still(display)),
                "space did not pause the trial again"
            );
        }
        xdotool(display, &["mousemove", "640", "250"]);
        xdotool(display, &["click", "--repeat", "2", "--delay", "60", "1"]);
        std::thread::sleep(Duration::from_millis(500));
        assert!(
            press_and_wait(display, "space", || !panel_still(display)),
            "space did not resume the trial"
        );
        xdotool(
            display,
            &["keydown", "ctrl", "keydown", "alt", "mousedown", "1"],
        );
        for _ in 0..30 {
            xdotool(display, &["mousemove_relative", "--", "20", "0"]);
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_secs(3));
        xdotool(display, &["mouseup", "1", "keyup", "alt", "keyup", "ctrl"]);
        if let Some(over) = trial_over(&rx, Duration::from_secs(4)) {
            return over;
        }
    }
    // Three pushes and the trial still runs: wait for its end (the 20 s time-out).
    trial_over(&rx, Duration::from_secs(60)).expect("the viewer's trial did not end")
}

/// The first "trial over:" line the viewer prints within `within` (the lines before it are
/// skipped); `None` when it prints none by then or has exited.
fn trial_over(rx: &std::sync::mpsc::Receiver<String>, within: Duration) -> Option<String> {
    let end = Instant::now() + within;
    loop {
        match rx.recv_timeout(end.saturating_duration_since(Instant::now())) {
            Ok(l) if l.starts_with("trial over:") => return Some(l),
            Ok(_) => {}
            Err(_) => return None,
        }
    }
}
