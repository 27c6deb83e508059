//! The CLI's entry: the subcommands (each in its own file, with its arguments), the exit
//! status, and the dispatch.

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "cosmo",
    version,
    about = "CoSMO Lab: simulate CoSMO modular robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot file and print a summary.
    Check(crate::check::Args),
    /// Print a robot's physical scene as JSON: bodies, boxes, hinges, excluded contact pairs.
    Scene(crate::scene::Args),
    /// Write a robot as a model file for another simulator: MuJoCo's MJCF (its bodies, boxes
    /// and masses, hinge joints, position servos, contact exclusions, ground, friction, gravity
    /// and time step).
    ///
    /// Of the physics flags, --dt sets the model's time step and --servo-gains its actuators'
    /// kp and kv; rapier's solver settings have no MuJoCo counterpart and change nothing.
    Export(crate::export::Args),
    /// Simulate a robot under a gait.
    Simulate(crate::simulate::Args),
    /// Learn gaits with PSO (A1) for every primitive (or one), in parallel.
    Learn(crate::learn::Args),
    /// Plan with the CoSMO RRT (A4): grow a tree of primitive runs, report coverage and paths.
    Plan(crate::plan::Args),
    /// Plan to a goal and walk there in a world that need not be the model, with failures on
    /// the way detected from the servos and planned around (method §11).
    Route(crate::route::Args),
    /// Measure the failure detector: every single-module failure on walks in seeded perturbed
    /// worlds, and healthy walks for false alarms (method §11.3).
    Detect(crate::detect::Args),
    /// The route study: every single failure on routes in perturbed worlds, recovering on the
    /// move against carrying on, healthy routes as the baseline; sharded and resumable
    /// (method §11.5).
    RouteStudy(crate::route_study::Args),
    /// The route study's shards put together: checked, its table per goal and mode, and a plot
    /// of the times to the goal per failure.
    RouteSummary(crate::route_summary::Args),
    /// Re-run a planned path from the start and check it ends on its vertex, bit for bit.
    Replay(crate::replay::Args),
    /// Plan for the differential-drive robot of E2.9 among a map's polygons.
    PlanDiff(crate::plan_diff::Args),
    /// A robot's failure space (E2.2): count, list or sample its failure states.
    Failures(crate::failures::Args),
    /// Detach a robot's broken modules (A5 step 3), substituting healthy ones where a broken
    /// module holds the robot together; print what happened to each module.
    Detach(crate::detach::Args),
    /// Recover a broken robot (A5): plan, re-learn, detach, re-learn, with each step's coverage.
    Recover(crate::recover::Args),
    /// Run a failure experiment (robots/experiments/README.md): every case's recovery, every
    /// run, with the healthy runs first; whole or one shard of it.
    Experiment(crate::experiment::Args),
    /// Join shard results into the result of the unsharded experiment.
    Merge(crate::merge::Args),
    /// Compare PSO and CMA-ES on a benchmark function at the same evaluation budget.
    OptimizeBench(crate::optimize_bench::OptimizeArgs),
    /// Measure simulation throughput for a robot (default: the 9-module cross), natively.
    Bench(crate::bench::Args),
}

/// Exit status for invalid input (a robot file that does not parse, a bad option value).
const EXIT_INVALID: u8 = 2;

pub fn main() -> ExitCode {
    // Negative numbers are values, not flags, in every subcommand (`--seconds -5` reaches the
    // range check that names it; clap's own hint, "use '-- -5'", would not work). clap does not
    // propagate the setting to subcommands, so it is set on each.
    use clap::{CommandFactory, FromArgMatches};
    let command = Cli::command().mut_subcommands(|c| c.allow_negative_numbers(true));
    let cli = match Cli::from_arg_matches(&command.get_matches()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e:#}");
            ExitCode::from(EXIT_INVALID)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check(a) => crate::check::run(a)?,
        Command::Scene(a) => crate::scene::run(a)?,
        Command::Export(a) => crate::export::run(a)?,
        Command::Simulate(a) => crate::simulate::run(a)?,
        Command::Learn(a) => crate::learn::run(a)?,
        Command::Plan(a) => crate::plan::run(a)?,
        Command::Route(a) => crate::route::run(a)?,
        Command::Detect(a) => crate::detect::run(a)?,
        Command::RouteStudy(a) => crate::route_study::run(a)?,
        Command::RouteSummary(a) => crate::route_summary::run(a)?,
        Command::Replay(a) => return crate::replay::run(a),
        Command::PlanDiff(a) => crate::plan_diff::run(a)?,
        Command::Failures(a) => crate::failures::run(a)?,
        Command::Detach(a) => crate::detach::run(a)?,
        Command::Recover(a) => crate::recover::run(a)?,
        Command::Experiment(a) => crate::experiment::run(a)?,
        Command::Merge(a) => crate::merge::run(a)?,
        Command::OptimizeBench(a) => crate::optimize_bench::optimize(a)?,
        Command::Bench(a) => crate::bench::run(a)?,
    }
    Ok(ExitCode::SUCCESS)
}
