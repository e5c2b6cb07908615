//! MuJoCo's interactive viewer on a live policy (`ahc play --view`), through mujoco-rs's
//! `viewer-ui` feature (winit + glutin + egui, on X11 or Wayland).
//!
//! The trial runs on the lean collision-only model; the viewer draws the G1's visual copy
//! (`ahc_sim::build_g1_visual`, same bodies and joints), whose pose is set from the trial's
//! `qpos` / `qvel` every policy step. What the viewer gives:
//! - MuJoCo's camera (left drag orbits, right drag pans, scroll zooms; Ctrl + Alt + double
//!   click on the robot follows it, Esc frees the camera again), F1 lists every key;
//! - perturbation with the mouse (double click a body, then Ctrl + drag rotates it, Ctrl + Alt
//!   + drag pulls it): [`LiveViewer::show`] returns the wrench of each body, which the caller
//!   applies to the trial's simulation (`ahc_env::slot::Slot::perturbation`), so the policy
//!   reacts to the push live;
//! - an "ahc play" panel: pause (also the space bar), slow motion (a speed slider from 0.05
//!   to 1, also `-` and `=`), and a status text of the caller's (time, command, outcome).
//!
//! OpenGL needs the main thread; a window needs a display (`DISPLAY` or `WAYLAND_DISPLAY`):
//! without one [`LiveViewer::open`] says so and points at `--video`.

use std::cell::RefCell;
use std::rc::Rc;

use mujoco_rs::prelude::*;
use mujoco_rs::viewer::{MjViewer, egui};

use crate::error::{RenderError, Result};

/// What the viewer's panel controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controls {
    /// Stop stepping the trial; the window stays live (camera, perturbation drawing).
    pub paused: bool,
    /// Playback speed as a share of real time, in [`Controls::MIN_SPEED`, 1].
    pub speed: f64,
}

impl Controls {
    /// The slowest slow motion (one twentieth of real time).
    pub const MIN_SPEED: f64 = 0.05;
}

impl Default for Controls {
    fn default() -> Self {
        Self {
            paused: false,
            speed: 1.0,
        }
    }
}

/// Whether a window can be opened here: an X11 or Wayland display.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// MuJoCo's viewer window on the visual copy of a trial's model.
pub struct LiveViewer {
    viewer: MjViewer,
    data: MjData<Box<MjModel>>,
    controls: Rc<RefCell<Controls>>,
    status: Rc<RefCell<String>>,
}

fn viewer_err(e: impl std::fmt::Display) -> RenderError {
    RenderError::Viewer {
        reason: e.to_string(),
    }
}

impl LiveViewer {
    /// Opens the window titled `title` on `visual` (the model drawn; its `nq`, `nv` and
    /// `nbody` must be the trial's), its free camera looking at `lookat` (world frame [m])
    /// from the offscreen renderer's default view ([`crate::camera`]). `]` switches to the
    /// model's follow camera (`ahc_sim::model::FOLLOW_CAMERA`), Esc back to the free one.
    pub fn open(visual: &MjModel, title: &str, lookat: [f64; 3]) -> Result<Self> {
        if !display_available() {
            return Err(RenderError::NoDisplay);
        }
        // MuJoCo's free camera starts at the model's statistic centre, 1.5 extents away, at
        // the visual's global azimuth and elevation.
        let mut visual = visual.clone();
        visual.stat_mut().center = lookat;
        visual.stat_mut().extent = crate::camera::DEFAULT_DISTANCE / 1.5;
        visual.vis_mut().global.azimuth = crate::camera::DEFAULT_AZIMUTH as f32;
        visual.vis_mut().global.elevation = crate::camera::DEFAULT_ELEVATION as f32;
        let mut viewer = MjViewer::builder()
            .window_name(title.to_string())
            .build_passive(&visual)
            .map_err(viewer_err)?;
        let controls = Rc::new(RefCell::new(Controls::default()));
        let status = Rc::new(RefCell::new(String::new()));
        viewer.add_ui_callback({
            let (controls, status) = (controls.clone(), status.clone());
            move |ui, _| panel(ui, &mut controls.borrow_mut(), &status.borrow())
        });
        let data = MjData::new(Box::new(visual));
        Ok(Self {
            viewer,
            data,
            controls,
            status,
        })
    }

    /// Whether the window is still open (closed by the user: false).
    pub fn running(&self) -> bool {
        self.viewer.running()
    }

    /// The panel's pause and speed as the user left them.
    pub fn controls(&self) -> Controls {
        *self.controls.borrow()
    }

    /// Draws the trial's state (`qpos` `[nq]`, `qvel` `[nv]`, `time` [s]) with `status` in the
    /// panel, processes the window's input, and returns the mouse perturbation as one wrench
    /// per body (`[nbody]` of `[force N, torque N m]`, world frame; zeros when nothing is
    /// dragged).
    pub fn show(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        time: f64,
        status: &str,
    ) -> Result<Vec<[f64; 6]>> {
        let (nq, nv) = (self.data.qpos().len(), self.data.qvel().len());
        if qpos.len() != nq || qvel.len() != nv {
            return Err(RenderError::ModelMismatch {
                reason: format!(
                    "qpos/qvel of {}/{} values, the viewer's model has nq {nq}, nv {nv}",
                    qpos.len(),
                    qvel.len()
                ),
            });
        }
        status.clone_into(&mut self.status.borrow_mut());
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.set_time(time);
        self.data.forward();
        // The viewer writes the perturbation into xfrc_applied (zeroed first) and may write a
        // state of its own (its Backspace reset) back: the next call overwrites that state.
        self.viewer.sync_data(&mut self.data);
        self.viewer.render().map_err(viewer_err)?;
        Ok(self.data.xfrc_applied().to_vec())
    }
}

/// The "ahc play" panel: pause, speed and the caller's status; space, `-` and `=` as keys.
fn panel(ui: &mut egui::Ui, c: &mut Controls, status: &str) {
    // While a widget has the keyboard focus (after a click on the checkbox, say), egui gives
    // the keys to it: space would toggle the checkbox twice.
    let free = ui.ctx().memory(|m| m.focused().is_none());
    let (space, slower, faster) = ui.ctx().input(|i| {
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::Minus),
            i.key_pressed(egui::Key::Equals) || i.key_pressed(egui::Key::Plus),
        )
    });
    if free && space {
        c.paused = !c.paused;
    }
    if free && slower {
        c.speed = (c.speed / 2.0).max(Controls::MIN_SPEED);
    }
    if free && faster {
        c.speed = (c.speed * 2.0).min(1.0);
    }
    egui::Window::new("ahc play")
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 12.0])
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label(status);
            ui.separator();
            ui.checkbox(&mut c.paused, "pause (space)");
            ui.add(
                egui::Slider::new(&mut c.speed, Controls::MIN_SPEED..=1.0)
                    .logarithmic(true)
                    .text("x real time (- =)"),
            );
            ui.label("] follow camera, Esc free camera");
            ui.label("drag a body: double click it, then Ctrl + Alt + drag");
        });
}
