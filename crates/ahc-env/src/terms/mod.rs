//! The reward terms of both tasks, one small struct per term (see `crate::term`).
//!
//! - [`walk`]: the paper's walking table (one group).
//! - [`recover`]: the paper's recovery table in HoST's four groups, with `f_tol`.

pub mod recover;
pub mod walk;

#[cfg(test)]
pub(crate) mod test_support;
