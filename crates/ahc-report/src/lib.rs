//! Reports people can look at.
//!
//! - [`log`]: a run's `metrics.csv` read back into named series (resumed runs that re-logged an
//!   iteration keep its last row).
//! - [`chart`]: line charts as PNG (axes, labels and a legend in DejaVu Sans, which the set-up
//!   installs with Debian's `fonts-dejavu-core`).
//! - [`run_report`]: the standard plots of a run directory (returns per group, value loss per
//!   critic, discriminator outputs, task metrics, gradient cosine similarity, terrain level).
//! - [`table2`]: the paper's Table 2 (gradient cosine per ablation) from fine-tuning logs.

pub mod chart;
pub mod error;
pub mod font;
pub mod log;
pub mod run_report;
pub mod table2;

pub use chart::{Chart, Series};
pub use error::ReportError;
pub use log::MetricsLog;
