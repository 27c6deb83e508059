//! `cosmo bench`: the benchmarks that print their figures: simulation throughput and accuracy
//! here, learning and planning throughput in `tasks`, the convergence study in
//! `crate::convergence` (`cosmo optimize-bench` is `crate::optimize_bench`).

mod tasks;

use crate::common::{at_least_one, load_robot, PhysicsArgs};
use anyhow::Result;
use cosmo::cpg::Primitive;
use cosmo::learn::{self, SimulateRequest};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    #[arg(default_value = "cross")]
    robot: String,
    /// How many 15 s evaluations to time.
    #[arg(long, default_value_t = 10)]
    repeats: usize,
    #[command(flatten)]
    physics: PhysicsArgs,
    /// Instead of timing one robot, measure accuracy: every shipped robot, every primitive,
    /// 15 s of its default gait each.
    #[arg(long)]
    accuracy: bool,
    /// Instead, measure learning throughput: the same PSO iterations (20 particles, the
    /// robot's forward primitive) on 1 thread and on --threads, evaluations per second.
    #[arg(long, conflicts_with = "accuracy")]
    learning: bool,
    /// Instead, measure planning: snapshot and nearest-neighbour costs, and a CoSMO plan of
    /// --iterations on 1 thread and on --threads.
    #[arg(long, conflicts_with_all = ["accuracy", "learning"])]
    planning: bool,
    /// Instead, the convergence study: the default waves, shipped gaits and --random
    /// seeded random gaits of every shipped robot at a ladder of physics settings, each
    /// against the reference (docs/physics.md).
    #[arg(long, conflicts_with_all = ["accuracy", "learning", "planning"])]
    convergence: bool,
    /// Random gaits per robot (--convergence).
    #[arg(long, default_value_t = 50)]
    random: usize,
    /// Seed of the random gaits (--convergence).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The settings to compare, as HZ,SOLVER,PGS,STAB separated by ';' (--convergence;
    /// default: the built-in ladder).
    #[arg(long)]
    ladder: Option<String>,
    /// The reference setting, HZ,SOLVER,PGS,STAB (--convergence; default 240,20,4,1).
    #[arg(long)]
    reference: Option<String>,
    /// Do not check the reference against half its step (--convergence).
    #[arg(long)]
    skip_reference_check: bool,
    /// Only these robots, comma-separated (--convergence).
    #[arg(long)]
    robots: Option<String>,
    /// Reuse the outcomes of settings already played in this file (--convergence).
    #[arg(long)]
    reuse: Option<String>,
    /// Write every outcome here as JSON (--convergence).
    #[arg(long)]
    out: Option<String>,
    /// PSO iterations (--learning) or RRT iterations (--planning) per measurement.
    #[arg(long, default_value_t = 10)]
    iterations: usize,
    /// Threads to compare with one (--learning, --planning; default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Swarm size (--learning).
    #[arg(long, default_value_t = 20)]
    particles: usize,
    /// Simulated seconds of a learning evaluation (--learning, default 15) or of a
    /// primitive (--planning, default 15).
    #[arg(long)]
    seconds: Option<f64>,
    /// Expansions chained per iteration (--planning).
    #[arg(long, default_value_t = 10)]
    max_expansions: usize,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    // The physics first: a bad flag is named whatever else is wrong with the command.
    let params = a.physics.params()?;
    match a {
        Args {
            convergence: true,
            random,
            seed,
            ladder,
            reference,
            skip_reference_check,
            robots,
            reuse,
            out,
            threads,
            ..
        } => {
            use crate::convergence::{Options, Setting, LADDER, REFERENCE};
            let ladder = match ladder {
                Some(l) => l.split(';').map(Setting::parse).collect::<Result<_>>()?,
                None => LADDER.to_vec(),
            };
            let reference = reference.as_deref().map_or(Ok(REFERENCE), Setting::parse)?;
            crate::convergence::convergence(&Options {
                random,
                seed,
                ladder,
                reference,
                skip_reference_check,
                threads,
                reuse,
                out,
                robots: robots
                    .map(|r| r.split(',').map(|s| s.trim().to_string()).collect())
                    .unwrap_or_default(),
                base: params,
            })?
        }
        Args {
            accuracy: true,
            json,
            ..
        } => accuracy_matrix(params, json)?,
        Args {
            robot,
            planning: true,
            iterations,
            threads,
            seconds,
            max_expansions,
            json,
            ..
        } => {
            let options = cosmo::options::PlanOptions {
                iterations: at_least_one(iterations, "--iterations")?,
                expansions: max_expansions,
                seconds: seconds.unwrap_or(cosmo::options::PlanOptions::default().seconds),
                ..Default::default()
            };
            tasks::bench_planning(&load_robot(&robot)?, &options, threads, json)?
        }
        Args {
            robot,
            learning: true,
            iterations,
            threads,
            particles,
            seconds,
            json,
            ..
        } => {
            let options = cosmo::options::LearnOptions {
                primitives: vec!["forward".into()],
                iterations: at_least_one(iterations, "--iterations")?,
                particles,
                seconds: seconds.unwrap_or(cosmo::options::LearnOptions::default().seconds),
                physics: Some(params),
                ..Default::default()
            };
            tasks::bench_learning(&load_robot(&robot)?, &options, threads, json)?
        }
        Args {
            robot,
            repeats,
            json,
            ..
        } => bench(
            &load_robot(&robot)?,
            at_least_one(repeats, "--repeats")?,
            params,
            json,
        )?,
    }
    Ok(())
}

