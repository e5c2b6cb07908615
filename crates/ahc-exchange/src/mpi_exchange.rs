//! `MpiExchange`: the exchange over MPI's world communicator (rsmpi over the system MPI).
//!
//! One process per rank, started by `mpirun -np N ...`. `MpiExchange::init` initializes MPI
//! once per process, with `MPI_THREAD_SERIALIZED` (the endpoint is `Send` and may be used
//! from a worker thread, one call at a time); dropping it finalizes MPI (drop it on the
//! thread that called `init`, e.g. at the end of `main`, as MPI asks).
//!
//! Each operation first agrees on the operation and the buffer length with an `MPI_Allgather`
//! of two integers, so a mismatch is the same error on every rank instead of a hang or a
//! truncated message (a few microseconds per call); then:
//! `gather` = each rank `MPI_Send`s to rank 0, which `MPI_Recv`s straight into the rank's
//! `[len]` vector (what a linear `MPI_Gather` does for large messages, without the
//! `[size * len]` staging buffer and its copy; messages from one source arrive in order),
//! `broadcast` = `MPI_Bcast` from rank 0 in place, `all_reduce_sum` = `MPI_Allreduce(SUM)`
//! (the reduction order is MPI's: exact for 2 ranks, may differ in the last bit from
//! the thread group's rank-order sum for 3 or more), `barrier` = `MPI_Barrier`.
//! MPI's own failures (a rank that dies) abort the job under Open MPI's default error
//! handler: `mpirun` then ends every rank, nothing hangs.

use mpi::Threading;
use mpi::collective::SystemOperation;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::{Communicator, CommunicatorCollectives, Destination, Equivalence, Root, Source};

use crate::error::{ExchangeError, Op};
use crate::exchange::Exchange;
use crate::launch::launched_under_mpi;

/// The tag of the gather's point-to-point messages.
const GATHER_TAG: i32 = 17;

/// The largest element count one MPI call takes (a C `int`).
const MAX_COUNT: usize = i32::MAX as usize;

/// This process's rank in `MPI_COMM_WORLD`.
pub struct MpiExchange {
    /// Finalizes MPI when dropped.
    universe: Universe,
    rank: usize,
    size: usize,
}

impl std::fmt::Debug for MpiExchange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "MpiExchange {{ rank: {}, size: {} }}",
            self.rank, self.size
        )
    }
}

impl MpiExchange {
    /// Initializes MPI when the process was started by an MPI launcher
    /// ([`launched_under_mpi`]); `Ok(None)` when it was not (run threads or [`crate::Local`]
    /// instead; MPI is then not touched). Errors when MPI was already initialized in this
    /// process (call it once) or offers less than `MPI_THREAD_SERIALIZED`.
    pub fn init() -> Result<Option<MpiExchange>, ExchangeError> {
        if !launched_under_mpi() {
            return Ok(None);
        }
        let (universe, provided) = mpi::initialize_with_threading(Threading::Serialized)
            .ok_or_else(|| {
                ExchangeError::Mpi(
                    "MPI is already initialized in this process (MpiExchange::init may be called once)"
                        .into(),
                )
            })?;
        if provided < Threading::Serialized {
            return Err(ExchangeError::Mpi(format!(
                "the MPI library provides thread level {provided:?}, need Serialized"
            )));
        }
        let world = universe.world();
        let (rank, size) = (world.rank(), world.size());
        let as_usize = |v: i32, what: &str| {
            usize::try_from(v).map_err(|_| ExchangeError::Mpi(format!("negative {what} {v}")))
        };
        Ok(Some(MpiExchange {
            rank: as_usize(rank, "rank")?,
            size: as_usize(size, "size")?,
            universe,
        }))
    }

    fn world(&self) -> SimpleCommunicator {
        self.universe.world()
    }

    /// All ranks learn every rank's operation and length (one `MPI_Allgather` of two
    /// integers), so all reach the same decision: go on, or the same error everywhere.
    fn agree(&self, op: Op, len: usize) -> Result<(), ExchangeError> {
        let mine = [op.code(), len as u64];
        let mut all = vec![0u64; 2 * self.size];
        self.world().all_gather_into(&mine[..], &mut all[..]);
        let ops: Vec<Option<Op>> = all.chunks(2).map(|p| Op::from_code(p[0])).collect();
        if ops.iter().any(|&o| o != Some(op)) {
            return Err(ExchangeError::OpMismatch {
                ops: ops.iter().map(|o| o.unwrap_or(op)).collect(),
            });
        }
        let lengths: Vec<usize> = all.chunks(2).map(|p| p[1] as usize).collect();
        if lengths.iter().any(|&l| l != len) {
            return Err(ExchangeError::LengthMismatch { op, lengths });
        }
        if len > MAX_COUNT {
            return Err(ExchangeError::TooLarge {
                op,
                len,
                max: MAX_COUNT,
            });
        }
        Ok(())
    }

    fn gather_any<T: Equivalence + Copy + Default>(
        &self,
        op: Op,
        local: &[T],
    ) -> Result<Option<Vec<Vec<T>>>, ExchangeError> {
        let len = local.len();
        self.agree(op, len)?;
        let world = self.world();
        if self.rank != 0 {
            world.process_at_rank(0).send_with_tag(local, GATHER_TAG);
            return Ok(None);
        }
        let mut gathered = Vec::with_capacity(self.size);
        gathered.push(local.to_vec());
        for source in 1..self.size {
            let mut v = vec![T::default(); len];
            world
                .process_at_rank(source as i32)
                .receive_into_with_tag(&mut v[..], GATHER_TAG);
            gathered.push(v);
        }
        Ok(Some(gathered))
    }
}

impl Exchange for MpiExchange {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn gather(&mut self, local: &[f32]) -> Result<Option<Vec<Vec<f32>>>, ExchangeError> {
        self.gather_any(Op::Gather, local)
    }

    fn broadcast(&mut self, buf: &mut [f32]) -> Result<(), ExchangeError> {
        self.agree(Op::Broadcast, buf.len())?;
        self.world().process_at_rank(0).broadcast_into(buf);
        Ok(())
    }

    fn all_reduce_sum(&mut self, buf: &mut [f64]) -> Result<(), ExchangeError> {
        self.agree(Op::AllReduceSum, buf.len())?;
        let send = buf.to_vec();
        self.world()
            .all_reduce_into(&send[..], buf, SystemOperation::sum());
        Ok(())
    }

    fn gather_f64(&mut self, local: &[f64]) -> Result<Option<Vec<Vec<f64>>>, ExchangeError> {
        self.gather_any(Op::GatherF64, local)
    }

    fn barrier(&mut self) -> Result<(), ExchangeError> {
        self.agree(Op::Barrier, 0)?;
        self.world().barrier();
        Ok(())
    }
}
