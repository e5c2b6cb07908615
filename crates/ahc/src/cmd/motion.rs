//! `ahc motion`: reference clips for AMP: write the built-in kinematic library, check and plot a
//! clip (Unitree's retargeted LAFAN1 G1 CSV: 36 columns, 30 fps).

use std::path::PathBuf;

use ahc_motion::csv::{LAFAN_FPS, load_csv};
use ahc_motion::dataset::POLICY_HZ;
use anyhow::{Result, bail};

#[derive(clap::Args)]
pub struct Args {
    /// A clip to check (and plot with --plot).
    clip: Option<PathBuf>,
    /// Draw the clip's 20 joint curves into this PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the built-in library (walks at 0.3, 0.6, 1.0 m/s; stand-ups from supine and prone)
    /// as CSV files into this folder.
    #[arg(long)]
    generate: Option<PathBuf>,
    /// Frame rate of the CSV [Hz].
    #[arg(long, default_value_t = LAFAN_FPS)]
    fps: f64,
}

pub fn run(a: Args) -> Result<()> {
    if a.clip.is_none() && a.generate.is_none() {
        bail!("give a clip to check / plot, or --generate DIR (see ahc motion --help)");
    }
    if let Some(dir) = &a.generate {
        for p in ahc_motion::generate::write_library(dir)? {
            println!("wrote {}", p.display());
        }
    }
    if let Some(path) = &a.clip {
        let clip = load_csv(path, a.fps)?;
        clip.validate()?;
        let at_policy = clip.resample(POLICY_HZ);
        println!(
            "{}: {} frames at {} Hz ({:.2} s), {} frames at the policy's {} Hz, {} AMP windows of 5",
            path.display(),
            clip.len(),
            clip.fps,
            clip.duration(),
            at_policy.len(),
            POLICY_HZ,
            at_policy.num_windows(5)
        );
        if let Some(png) = &a.plot {
            ahc_motion::plot::plot_clip(&clip, png)?;
            println!("wrote {}", png.display());
        }
    } else if a.plot.is_some() {
        bail!("--plot needs a clip: ahc motion --plot FILE.png CLIP.csv");
    }
    Ok(())
}
