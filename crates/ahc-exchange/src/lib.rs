//! Parameter and gradient exchange between the fine-tuning task workers.
//!
//! In fine-tuning, one worker per behavior (walk, recover) computes the shared actor's
//! gradient, a flat `[P]` `f32` vector (P ~ 0.1-1.5 M); the main worker gathers them, applies
//! PCGrad, steps the optimizer and broadcasts the new flat `[P]` parameters. [`Exchange`] is
//! that communication, with three transports:
//!
//! - [`Local`]: one worker, size 1; every operation is a no-op or a copy.
//! - [`ThreadGroup::new`]`(n)`: n endpoints for n threads of one process (std `Mutex` +
//!   `Condvar`). A thread that drops its endpoint (returns or panics) makes the others'
//!   calls return [`ExchangeError::PeerGone`] instead of hanging.
//! - `MpiExchange` (feature `mpi`, on by default): one process per rank over
//!   `MPI_COMM_WORLD` (rsmpi 0.8 over the system's Open MPI; `scripts/setup-mpi.sh`
//!   installs it). Build with `--no-default-features` for threads only.
//!
//! # Rank-0 convention
//! Rank 0 is the main worker: gathers arrive there, in rank order with its own vector first;
//! broadcasts start there. All ranks call the same operations in the same order with the
//! same lengths; a different length or operation is the same error on every rank.
//!
//! # Costs (P floats, n ranks)
//! | op | threads | MPI |
//! |---|---|---|
//! | `gather` | each rank copies its `[P]` once (4P bytes), one wake-up | 1 small allgather + a send of 4P bytes from each rank, received in place on rank 0 |
//! | `broadcast` | rank 0 copies once, each other rank copies once | 1 small allgather + `MPI_Bcast` in place |
//! | `all_reduce_sum` | the last rank sums the n vectors, each copies the sum | 1 small allgather + `MPI_Allreduce` |
//! | `gather_f64` | as `gather` | as `gather` |
//! | `barrier` | one wake-up | 1 small allgather + `MPI_Barrier` |
//!
//! [`gather_named`] and [`share_from_root`] carry named values (the workers' metrics rows)
//! and single scalars over any transport.
//!
//! [`bench_roundtrip`] times gather + broadcast (`ahc-exchange-check --bench FLOATS REPS`,
//! under `mpirun` or with `--threads N`). Measured on the 2-core development VM under load,
//! P = 1.4 M, 2 workers: threads 7-18 ms, MPI 48-57 ms (a plain C `MPI_Gather` +
//! `MPI_Bcast` of the same size: 47-63 ms; the VM's shared-memory copies are slow).
//!
//! # Launching under MPI
//! ```text
//! mpirun -np 2 ahc finetune ...                                  # as a normal user
//! mpirun --allow-run-as-root --oversubscribe -np 2 ahc finetune ... # as root, 2 ranks on fewer cores
//! ```
//! The program calls `MpiExchange::init()` once, early in `main`: under a launcher
//! ([`launched_under_mpi`]) it initializes MPI and returns `Some`; otherwise `None` and MPI is
//! never touched, so the same binary runs with threads when started directly. Keep the
//! `MpiExchange` alive until the end of `main` (dropping it finalizes MPI).

mod bench;
mod contribution;
mod error;
mod exchange;
mod launch;
mod local;
#[cfg(feature = "mpi")]
mod mpi_exchange;
mod named;
mod rendezvous;
pub mod selfcheck;
mod thread_group;

pub use bench::{bench_roundtrip, bench_thread_group};
pub use error::{ExchangeError, Op};
pub use exchange::Exchange;
pub use launch::{LAUNCHER_VARIABLES, launched_under_mpi, launched_with};
pub use local::Local;
#[cfg(feature = "mpi")]
pub use mpi_exchange::MpiExchange;
pub use named::{gather_named, share_from_root};
pub use thread_group::{ThreadExchange, ThreadGroup};
