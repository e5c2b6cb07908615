//! MPI interop: the `ahc-exchange-check` binary under
//! `mpirun --allow-run-as-root --oversubscribe -np 2` must print, on both ranks, the lines
//! of the hand-computed results and exactly the lines a 2-thread group prints for the same
//! inputs. Needs `mpirun` on PATH (scripts/setup-mpi.sh).
#![cfg(feature = "mpi")]

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::thread;
use std::time::{Duration, Instant};

use ahc_exchange::selfcheck::{BROADCAST_VALUES, CheckReport, run_check};
use ahc_exchange::{MpiExchange, ThreadGroup, launched_under_mpi};

const CHECK_BIN: &str = env!("CARGO_BIN_EXE_ahc-exchange-check");

fn mpirun() -> PathBuf {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|dir| dir.join("mpirun"))
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("mpirun not found on PATH: run scripts/setup-mpi.sh"))
}

/// Runs `cmd` with a wall-clock limit; kills it and panics on a hang.
fn run_with_timeout(mut cmd: Command, secs: u64) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {cmd:?}: {e}"));
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(_)) => return child.wait_with_output().expect("collect output"),
            Ok(None) if start.elapsed() > Duration::from_secs(secs) => {
                let _ = child.kill();
                let out = child.wait_with_output().expect("collect output");
                panic!(
                    "{cmd:?} hung for {secs} s; stdout:\n{}\nstderr:\n{}",
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            Ok(None) => thread::sleep(Duration::from_millis(20)),
            Err(e) => panic!("waiting for {cmd:?}: {e}"),
        }
    }
}

fn mpirun_check(args: &[&str]) -> String {
    let mut cmd = Command::new(mpirun());
    cmd.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "-np",
        "2",
        CHECK_BIN,
    ])
    .args(args);
    let out = run_with_timeout(cmd, 120);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "mpirun failed ({}); stdout:\n{stdout}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The lines starting with `prefix`, ordered by rank (ranks print concurrently).
fn lines_by_rank(stdout: &str, prefix: &str) -> Vec<String> {
    let mut lines: Vec<String> = stdout
        .lines()
        .filter(|l| l.starts_with(prefix))
        .map(str::to_owned)
        .collect();
    lines.sort_by_key(|l| l.split_whitespace().nth(1).map(str::to_owned));
    lines
}

/// What each of 2 ranks must receive, computed by hand from the self-check's inputs.
fn hand_reports() -> Vec<CheckReport> {
    let bcast = BROADCAST_VALUES.to_vec();
    let sums = vec![3.0, 0.5, 0.30000000000000004]; // [1+2, 0+0.5, 0.1+0.2]
    vec![
        CheckReport {
            rank: 0,
            size: 2,
            gathered: Some(vec![vec![1.0, 10.0, -0.25], vec![2.0, 20.0, -1.25]]),
            broadcast: bcast.clone(),
            sums: sums.clone(),
            gathered_f64: Some(vec![vec![0.0, 0.5], vec![1.0, 1.5]]),
        },
        CheckReport {
            rank: 1,
            size: 2,
            gathered: None,
            broadcast: bcast,
            sums,
            gathered_f64: None,
        },
    ]
}

fn thread_lines() -> Vec<String> {
    let handles: Vec<_> = ThreadGroup::new(2)
        .into_iter()
        .map(|mut ex| thread::spawn(move || run_check(&mut ex).expect("thread check")))
        .collect();
    handles
        .into_iter()
        .map(|h| h.join().expect("thread").line())
        .collect()
}

#[test]
fn two_mpi_ranks_match_hand_values_and_the_thread_group() {
    let stdout = mpirun_check(&["--bench", "100000", "3"]);
    let mpi = lines_by_rank(&stdout, "check ");
    let hand: Vec<String> = hand_reports().iter().map(CheckReport::line).collect();
    assert_eq!(mpi, hand, "MPI vs hand values; full output:\n{stdout}");
    assert_eq!(thread_lines(), hand, "threads vs hand values");

    let bench = lines_by_rank(&stdout, "bench ");
    assert_eq!(bench.len(), 2, "one bench line per rank:\n{stdout}");
    for (rank, line) in bench.iter().enumerate() {
        assert!(line.starts_with(&format!("bench rank={rank} size=2 floats=100000 reps=3 ")));
        let ms: f64 = line
            .rsplit("roundtrip_ms=")
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no roundtrip_ms in '{line}'"));
        assert!(ms > 0.0 && ms < 10_000.0, "{line}");
    }
}

#[test]
fn mismatched_calls_fail_on_both_mpi_ranks_and_the_group_goes_on() {
    let stdout = mpirun_check(&["--mismatch"]);
    let lines = lines_by_rank(&stdout, "mismatch ");
    let lengths = "gather: ranks passed buffers of different lengths (rank 0: 3, rank 1: 4)";
    let ops =
        "ranks called different operations in the same round (rank 0: gather, rank 1: barrier)";
    for rank in 0..2 {
        assert!(
            lines.contains(&format!("mismatch rank={rank} lengths_error={lengths}")),
            "{stdout}"
        );
        assert!(
            lines.contains(&format!("mismatch rank={rank} ops_error={ops}")),
            "{stdout}"
        );
    }
}

#[test]
fn the_thread_mode_of_the_binary_prints_the_same_check_lines() {
    let mut cmd = Command::new(CHECK_BIN);
    cmd.args(["--threads", "2", "--mismatch"]);
    let out = run_with_timeout(cmd, 60);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let hand: Vec<String> = hand_reports().iter().map(CheckReport::line).collect();
    assert_eq!(lines_by_rank(&stdout, "check "), hand);
    assert_eq!(lines_by_rank(&stdout, "mismatch ").len(), 4, "{stdout}");
}

#[test]
fn the_check_binary_without_mpirun_runs_as_a_group_of_one() {
    let mut cmd = Command::new(CHECK_BIN);
    for var in ahc_exchange::LAUNCHER_VARIABLES {
        cmd.env_remove(var);
    }
    let out = run_with_timeout(cmd, 60);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let local = run_check(&mut ahc_exchange::Local).unwrap().line();
    assert_eq!(stdout.trim(), local);
    assert!(local.contains("size=1"));
}

#[test]
fn bad_arguments_exit_with_code_2_and_usage() {
    let mut cmd = Command::new(CHECK_BIN);
    cmd.args(["--bench", "many", "3"]);
    let out = run_with_timeout(cmd, 60);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("FLOATS: 'many' is not a non-negative integer")
            && stderr.contains("usage:"),
        "{stderr}"
    );
}

#[test]
fn init_outside_a_launcher_returns_none_without_touching_mpi() {
    assert!(
        !launched_under_mpi(),
        "the test itself must not run under mpirun"
    );
    assert!(MpiExchange::init().unwrap().is_none());
}
