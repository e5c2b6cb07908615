//! Table 1 for the zero-action policy (PD toward the default pose), the floor of any policy:
//! `cargo run --release -p ahc-eval --example zero_baseline -- [ENVS_PER_PATCH] [THREADS]`
//! prints the report's markdown, then the comparison with the paper's AHC row.

use ahc_eval::{EvalConfig, ZeroPolicy, compare_markdown, run_table};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |k: usize, default: usize| -> Result<usize, String> {
        std::env::args().nth(k).map_or(Ok(default), |a| {
            a.parse()
                .map_err(|_| format!("argument {k} must be a whole number, got '{a}'"))
        })
    };
    let cfg = EvalConfig {
        envs_per_patch: arg(1, 8)?,
        threads: arg(2, 0)?,
        ..EvalConfig::default()
    };
    let report = run_table(
        &cfg,
        &mut ZeroPolicy {
            multi_behavior: false,
        },
    )?;
    println!("{}", report.to_markdown());
    println!("{}", compare_markdown(&[report]));
    Ok(())
}
