//! `ahc play --policy RUN [--terrain plane|slope|hurdle|discrete] [--task locomotion|recovery]
//! [--video out.mp4|out.gif] [--view] [--accel out.png]`: one trial of the paper's Table 1
//! protocol with a trained policy (1 env on one 8 m x 8 m evaluation patch), rendered headless
//! through MuJoCo's offscreen renderer (EGL) into an MP4 or GIF and/or run live in MuJoCo's
//! interactive viewer where a display exists (`ahc_render::LiveViewer`: camera, pause, slow
//! motion, mouse perturbation), and the hip and knee joint accelerations over the trial (the
//! paper's joint-acceleration figure) as PNG plus CSV.
//!
//! The default task follows the policy: a walking teacher walks, a recovery teacher gets up, a
//! student (distilled or fine-tuned) does recovery (it stands up, then holds the stand; give
//! `--task locomotion` for walking). The trial ends as the protocol decides it (success or
//! failure) or after `--seconds`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ahc_eval::{EvalConfig, EvalPolicy, PatchRun};
use std::time::{Duration, Instant};

use ahc_render::{Camera, LiveViewer, Renderer, VideoWriter};
use ahc_report::{Chart, Series};
use ahc_terrain::{EvalTask, TerrainKind};
use anyhow::{Result, anyhow};

use crate::policy::{Loaded, load};

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum PatchArg {
    Plane,
    Slope,
    Hurdle,
    Discrete,
}

impl From<PatchArg> for TerrainKind {
    fn from(p: PatchArg) -> Self {
        match p {
            PatchArg::Plane => TerrainKind::Flat,
            PatchArg::Slope => TerrainKind::Slope,
            PatchArg::Hurdle => TerrainKind::Hurdle,
            PatchArg::Discrete => TerrainKind::Discrete,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum TaskArg {
    Locomotion,
    Recovery,
}

#[derive(clap::Args)]
pub struct Args {
    /// A run directory (teacher, distillation or fine-tuning).
    #[arg(long)]
    policy: PathBuf,
    /// The evaluation patch.
    #[arg(long, value_enum, default_value = "plane")]
    terrain: PatchArg,
    /// The trial (default: the teacher's own task; recovery for a student).
    #[arg(long, value_enum)]
    task: Option<TaskArg>,
    /// Video file (.mp4 through ffmpeg, or .gif).
    #[arg(long)]
    video: Option<PathBuf>,
    /// Run the trial live in MuJoCo's interactive viewer (needs a display): orbit camera,
    /// pause (space), slow motion (- =), push the robot with the mouse (double click a body,
    /// Ctrl + Alt + drag); F1 lists the viewer's keys.
    #[arg(long)]
    view: bool,
    /// With --view: keep the final state on screen this many seconds after the trial (default:
    /// until the window is closed).
    #[arg(long)]
    hold: Option<f64>,
    /// Hip and knee joint accelerations over the trial: a PNG (and a CSV beside it).
    #[arg(long)]
    accel: Option<PathBuf>,
    /// Stop after this many simulated seconds even if the trial is undecided.
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Video frame size [px].
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 480)]
    height: u32,
    /// Video frame rate (rounded to a whole number of policy steps per frame).
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Seed of the trial's randomization and command.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Domain randomization of the trial: the paper's full table, or off (the nominal robot).
    #[arg(long, value_enum, default_value = "table")]
    randomization: super::eval::RandomizationArg,
}

/// What to record of a trial.
pub struct PlayOptions<'a> {
    pub task: EvalTask,
    pub kind: TerrainKind,
    pub seconds: f64,
    pub seed: u64,
    pub video: Option<&'a Path>,
    /// Show the trial live in MuJoCo's viewer.
    pub view: bool,
    /// How long the viewer keeps the final state on screen [s] (None: until closed).
    pub hold: Option<f64>,
    pub size: (u32, u32),
    pub fps: f64,
    /// The trial's domain randomization (the paper's table, or off).
    pub randomization: super::eval::RandomizationArg,
    /// The simulator settings the policy acts in ([`Player::sim`]).
    pub sim: &'a ahc_sim::SimConfig,
}

