//! One module per subcommand.
pub mod bench;
pub mod distill;
pub mod env;
pub mod motion;
pub mod report;
pub mod robot;
pub mod rollout;
pub mod terrain;
pub mod train;
