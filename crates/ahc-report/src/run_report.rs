//! The standard plots of a run directory (`ahc report RUN`): every chart whose metrics the run
//! logged, plus `report.md` with each plotted metric's start and end (means over the first and
//! last 10 logged iterations).
//!
//! Columns are matched by substring, so a fine-tuning run's per-task columns
//! (`walk/episode_return/task`) land on the same chart as a teacher's (`episode_return/task`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::{Chart, MetricsLog, ReportError, Series};

/// One chart of the report: the columns containing any of `patterns`, each drawn as its
/// trailing mean over `smooth` logged iterations (0: as logged).
struct Plot {
    file: &'static str,
    title: &'static str,
    y_label: &'static str,
    patterns: &'static [&'static str],
    smooth: usize,
}

const PLOTS: &[Plot] = &[
    Plot {
        file: "episode_return.png",
        title: "Episode return per reward group",
        y_label: "return per episode",
        patterns: &["episode_return/"],
        smooth: 0,
    },
    Plot {
        file: "value_loss.png",
        title: "Value loss per critic",
        y_label: "value loss",
        patterns: &["value_loss/"],
        smooth: 0,
    },
    Plot {
        file: "velocity_tracking.png",
        title: "Velocity tracking (walk)",
        y_label: "reward per episode",
        patterns: &["episode_term/track_lin_vel", "episode_term/track_ang_vel"],
        smooth: 0,
    },
    Plot {
        file: "standing.png",
        title: "Recovery: share of episodes standing at the end, final head height",
        y_label: "share / m",
        patterns: &["episode/stood_share", "episode/final_head_height"],
        smooth: 0,
    },
    Plot {
        file: "recovered.png",
        title: "Recovery: fallen starts recovered, all / prone / supine",
        y_label: "share (up at the time-out, no fall after)",
        patterns: &[
            "episode/recovered_share",
            "episode/prone_recovered_share",
            "episode/supine_recovered_share",
        ],
        smooth: 50,
    },
    Plot {
        file: "episode_length.png",
        title: "Episode length",
        y_label: "policy steps",
        patterns: &["episode/length"],
        smooth: 0,
    },
    Plot {
        file: "discriminator.png",
        title: "AMP discriminator output (reference +1, policy -1) and style reward",
        y_label: "D(window) / reward",
        patterns: &["amp/d_reference", "amp/d_policy", "amp/style_reward"],
        smooth: 0,
    },
    Plot {
        file: "gradient_cosine.png",
        title: "Cosine similarity of the walk and recovery actor gradients",
        y_label: "cos(g_walk, g_recover)",
        patterns: &["pcgrad/cos"],
        smooth: 0,
    },
    Plot {
        file: "terrain_level.png",
        title: "Terrain level per task",
        y_label: "mean level",
        patterns: &["terrain/level"],
        smooth: 0,
    },
    Plot {
        file: "distill_loss.png",
        title: "Distillation loss per behavior",
        y_label: "loss",
        patterns: &["distill/loss"],
        smooth: 0,
    },
    Plot {
        file: "throughput.png",
        title: "Throughput",
        y_label: "env steps / s",
        patterns: &["perf/steps_per_second"],
        smooth: 0,
    },
];

/// What [`write`] produced.
#[derive(Debug, Default)]
pub struct Written {
    pub charts: Vec<PathBuf>,
    pub markdown: PathBuf,
    /// The run's Table 2 row, when it is a fine-tuning run.
    pub table2: Option<crate::table2::Row>,
}

/// Mean over this many logged iterations for "start" and "end".
pub const WINDOW: usize = 10;

/// Reads `run/metrics.csv` and writes the charts and `report.md` into `out`.
pub fn write(run: &Path, out: &Path) -> Result<Written, ReportError> {
    let log = MetricsLog::read(&run.join("metrics.csv"))?;
    let mut written = Written::default();
    let mut md = format!(
        "# Training report: {}\n\n{} iterations logged. Start / end = means over the first / last {WINDOW} logged iterations.\n\n| metric | start | end |\n|---|---|---|\n",
        run.display(),
        log.len()
    );
    for plot in PLOTS {
        let cols: Vec<&str> = log
            .columns
            .iter()
            .map(String::as_str)
            .filter(|c| plot.patterns.iter().any(|p| c.contains(p)))
            .collect();
        let series: Vec<Series> = cols
            .iter()
            .filter_map(|c| log.series(c).map(|pts| Series::new(*c, pts)))
            .filter(|s| !s.points.is_empty())
            .collect();
        if series.is_empty() {
            continue;
        }
        // The summary reads the logged column (the series' name before any smoothing).
        for s in &series {
            let start = log.window_mean(&s.name, WINDOW, false).unwrap_or(f64::NAN);
            let end = log.window_mean(&s.name, WINDOW, true).unwrap_or(f64::NAN);
            let _ = writeln!(md, "| `{}` | {start:.4} | {end:.4} |", s.name);
        }
        let mut chart = Chart::new(plot.title, "iteration", plot.y_label);
        chart.series = series
            .into_iter()
            .map(|s| s.trailing_mean(plot.smooth))
            .collect();
        let path = out.join(plot.file);
        chart.write_png(&path)?;
        written.charts.push(path);
    }
    // A run without a config (metrics copied alone) has no Table 2; any other problem with
    // the config is an error that names it.
    let config_path = run.join("config.toml");
    let config = match std::fs::read_to_string(&config_path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(ReportError::io(&config_path, e)),
    };
    let method =
        crate::table2::method_of(&config).map_err(|(line, message)| ReportError::Parse {
            path: config_path.clone(),
            line,
            message,
        })?;
    if let Some(method) = method {
        let name = run.display().to_string();
        written.table2 = crate::table2::row(&name, method, &log);
        if let Some(r) = &written.table2 {
            md.push_str("\n## Gradient conflict (the paper's Table 2 layout)\n\n");
            md.push_str(&crate::table2::markdown(std::slice::from_ref(r)));
        }
    }
    md.push_str("\nCharts:\n\n");
    for c in &written.charts {
        let name = c.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let _ = writeln!(md, "![{name}]({name})");
    }
    written.markdown = out.join("report.md");
    ahc_atomic::write(&written.markdown, md.as_bytes())?;
    Ok(written)
}