/// The four joints of the paper's figure, paper order indices (ahc_sim::robot::JOINTS).
const TRACED: [(usize, &str); 4] = [
    (0, "left_hip_pitch"),
    (6, "right_hip_pitch"),
    (3, "left_knee"),
    (9, "right_knee"),
];

/// What a trial's trace records per policy step.
#[derive(Clone, Debug)]
pub struct TraceRow {
    /// Simulated time [s].
    pub time: f64,
    /// The [`TRACED`] joints' accelerations [rad/s^2].
    pub qacc: [f64; 4],
    /// Head height above the ground [m].
    pub head_height: f64,
    /// Base (pelvis) height above the world origin [m] and vertical velocity [m/s].
    pub base_z: f64,
    pub base_vz: f64,
    /// Largest joint torque magnitude [N m].
    pub max_torque: f64,
    /// Deepest contact penetration [m] (0 when no contact penetrates).
    pub penetration: f64,
}

/// One played trial.
pub struct Played {
    /// "success", "fell", ... or "undecided" when `seconds` ran out first.
    pub outcome: String,
    /// Simulated seconds played.
    pub seconds: f64,
    /// One row per policy step.
    pub trace: Vec<TraceRow>,
    pub video: Option<PathBuf>,
    pub frames: usize,
}

/// What the overlay and the viewer's panel say of env 0: simulated time, then the commanded
/// and the actual base speed (locomotion) or the head height (recovery), then `outcome`.
fn status_lines(run: &PatchRun, task: EvalTask, outcome: Option<&str>) -> Vec<String> {
    let env = run.env();
    let slot = &env.slots()[0];
    let t = env.steps() as f64 * env.config().sim.policy_dt();
    let mut lines = vec![format!("t {t:.1} s")];
    match task {
        EvalTask::Locomotion => {
            let (c, v) = (slot.command, slot.sim.state().base_lin_vel_world);
            lines.push(format!(
                "cmd {:.2} m/s  v {:.2} m/s",
                c[0].hypot(c[1]),
                v[0].hypot(v[1])
            ));
        }
        EvalTask::Recovery => {
            lines.push(format!("head {:.2} m", env.head_heights()[0]));
        }
    }
    if let Some(o) = outcome {
        lines.push(o.to_string());
    }
    lines
}

/// Env 0 of `run` drawn from `cam`, with [`status_lines`] as overlay.
fn overlaid_frame(
    r: &mut Renderer,
    cam: &Camera,
    run: &PatchRun,
    task: EvalTask,
    outcome: Option<&str>,
) -> Result<ahc_render::Frame> {
    let mut frame = r
        .render(run.env().slots()[0].sim.data(), cam)
        .map_err(|e| anyhow!("render: {e}"))?;
    let lines = status_lines(run, task, outcome);
    let refs: Vec<&str> = lines.iter().map(String::as_str).collect();
    let scale = (frame.height / 240).max(1);
    frame.draw_text(6, 6, &refs, scale, [235, 235, 235]);
    Ok(frame)
}

/// The live trial in MuJoCo's viewer: paced to real time times the panel's speed, held while
/// paused, the mouse perturbation applied to env 0. Drawing is decoupled from stepping: a
/// frame every [`Viewing::FRAME`] at most, and as many policy steps between frames as the
/// clock allows (software OpenGL draws the meshes at a few frames per second on 2 cores).
struct Viewing {
    viewer: LiveViewer,
    /// When the trial started, for the real-time factor.
    start: Instant,
    /// Simulated seconds the clock allows before the next step may run.
    budget: f64,
    /// When `budget` was last advanced.
    tick: Instant,
    /// When the next frame is due.
    next_frame: Instant,
}

