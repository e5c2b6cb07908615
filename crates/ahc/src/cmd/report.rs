//! `ahc report RUN [--out DIR]`: PNG charts and a Markdown summary of a run's metrics.

use std::path::PathBuf;

use anyhow::Result;

#[derive(clap::Args)]
pub struct Args {
    /// A run directory (holding metrics.csv).
    run: PathBuf,
    /// Where to write the charts and report.md (default RUN/report).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let out = a.out.unwrap_or_else(|| a.run.join("report"));
    let w = ahc_report::run_report::write(&a.run, &out)?;
    for c in &w.charts {
        println!("{}", c.display());
    }
    println!("{}", w.markdown.display());
    Ok(())
}
