//! Parameter and gradient exchange between task workers (threads or MPI ranks).