impl Viewing {
    /// Wall time between frames (30 per second at most).
    const FRAME: Duration = Duration::from_millis(33);
    /// Simulated time the clock may bank after slow frames [s]: no rushing to catch up.
    const MAX_BUDGET: f64 = 0.25;

    fn new(viewer: LiveViewer) -> Self {
        let now = Instant::now();
        Self {
            viewer,
            start: now,
            budget: 0.0,
            tick: now,
            next_frame: now,
        }
    }

    /// Draws env 0 when a frame is due and waits until the clock allows the next policy step
    /// of `dt` seconds; false once the window was closed.
    fn before_step(&mut self, run: &mut PatchRun, task: EvalTask, dt: f64) -> Result<bool> {
        loop {
            let now = Instant::now();
            let c = self.viewer.controls();
            if !c.paused {
                self.budget += now.duration_since(self.tick).as_secs_f64() * c.speed;
                self.budget = self.budget.min(Self::MAX_BUDGET);
            }
            self.tick = now;
            if now >= self.next_frame {
                let wrench = self.show(run, task, None)?;
                if !self.viewer.running() {
                    return Ok(false);
                }
                if let Some(slot) = run.env_mut().slot_mut(0) {
                    slot.perturbation = wrench;
                }
                self.next_frame = Instant::now() + Self::FRAME;
                continue;
            }
            if self.budget >= dt {
                self.budget -= dt;
                return Ok(true);
            }
            let wait = if c.paused {
                Self::FRAME
            } else {
                Duration::from_secs_f64((dt - self.budget) / c.speed)
            };
            std::thread::sleep(wait.min(self.next_frame - now));
        }
    }

    /// Keeps the final state on screen for `hold` seconds (None: until the window closes).
    fn hold(
        &mut self,
        run: &PatchRun,
        task: EvalTask,
        outcome: &str,
        hold: Option<f64>,
    ) -> Result<()> {
        let end = hold.map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0)));
        while self.viewer.running() && end.is_none_or(|e| Instant::now() < e) {
            self.show(run, task, Some(outcome))?;
            std::thread::sleep(Duration::from_millis(15));
        }
        Ok(())
    }

    /// Draws env 0 of `run` with its [`status_lines`]; returns the mouse perturbation.
    fn show(
        &mut self,
        run: &PatchRun,
        task: EvalTask,
        outcome: Option<&str>,
    ) -> Result<Vec<[f64; 6]>> {
        let status = status_lines(run, task, outcome).join("\n");
        let d = run.env().slots()[0].sim.data();
        self.viewer
            .show(d.qpos(), d.qvel(), d.time(), &status)
            .map_err(|e| anyhow!("{e}"))
    }
}

