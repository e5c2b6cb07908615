//! One module per subcommand.
pub mod bench;
pub mod env;
pub mod robot;
pub mod rollout;
pub mod terrain;
