//! `ahc-exchange-check`: runs the exchange self-check (and optionally the round-trip
//! benchmark and the error-path check) on every rank, printing one line per rank and step.
//!
//!   mpirun --allow-run-as-root --oversubscribe -np 2 ahc-exchange-check [--bench 1400000 20]
//!   ahc-exchange-check --threads 2 --bench 1400000 20     # the same on a 2-thread group
//!   mpirun ... ahc-exchange-check --mismatch              # mismatched calls must error, not hang
//!
//! Started without `mpirun` or `--threads` it runs as the group of one (`Local`). Exit code 1
//! on an exchange error, 2 on bad arguments.

use std::process::ExitCode;

use ahc_exchange::{
    Exchange, ExchangeError, Local, MpiExchange, ThreadGroup, bench_roundtrip, selfcheck,
};

const USAGE: &str = "usage: ahc-exchange-check [--threads N] [--bench FLOATS REPS] [--mismatch]";

#[derive(Debug, Clone, Copy, Default)]
struct Args {
    threads: Option<usize>,
    bench: Option<(usize, usize)>,
    mismatch: bool,
}

fn parse_args(args: &[String]) -> Result<Args, String> {
    let num = |name: &str, v: Option<&String>| {
        let v = v.ok_or_else(|| format!("{name} is missing"))?;
        v.parse::<usize>()
            .map_err(|_| format!("{name}: '{v}' is not a non-negative integer"))
    };
    let mut out = Args::default();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--threads" => out.threads = Some(num("--threads N", it.next())?.max(1)),
            "--bench" => out.bench = Some((num("FLOATS", it.next())?, num("REPS", it.next())?)),
            "--mismatch" => out.mismatch = true,
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    Ok(out)
}

/// Rank r gathers 3 + r floats, then rank 0 gathers while the others wait at a barrier:
/// both must fail on every rank, and the group must still work afterwards.
fn mismatch(ex: &mut dyn Exchange) -> Result<(), ExchangeError> {
    let rank = ex.rank();
    let lengths = ex.gather(&vec![0.0; 3 + rank]).err();
    let ops = if rank == 0 {
        ex.gather(&[1.0]).err()
    } else {
        ex.barrier().err()
    };
    let show = |e: Option<ExchangeError>| e.map_or_else(|| "none".into(), |e| e.to_string());
    println!("mismatch rank={rank} lengths_error={}", show(lengths));
    println!("mismatch rank={rank} ops_error={}", show(ops));
    ex.barrier()
}

fn run(ex: &mut dyn Exchange, args: Args) -> Result<(), ExchangeError> {
    println!("{}", selfcheck::run_check(ex)?.line());
    if args.mismatch {
        mismatch(ex)?;
    }
    if let Some((floats, reps)) = args.bench {
        let per = bench_roundtrip(ex, floats, reps)?;
        println!(
            "bench rank={} size={} floats={floats} reps={reps} roundtrip_ms={:.3}",
            ex.rank(),
            ex.size(),
            per.as_secs_f64() * 1e3
        );
    }
    Ok(())
}

fn run_threads(n: usize, args: Args) -> Result<(), ExchangeError> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = ThreadGroup::new(n)
            .into_iter()
            .map(|mut ex| scope.spawn(move || run(&mut ex, args)))
            .collect();
        handles.into_iter().enumerate().try_for_each(|(rank, h)| {
            h.join().unwrap_or_else(|_| {
                Err(ExchangeError::WorkerPanicked {
                    rank,
                    message: "see stderr".into(),
                })
            })
        })
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("ahc-exchange-check: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    // Kept until the end of main: dropping it finalizes MPI.
    let mut mpi = None;
    let result = match args.threads {
        Some(n) => run_threads(n, args),
        None => MpiExchange::init().and_then(|m| {
            mpi = m;
            match mpi.as_mut() {
                Some(ex) => run(ex, args),
                None => run(&mut Local, args),
            }
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ahc-exchange-check: {e}");
            ExitCode::from(1)
        }
    }
}