fn bench(robot: &Robot, repeats: usize, params: SimParams, json: bool) -> Result<()> {
    let mut req = SimulateRequest::new(robot.clone());
    req.params = params;
    let mut times = Vec::with_capacity(repeats);
    // One warm-up evaluation, then the timed ones.
    let r = learn::evaluate(&req)?;
    for _ in 0..repeats {
        let t0 = Instant::now();
        learn::evaluate(&req)?;
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let throughput = req.seconds / median;
    let [pairs, touching, manifolds, points] = learn::contact_profile(&req)?;
    let groups = robot.rigid_groups();
    if json {
        let v = serde_json::json!({
            "robot": robot.name,
            "repeats": repeats,
            "dt_s": req.params.dt_s,
            "solver_iterations": req.params.solver_iterations,
            "steps": r.steps,
            "median_ms_per_evaluation": median * 1e3,
            "min_ms_per_evaluation": times[0] * 1e3,
            "max_ms_per_evaluation": times[times.len() - 1] * 1e3,
            "simulated_seconds_per_wall_second": throughput,
            "us_per_step": median / r.steps as f64 * 1e6,
            "mean_contact_pairs": pairs,
            "mean_touching_pairs": touching,
            "mean_manifolds": manifolds,
            "mean_contact_points": points,
            "max_hinge_separation_mm": r.accuracy.max_hinge_separation_m * 1e3,
            "max_tracking_error_rad": r.accuracy.max_tracking_error_rad,
            "rms_tracking_error_rad": r.accuracy.rms_tracking_error_rad,
            "progress_units": r.progress,
            "diverged": r.diverged,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "{}: {} bodies, dt = {:.4} s, {} solver iterations, {} steps per {:.0} s evaluation",
            robot.name,
            groups.bodies,
            req.params.dt_s,
            req.params.solver_iterations,
            r.steps,
            req.seconds
        );
        outln!(
            "  wall time per evaluation: median {:.2} ms (min {:.2}, max {:.2}) over {} runs",
            median * 1e3,
            times[0] * 1e3,
            times[times.len() - 1] * 1e3,
            repeats
        );
        outln!(
            "  throughput: {:.0} simulated seconds per wall second ({:.1} µs per step)",
            throughput,
            median / r.steps as f64 * 1e6
        );
        outln!(
            "  contacts per step: {pairs:.1} collider pairs, {touching:.1} touching, {manifolds:.1} manifolds, {points:.1} points"
        );
        outln!(
            "  accuracy: hinge separation max {:.3} mm; tracking error max {:.3} rad, rms {:.3} rad; progress {:+.3} units{}",
            r.accuracy.max_hinge_separation_m * 1e3,
            r.accuracy.max_tracking_error_rad,
            r.accuracy.rms_tracking_error_rad,
            r.progress,
            if r.diverged { " (DIVERGED)" } else { "" }
        );
    }
    Ok(())
}

fn accuracy_matrix(params: SimParams, json: bool) -> Result<()> {
    let mut rows = Vec::new();
    let t0 = Instant::now();
    for name in cosmo::robot::builtin_names() {
        let robot = load_robot(name)?;
        for &p in Primitive::for_robot(&robot) {
            let mut req = SimulateRequest::new(robot.clone());
            req.primitive = p;
            req.params = params.clone();
            req.params.track_penetration = true;
            let r = learn::evaluate(&req)?;
            rows.push((name, p, r));
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let worst = |f: &dyn Fn(&learn::Evaluation) -> f64| {
        rows.iter().map(|(_, _, r)| f(r)).fold(0.0, f64::max)
    };
    let max_sep = worst(&|r| r.accuracy.max_hinge_separation_m);
    let max_pen = worst(&|r| r.accuracy.max_penetration_m);
    if json {
        let cases: Vec<_> = rows
            .iter()
            .map(|(n, p, r)| serde_json::json!({"robot": n, "primitive": p, "evaluation": r}))
            .collect();
        let v = serde_json::json!({
            "dt_s": params.dt_s,
            "solver_iterations": params.solver_iterations,
            "max_hinge_separation_mm": max_sep * 1e3,
            "max_penetration_mm": max_pen * 1e3,
            "wall_s": wall,
            "cases": cases,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!(
        "dt = {:.5} s, {} solver iterations, contact prediction {} mm: every shipped robot, every primitive, 15 s",
        params.dt_s,
        params.solver_iterations,
        params.contact_prediction_m * 1e3
    );
    outln!("  robot        primitive  progress  hinge sep  penetration  tracking rms/max");
    for (n, p, r) in &rows {
        outln!(
            "  {:<12} {:<9} {:>+8.3}  {:>6.3} mm  {:>8.3} mm  {:.3}/{:.3} rad{}",
            n,
            p.name(),
            r.progress,
            r.accuracy.max_hinge_separation_m * 1e3,
            r.accuracy.max_penetration_m * 1e3,
            r.accuracy.rms_tracking_error_rad,
            r.accuracy.max_tracking_error_rad,
            if r.diverged { "  DIVERGED" } else { "" }
        );
    }
    outln!(
        "  worst: hinge separation {:.3} mm, penetration {:.3} mm; {:.1} s wall for {} runs",
        max_sep * 1e3,
        max_pen * 1e3,
        wall,
        rows.len()
    );
    Ok(())
}
