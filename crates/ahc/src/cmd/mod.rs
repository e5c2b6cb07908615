//! One module per subcommand.
pub mod bench;
pub mod demo;
pub mod deploy;
pub mod distill;
pub mod env;
pub mod eval;
pub mod export;
pub mod finetune;
pub mod motion;
pub mod report;
pub mod robot;
pub mod rollout;
pub mod sim2sim;
pub mod terrain;
pub mod train;
