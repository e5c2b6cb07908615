//! `ahc`: train, evaluate and deploy adaptive humanoid controllers for the Unitree G1.
//!
//! Every subcommand has `--help`. This file only parses arguments and dispatches; each
//! subcommand lives in `cmd/<name>.rs`.

mod cmd;
mod io;
mod policy;
mod scene;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "ahc", version, about = "Adaptive humanoid control (AHC) for the Unitree G1", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The whole pipeline on the cpu preset in a time budget (teachers, distillation, fine-tuning,
    /// evaluation) with a report: the main job.
    Demo(cmd::demo::Args),
    /// Short simulated rollout on the plane and the terrain grid; writes a small report.
    Rollout(cmd::rollout::Args),
    /// Draw the training terrain grid (or the evaluation patches) as a PNG height map.
    Terrain(cmd::terrain::Args),
    /// Print the 20-DoF G1 as built: joints in paper order, limits, gains, bodies.
    Robot(cmd::robot::Args),
    /// A task's observation layout, reward terms and randomization, then a random-action rollout.
    Env(cmd::env::Args),
    /// Train a stage-1 teacher (walk or recover) with PPO into a run directory.
    Train(cmd::train::Args),
    /// Stage 2a: DAgger from the walking and recovery teachers into the MoE student.
    Distill(cmd::distill::Args),
    /// Stage 2b: multi-task PPO fine-tuning of the student (behavior critics, PCGrad; threads or MPI).
    Finetune(cmd::finetune::Args),
    /// The paper's Table 1 evaluation of a teacher, student or fine-tuned policy.
    Eval(cmd::eval::Args),
    /// Write the deployable bundle (ONNX + plain-data policy + deploy.json) of a student run.
    Export(cmd::export::Args),
    /// The exported policy in MuJoCo at dt 0.002 / 500 Hz PD with offsets: the sim-to-sim gap.
    Sim2sim(cmd::sim2sim::Args),
    /// Run the exported policy on a Unitree G1 over DDS (state machine, watchdog, damping).
    Deploy(cmd::deploy::Args),
    /// Teachers -> distillation -> fine-tuning in one run tree, each stage resumable.
    Pipeline(cmd::pipeline::Args),
    /// One evaluation trial of a policy rendered to MP4/GIF, with hip/knee joint accelerations.
    Play(cmd::play::Args),
    /// Reference clips for AMP: generate the built-in library, check and plot a clip.
    Motion(cmd::motion::Args),
    /// PNG charts and a Markdown summary of a run's metrics (returns, value losses, ...).
    Report(cmd::report::Args),
    /// Benchmarks that print comparable ratios.
    Bench(cmd::bench::Args),
}

fn main() {
    let cli = Cli::parse();
    // SAFETY: no other thread exists yet.
    unsafe { ahc_sim::logging::route_to_stderr() };
    let result = match cli.command {
        Command::Rollout(a) => cmd::rollout::run(a),
        Command::Terrain(a) => cmd::terrain::run(a),
        Command::Robot(a) => cmd::robot::run(a),
        Command::Env(a) => cmd::env::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Motion(a) => cmd::motion::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Distill(a) => cmd::distill::run(a),
        Command::Finetune(a) => cmd::finetune::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Sim2sim(a) => cmd::sim2sim::run(a),
        Command::Deploy(a) => cmd::deploy::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Pipeline(a) => cmd::pipeline::run(a),
        Command::Play(a) => cmd::play::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
