//! `cosmo learn`: learn a robot's gaits with PSO (A1) or CMA-ES, every primitive or one, with the
//! evaluations of each iteration in parallel.

use crate::common::{evaluate_on, load_robot, read_input, thread_pool, write_file, PhysicsArgs};
use anyhow::Result;
use cosmo::cpg::GaitFile;
use cosmo::failure::FailureSet;
use cosmo::robot::Robot;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    robot: String,
    /// The primitive to learn, or all the robot has (line-shaped robots: forward, backward).
    #[arg(long, default_value = "all")]
    primitive: String,
    /// Swarm size (PSO) or population (CMA-ES).
    #[arg(long, default_value_t = cosmo::options::LearnOptions::default().particles)]
    particles: usize,
    /// The optimiser: pso (the thesis's) or cmaes.
    #[arg(long, default_value = "pso", value_parser = ["pso", "cmaes"])]
    optimizer: String,
    /// Iterations per primitive.
    #[arg(long, default_value_t = cosmo::options::LearnOptions::default().iterations)]
    iterations: usize,
    /// Broken modules, e.g. 3:fix,5:free (present from the start).
    #[arg(long, default_value = "")]
    fail: String,
    /// A gait file to warm-start from (method §5).
    #[arg(long)]
    warm_start: Option<String>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = cosmo::options::LearnOptions::default().seed)]
    seed: u64,
    /// Worker threads for evaluations (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Simulated seconds per evaluation (T_sim).
    #[arg(long, default_value_t = cosmo::options::LearnOptions::default().seconds)]
    seconds: f64,
    /// The fitness's accuracy bar: a run whose hinges separate further (mm) scores the
    /// worst value, like a diverged one.
    #[arg(long, default_value_t = cosmo::options::LearnOptions::default().max_hinge_separation_mm)]
    max_hinge_separation_mm: f64,
    /// Write the gait file here (default: standard output).
    #[arg(long)]
    out: Option<String>,
    /// Turn off the convergence guard (every new best re-simulated at the reference
    /// physics and at half its step, docs/physics.md).
    #[arg(long)]
    no_guard: bool,
    #[command(flatten)]
    physics: PhysicsArgs,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        robot,
        primitive,
        particles,
        optimizer,
        iterations,
        fail,
        warm_start,
        seed,
        threads,
        seconds,
        max_hinge_separation_mm,
        out,
        no_guard,
        physics,
    } = a;
    let r = load_robot(&robot)?;
    // The flags as the core's options: the same checks and messages as node's and the
    // browser's (the warm start is read here, so its errors name its path).
    let options = cosmo::options::LearnOptions {
        primitives: if primitive == "all" {
            Vec::new()
        } else {
            vec![primitive]
        },
        optimizer,
        particles,
        iterations,
        seed,
        seconds,
        failures: fail,
        max_hinge_separation_mm,
        warm_start: String::new(),
        physics: Some(physics.params()?),
    };
    let (failures, mut config) = options.config(&r)?;
    if no_guard {
        config.guard = None;
    }
    if let Some(path) = &warm_start {
        let text = read_input(path, "gait file")?;
        config.warm_start = Some(GaitFile::read_for(&text, path, &r)?);
    }
    let file = learn(&r, &failures, &config, threads, true)?;
    let json = serde_json::to_string_pretty(&file)? + "\n";
    match out {
        Some(path) => write_file(&path, json)?,
        None => out!("{json}"),
    }
    Ok(())
}

pub(crate) fn learn(
    robot: &Robot,
    failures: &FailureSet,
    config: &cosmo::learn::LearnConfig,
    threads: Option<usize>,
    show_progress: bool,
) -> Result<GaitFile> {
    use indicatif::{ProgressBar, ProgressStyle};
    let pool = thread_pool(threads)?;
    let total = (config.primitives.len() * config.iterations) as u64;
    let bar = if show_progress {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>9} [{bar:30}] {pos}/{len} iterations, best {msg}, {elapsed} elapsed, ETA {eta}",
        )?
        .progress_chars("=> "),
    );
    let started = Instant::now();
    let mut evaluate = |problem: &cosmo::learn::FitnessProblem, batch: &[Vec<f64>]| {
        evaluate_on(&pool, problem, batch)
    };
    let mut report = |p: cosmo::learn::LearnProgress| {
        let rate = p.evaluations as f64 / started.elapsed().as_secs_f64().max(1e-9);
        bar.set_prefix(p.primitive.name());
        bar.set_message(format!("{:+.3} units, {rate:.1} evaluations/s", p.best));
        bar.inc(1);
    };
    let file = cosmo::learn::learn(robot, failures, config, &mut evaluate, &mut report)?;
    bar.finish();
    Ok(file)
}
