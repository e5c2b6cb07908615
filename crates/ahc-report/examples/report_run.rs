//! `cargo run -p ahc-report --example report_run -- RUN OUT`: the report of a run directory.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (run, out) = (&args[1], &args[2]);
    match ahc_report::run_report::write(run.as_ref(), out.as_ref()) {
        Ok(w) => println!("{}", w.markdown.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1)
        }
    }
}
