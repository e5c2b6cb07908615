//! One module per subcommand.
pub mod bench;
pub mod bench_distill;
pub mod bench_finetune;
pub mod demo;
pub mod deploy;
pub mod distill;
pub mod env;
pub mod eval;
pub mod export;
pub mod finetune;
pub mod motion;
pub mod pipeline;
pub mod play;
pub mod report;
pub mod robot;
pub mod rollout;
pub mod sim2sim;
pub mod terrain;
pub mod train;

/// The config of run `dir` for `--resume`: its own config.toml, extended to `iterations` when
/// given (written back, with a line on stderr). A resumed run keeps every other setting:
/// `--set` is an error.
pub fn resume_config<C>(
    dir: &std::path::Path,
    sets: &[String],
    iterations: Option<u64>,
    total: impl Fn(&mut C) -> &mut u64,
) -> anyhow::Result<C>
where
    C: serde::Serialize + serde::de::DeserializeOwned,
{
    if !sets.is_empty() {
        anyhow::bail!(
            "--set {}: a resumed run keeps its own config.toml (only --iterations may change, to \
             extend it); start a new run for other settings",
            sets.join(" --set ")
        );
    }
    let mut cfg: C = ahc_train::run_setup::read_config(dir)?;
    if let Some(n) = iterations.filter(|n| *total(&mut cfg) != *n) {
        let path = dir.join("config.toml");
        eprintln!("{}: iterations {} -> {n}", path.display(), total(&mut cfg));
        *total(&mut cfg) = n;
        let text = toml::to_string(&cfg).map_err(|e| anyhow::anyhow!(e))?;
        ahc_atomic::write(&path, text.as_bytes())?;
    }
    Ok(cfg)
}

/// `--list-keys`: prints every `--set` key of `cfg`'s type with its type, its value in `cfg`
/// and the first line of its doc (`ahc_train::overrides::list_keys`). A closed pipe
/// (`ahc train --list-keys | head`) ends the listing quietly.
pub fn print_keys<C>(cfg: &C) -> anyhow::Result<()>
where
    C: schemars::JsonSchema + serde::Serialize,
{
    use std::io::Write;
    let keys = ahc_train::overrides::list_keys(cfg)?;
    let table = ahc_train::overrides::keys_table(&keys);
    match std::io::stdout().lock().write_all(table.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}