/// Plays one trial of `policy`.
pub fn play(policy: &mut dyn EvalPolicy, o: &PlayOptions) -> Result<Played> {
    if !(o.seconds.is_finite() && o.seconds > 0.0) {
        return Err(anyhow!("--seconds {}: must be positive", o.seconds));
    }
    let cfg = EvalConfig {
        envs_per_patch: 1,
        threads: 1,
        seed: o.seed,
        randomization: o.randomization.config(),
        sim: o.sim.clone(),
        ..EvalConfig::default()
    };
    let mut run =
        PatchRun::new(&cfg, o.task, o.kind, policy.multi_behavior()).map_err(|e| anyhow!("{e}"))?;
    let dt = run.env().config().sim.policy_dt();
    let mut camera = None;
    let mut every = 1;
    // Drawn on a copy of the scene with the G1's visual meshes; the trial runs on the lean
    // collision-only model.
    let visual = if o.video.is_some() || o.view {
        Some(
            run.env()
                .visual_model()
                .map_err(|e| anyhow!("visual model: {e}"))?,
        )
    } else {
        None
    };
    if let (Some(_), Some(visual)) = (o.video, &visual) {
        if !(o.fps.is_finite() && o.fps > 0.0) {
            return Err(anyhow!("--fps {}: must be positive", o.fps));
        }
        every = (1.0 / (o.fps * dt)).round().max(1.0) as u64;
        let renderer = Renderer::with_options(
            &visual.model,
            o.size.0,
            o.size.1,
            ahc_render::RenderOptions::meshes(),
        )
        .map_err(|e| anyhow!("renderer: {e}"))?;
        let cam = Camera::tracking_named(&visual.model, ahc_sim::robot::names::PELVIS)
            .map_err(|e| anyhow!("camera: {e}"))?;
        camera = Some((renderer, cam));
    }
    let fps = 1.0 / (every as f64 * dt);
    let mut video = match o.video {
        None => None,
        Some(path) => {
            Some(VideoWriter::create(path, fps).map_err(|e| anyhow!("{}: {e}", path.display()))?)
        }
    };
    let mut view = match (o.view, &visual) {
        (true, Some(visual)) => {
            let b = run.env().slots()[0].sim.state().base_pos;
            let viewer = LiveViewer::open(
                &visual.model,
                "ahc play (MuJoCo viewer)",
                [b[0], b[1], b[2] - 0.1],
            )
            .map_err(|e| anyhow!("--view: {e}"))?;
            Some(Viewing::new(viewer))
        }
        _ => None,
    };
    let mut trace = Vec::new();
    let max_steps = (o.seconds / dt).round().max(1.0) as u64;
    while run.remaining() > 0 && run.env().steps() < max_steps {
        if let Some(v) = view.as_mut()
            && !v.before_step(&mut run, o.task, dt)?
        {
            eprintln!("window closed: trial stopped");
            break;
        }
        if let Some((r, cam)) = camera.as_mut()
            && run.env().steps().is_multiple_of(every)
        {
            let frame = overlaid_frame(r, cam, &run, o.task, None)?;
            if let Some(w) = video.as_mut() {
                w.push(&frame).map_err(|e| anyhow!("video: {e}"))?;
            }
        }
        run.step(policy).map_err(|e| anyhow!("{e}"))?;
        let sim = &run.env().slots()[0].sim;
        let s = sim.state();
        let penetration = sim
            .data()
            .contact()
            .iter()
            .map(|k| -k.dist)
            .fold(0.0f64, f64::max);
        trace.push(TraceRow {
            time: run.env().steps() as f64 * dt,
            qacc: TRACED.map(|(j, _)| s.qdd[j]),
            head_height: f64::from(run.env().head_heights()[0]),
            base_z: s.base_pos[2],
            base_vz: s.base_lin_vel_world[2],
            max_torque: s.tau.iter().fold(0.0f64, |m, t| m.max(t.abs())),
            penetration,
        });
    }
    let outcome =
        run.trials()[0].map_or_else(|| "undecided".to_string(), |t| t.outcome.name().into());
    // The last state with the outcome, held for a second of video.
    if let Some((r, cam)) = camera.as_mut() {
        let frame = overlaid_frame(r, cam, &run, o.task, Some(&outcome))?;
        for _ in 0..(fps.round() as usize).max(1) {
            if let Some(w) = video.as_mut() {
                w.push(&frame).map_err(|e| anyhow!("video: {e}"))?;
            }
        }
    }
    if let Some(v) = view.as_mut() {
        let played = run.env().steps() as f64 * dt;
        eprintln!(
            "trial over: {outcome} after {played:.2} s ({:.2} x real time, pauses included); {}",
            played / v.start.elapsed().as_secs_f64(),
            match o.hold {
                Some(s) => format!("the viewer closes in {s} s"),
                None => "close the viewer window to exit".into(),
            }
        );
        v.hold(&run, o.task, &outcome, o.hold)?;
    }
    let (path, frames) = match video {
        Some(w) => {
            let n = w.frames();
            (Some(w.finish().map_err(|e| anyhow!("video: {e}"))?), n)
        }
        None => (None, 0),
    };
    Ok(Played {
        outcome,
        seconds: run.env().steps() as f64 * dt,
        trace,
        video: path,
        frames,
    })
}

