//! One module per subcommand.
pub mod bench;
pub mod robot;
pub mod rollout;
pub mod terrain;
