//! Whether this process was started by an MPI launcher (`mpirun`, `mpiexec`, `srun`), read
//! from the environment the launcher sets: Open MPI's `OMPI_COMM_WORLD_SIZE`, PMIx's
//! `PMIX_RANK` (Open MPI 5, Slurm), MPICH/Hydra's `PMI_SIZE`. Needs no MPI library.

/// The variables checked, in order.
pub const LAUNCHER_VARIABLES: [&str; 3] = ["OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"];

/// True when any launcher variable is set (to anything non-empty).
pub fn launched_under_mpi() -> bool {
    launched_with(|name| std::env::var_os(name))
}

/// [`launched_under_mpi`] over a given environment look-up (for tests).
pub fn launched_with(lookup: impl Fn(&str) -> Option<std::ffi::OsString>) -> bool {
    LAUNCHER_VARIABLES
        .iter()
        .any(|name| lookup(name).is_some_and(|v| !v.is_empty()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsString;

    #[test]
    fn open_mpi_variable_means_launched() {
        let env = |name: &str| (name == "OMPI_COMM_WORLD_SIZE").then(|| OsString::from("2"));
        assert!(launched_with(env));
    }

    #[test]
    fn no_or_empty_variables_mean_not_launched() {
        assert!(!launched_with(|_| None));
        assert!(!launched_with(|_| Some(OsString::new())));
    }
}