/// Writes the joint-acceleration figure `png` and its data as CSV beside it.
pub fn write_accel(played: &Played, title: &str, png: &Path) -> Result<PathBuf> {
    let mut csv = String::from("time_s");
    for (_, name) in TRACED {
        let _ = write!(csv, ",{name}_qacc_rad_s2");
    }
    csv.push_str(",head_height_m,base_z_m,base_vz_m_s,max_torque_nm,penetration_m\n");
    for r in &played.trace {
        let _ = write!(csv, "{:.3}", r.time);
        for v in r.qacc {
            let _ = write!(csv, ",{v:.4}");
        }
        let _ = writeln!(
            csv,
            ",{:.4},{:.4},{:.4},{:.3},{:.5}",
            r.head_height, r.base_z, r.base_vz, r.max_torque, r.penetration
        );
    }
    let csv_path = png.with_extension("csv");
    ahc_atomic::write(&csv_path, csv.as_bytes())?;
    let mut chart = Chart::new(title, "time [s]", "joint acceleration [rad/s^2]");
    for (k, (_, name)) in TRACED.iter().enumerate() {
        let pts = played.trace.iter().map(|r| (r.time, r.qacc[k])).collect();
        chart = chart.with(Series::new(*name, pts));
    }
    chart.write_png(png).map_err(|e| anyhow!("{e}"))?;
    Ok(csv_path)
}

/// A run's policy as a player.
pub struct Player {
    pub policy: Box<dyn EvalPolicy>,
    /// The task it plays by default (its own; recovery for a student).
    pub task: EvalTask,
    /// The simulator settings it plays in: the evaluation's in the policy's own action
    /// convention ([`crate::policy::Loaded::sim_for`]).
    pub sim: ahc_sim::SimConfig,
}

/// The policy of `run` as a [`Player`].
pub fn load_player(run: &Path) -> Result<Player> {
    let eval = EvalConfig::default().sim;
    let loaded = load(run)?;
    let sim = loaded.sim_for(&eval);
    Ok(match loaded {
        Loaded::Teacher(t, kind) => Player {
            sim,
            task: match kind {
                ahc_env::TaskKind::Walk => EvalTask::Locomotion,
                ahc_env::TaskKind::Recover => EvalTask::Recovery,
            },
            policy: Box::new(t),
        },
        Loaded::Student(s, _) => Player {
            policy: Box::new(s),
            task: EvalTask::Recovery,
            sim,
        },
    })
}

pub fn run(a: Args) -> Result<()> {
    if a.video.is_none() && a.accel.is_none() && !a.view {
        return Err(anyhow!(
            "nothing to do: give --view, --video FILE and/or --accel FILE.png"
        ));
    }
    let mut player = load_player(&a.policy)?;
    let task = match a.task {
        Some(TaskArg::Locomotion) => EvalTask::Locomotion,
        Some(TaskArg::Recovery) => EvalTask::Recovery,
        None => player.task,
    };
    let kind: TerrainKind = a.terrain.into();
    eprintln!(
        "playing {} ({task:?} on {kind}, at most {} s)",
        a.policy.display(),
        a.seconds
    );
    let played = play(
        player.policy.as_mut(),
        &PlayOptions {
            task,
            kind,
            seconds: a.seconds,
            seed: a.seed,
            randomization: a.randomization,
            video: a.video.as_deref(),
            view: a.view,
            hold: a.hold,
            size: (a.width, a.height),
            fps: a.fps,
            sim: &player.sim,
        },
    )?;
    println!("trial: {} after {:.2} s", played.outcome, played.seconds);
    if let Some(v) = &played.video {
        println!("video: {} ({} frames)", v.display(), played.frames);
    }
    if let Some(png) = &a.accel {
        let title = format!("Hip and knee joint accelerations ({task:?} on {kind})");
        let csv = write_accel(&played, &title, png)?;
        println!("joint accelerations: {} ({})", png.display(), csv.display());
    }
    Ok(())
}
