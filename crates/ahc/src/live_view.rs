//! A live window of rendered frames where a display exists (`ahc play --view`): the frames go
//! as raw RGB into `ffplay` from Debian's ffmpeg package (installed by `scripts/setup-render.sh`),
//! which shows them at the video's frame rate. In the window: space pauses, `q` or closing it
//! ends the view (the trial stops there). The camera follows the pelvis; this is a player, not
//! MuJoCo's interactive `simulate` viewer.

use std::io::Write;
use std::process::{Child, ChildStdin, Command, Stdio};

use ahc_render::Frame;
use anyhow::{Result, anyhow};

pub struct LiveView {
    child: Child,
    stdin: Option<ChildStdin>,
    size: (u32, u32),
}

/// Whether a window can be opened: an X11 or Wayland display, or SDL told to draw elsewhere
/// (`SDL_VIDEODRIVER`, e.g. `dummy` in tests).
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

impl LiveView {
    /// Opens the window for `width x height` frames at `fps`.
    pub fn open(width: u32, height: u32, fps: f64, title: &str) -> Result<Self> {
        Self::open_with(width, height, fps, title, &[])
    }

    fn open_with(
        width: u32,
        height: u32,
        fps: f64,
        title: &str,
        env: &[(&str, &str)],
    ) -> Result<Self> {
        if !display_available() && env.is_empty() {
            return Err(anyhow!(
                "--view needs a display (DISPLAY or WAYLAND_DISPLAY is not set); write a file with --video instead"
            ));
        }
        let mut cmd = Command::new("ffplay");
        cmd.args(["-hide_banner", "-loglevel", "error", "-autoexit"])
            .args(["-f", "rawvideo", "-pixel_format", "rgb24"])
            .args(["-video_size", &format!("{width}x{height}")])
            .args(["-framerate", &format!("{fps}")])
            .args(["-window_title", title, "-i", "-"])
            .envs(env.iter().copied())
            .stdin(Stdio::piped())
            .stdout(Stdio::null());
        let mut child = cmd.spawn().map_err(|e| {
            anyhow!("ffplay: {e} (scripts/setup-render.sh installs Debian's ffmpeg, which has it)")
        })?;
        let stdin = child.stdin.take();
        Ok(Self {
            child,
            stdin,
            size: (width, height),
        })
    }

    /// Shows one frame; false once the window was closed (the frame is dropped).
    pub fn show(&mut self, frame: &Frame) -> Result<bool> {
        if (frame.width, frame.height) != self.size {
            return Err(anyhow!(
                "live view: frame {}x{}, window {}x{}",
                frame.width,
                frame.height,
                self.size.0,
                self.size.1
            ));
        }
        let Some(stdin) = self.stdin.as_mut() else {
            return Ok(false);
        };
        if stdin.write_all(&frame.rgb).is_err() {
            self.stdin = None; // ffplay is gone: the user closed the window
            return Ok(false);
        }
        Ok(true)
    }

    /// Ends the input and waits until the window has shown the last frame and closed.
    pub fn close(mut self) -> Result<()> {
        drop(self.stdin.take());
        let status = self.child.wait().map_err(|e| anyhow!("ffplay: {e}"))?;
        // Closed by the user (q / the window's close button) is not an error.
        if !status.success() && status.code().is_none() {
            return Err(anyhow!("ffplay ended by a signal: {status}"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_reach_ffplay_and_it_ends_with_the_input() {
        // SDL's dummy video driver: ffplay decodes and "shows" the frames without a display.
        let mut v =
            LiveView::open_with(64, 48, 25.0, "test", &[("SDL_VIDEODRIVER", "dummy")]).unwrap();
        for k in 0..10u8 {
            assert!(v.show(&Frame::filled(64, 48, [k * 20, 100, 200])).unwrap());
        }
        assert!(
            v.show(&Frame::filled(32, 48, [0, 0, 0])).is_err(),
            "size checked"
        );
        v.close().unwrap();
    }
}
