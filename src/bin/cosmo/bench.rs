//! `cosmo bench`: the benchmarks that print their figures: simulation throughput, accuracy,
//! learning and planning throughput, the convergence study; and `cosmo optimize-bench`.

use crate::common::{
    at_least_one, load_gaits, load_robot, run_on, thread_count, thread_pool, PhysicsArgs,
};
use anyhow::{bail, Result};
use cosmo::cosmo_plan::{plan_cosmo, CosmoState};
use cosmo::cpg::Primitive;
use cosmo::failure::FailureSet;
use cosmo::learn::{self, OptimizerChoice, SimulateRequest};
use cosmo::plan::Termination;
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

#[derive(clap::Args)]
pub struct OptimizeArgs {
    /// ackley, sphere or rastrigin.
    #[arg(long, default_value = "ackley", value_parser = ["ackley", "sphere", "rastrigin"])]
    function: String,
    /// Dimensions.
    #[arg(long, default_value_t = 32)]
    dim: usize,
    /// Evaluations per run (20 per iteration for both).
    #[arg(long, default_value_t = 4000)]
    evaluations: usize,
    /// Runs (seeds 0..N) per optimiser.
    #[arg(long, default_value_t = 10)]
    runs: u64,
}

pub fn run(a: Args) -> Result<()> {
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
            physics,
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
                base: physics.params(),
            })?
        }
        Args {
            physics,
            accuracy: true,
            json,
            ..
        } => accuracy_matrix(physics.params(), json)?,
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
            bench_planning(&load_robot(&robot)?, &options, threads, json)?
        }
        Args {
            robot,
            physics,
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
                physics: Some(physics.params()),
                ..Default::default()
            };
            bench_learning(&load_robot(&robot)?, &options, threads, json)?
        }
        Args {
            robot,
            repeats,
            physics,
            json,
            ..
        } => bench(
            &load_robot(&robot)?,
            at_least_one(repeats, "--repeats")?,
            physics.params(),
            json,
        )?,
    }
    Ok(())
}

pub fn optimize(a: OptimizeArgs) -> Result<()> {
    let OptimizeArgs {
        function,
        dim,
        evaluations,
        runs,
    } = a;
    optimize_bench(&function, dim, evaluations, runs)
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

fn bench_learning(
    robot: &Robot,
    options: &cosmo::options::LearnOptions,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    let threads = thread_count(threads)?;
    let (_, config) = options.config(robot)?;
    let mut rows = Vec::new();
    let mut files = Vec::new();
    for t in [1, threads] {
        let started = Instant::now();
        let file = crate::learn::learn(robot, &FailureSet::healthy(), &config, Some(t), false)?;
        let wall = started.elapsed().as_secs_f64();
        let evaluations: u64 = file.primitives.values().map(|g| g.evaluations).sum();
        rows.push((t, evaluations, wall, evaluations as f64 / wall));
        files.push(file);
    }
    let speedup = rows[1].3 / rows[0].3;
    let same = files[0] == files[1];
    if json {
        let runs: Vec<_> = rows
            .iter()
            .map(|&(t, e, w, r)| {
                serde_json::json!({"threads": t, "evaluations": e, "wall_s": w,
                    "evaluations_per_s": r})
            })
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "robot": robot.name, "runs": runs, "speedup": speedup, "same_gait_file": same,
            }))?
        );
    } else {
        outln!(
            "{}: PSO, {} particles × {} iterations of the forward gait ({} s evaluations)",
            robot.name,
            options.particles,
            options.iterations,
            options.seconds
        );
        for &(t, e, w, r) in &rows {
            outln!("  {t} thread(s): {e} evaluations in {w:.2} s, {r:.2} evaluations/s");
        }
        outln!(
            "  speedup {speedup:.2}× with {threads} threads; same gait file: {}",
            if same { "yes" } else { "NO" }
        );
    }
    if !same {
        anyhow::bail!("the gait file depends on the thread count");
    }
    Ok(())
}

/// The most dimensions `optimize-bench` takes: the thesis's benchmark has 32, and CMA-ES keeps a
/// dim × dim covariance (8 MB at 1000).
const MAX_BENCH_DIM: usize = cosmo::limits::BENCH_DIM.hi as usize;

fn optimize_bench(function: &str, dim: usize, evaluations: usize, runs: u64) -> Result<()> {
    use cosmo::optimize::functions::{ackley, rastrigin, sphere};
    if !(1..=MAX_BENCH_DIM).contains(&dim) {
        bail!("--dim {dim}: expected 1 to {MAX_BENCH_DIM} dimensions");
    }
    if evaluations < 20 {
        bail!("--evaluations {evaluations}: at least 20 (one iteration of 20 candidates)");
    }
    if !(1..=10_000).contains(&runs) {
        bail!("--runs {runs}: expected 1 to 10000 seeds");
    }
    let (f, r): (fn(&[f64]) -> f64, f64) = match function {
        "sphere" => (sphere, 5.12),
        "rastrigin" => (rastrigin, 5.12),
        _ => (ackley, 32.768),
    };
    let iterations = evaluations / 20;
    outln!(
        "{function} in {dim} dimensions on [-{r}, {r}], {} evaluations per run (20 per iteration), {runs} seeds",
        iterations * 20
    );
    for choice in [
        OptimizerChoice::Pso(cosmo::optimize::PsoParams::default()),
        OptimizerChoice::Cmaes(cosmo::optimize::CmaesParams {
            population: 20,
            ..Default::default()
        }),
    ] {
        let mut finals = Vec::new();
        for seed in 0..runs {
            let mut o = choice.build(vec![-r; dim], vec![r; dim], seed, None)?;
            for _ in 0..iterations {
                let fit: Vec<f64> = o.ask()?.iter().map(|x| -f(x)).collect();
                o.tell(&fit)?;
            }
            finals.push(-o.best().map_or(f64::INFINITY, |b| b.fitness));
        }
        finals.sort_by(f64::total_cmp);
        let mean = finals.iter().sum::<f64>() / finals.len() as f64;
        outln!(
            "  {:<6} best value: median {:.3e}, mean {:.3e}, best {:.3e}, worst {:.3e}",
            choice.name(),
            finals[finals.len() / 2],
            mean,
            finals[0],
            finals[finals.len() - 1]
        );
    }
    Ok(())
}

/// `cosmo bench --planning`: what a vertex costs (snapshot size and time, restore time), what a
/// nearest-neighbour query costs, and a plan's wall time on one thread and on `threads`.
pub fn bench_planning(
    robot: &Robot,
    options: &cosmo::options::PlanOptions,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    use cosmo::cpg::SineCpg;
    use cosmo::plan::nn::{brute_force_nearest, Neighbours};
    use cosmo::sim::Simulation;
    use rand::{Rng, SeedableRng};
    let gaits = load_gaits(None, robot)?;
    // The budget checked as `cosmo plan` checks it, at the physics the gaits were learned with.
    let (_, config) = options.config(robot, &gaits)?;
    let params = config.params.clone();
    let iterations = options.iterations;
    // A vertex: the robot 5 s into a walk.
    let mut sim = Simulation::new(robot, &FailureSet::healthy(), &params)?;
    sim.run(
        &mut SineCpg::new(gaits.gait(Primitive::Forward, robot.len())?),
        5.0,
    );
    let n = 1000;
    // Taken and dropped: the allocator reuses the same memory (the cost of the copy itself).
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(sim.snapshot());
    }
    let reused_us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    // Taken and kept, as a growing tree keeps them: fresh memory, page faults included.
    let before = crate::heap_bytes();
    let t = Instant::now();
    let snaps: Vec<_> = (0..n).map(|_| sim.snapshot()).collect();
    let snapshot_us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    let snapshot_bytes = crate::heap_bytes().saturating_sub(before) as f64 / n as f64;
    let t = Instant::now();
    for s in &snaps {
        sim.restore(s);
    }
    let restore_us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    drop(snaps);
    // Nearest neighbours in a full-size tree (300 × 10 + 1 vertices over the area).
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let points: Vec<[f64; 2]> = (0..3001)
        .map(|_| [rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0)])
        .collect();
    let mut nn = Neighbours::<2>::new();
    for p in &points {
        nn.add(*p);
    }
    let queries: Vec<[f64; 2]> = (0..10_000)
        .map(|_| [rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0)])
        .collect();
    let t = Instant::now();
    let mut check = 0usize;
    for q in &queries {
        check ^= nn.nearest(q).map_or(0, |(i, _)| i);
    }
    let kd_us = t.elapsed().as_secs_f64() * 1e6 / queries.len() as f64;
    let t = Instant::now();
    for q in &queries {
        check ^= brute_force_nearest(&points, q).map_or(0, |(i, _)| i);
    }
    let brute_us = t.elapsed().as_secs_f64() * 1e6 / queries.len() as f64;
    // Plans.
    let threads = thread_count(threads)?;
    let mut runs = Vec::new();
    let mut trees = Vec::new();
    for t in [1, threads] {
        let pool = thread_pool(Some(t))?;
        let parallel =
            |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| run_on(&pool, n, job);
        let started = Instant::now();
        let plan = plan_cosmo(
            robot,
            &gaits,
            &FailureSet::healthy(),
            &config,
            &parallel,
            Termination::default(),
            &mut |_| {},
        )?;
        let wall = started.elapsed().as_secs_f64();
        let r = plan.report;
        runs.push(serde_json::json!({
            "threads": t,
            "wall_s": wall,
            "vertices": r.vertices.len(),
            "expansions": r.stats.expansions,
            "simulations": r.stats.propagations,
            "expansions_per_s": r.stats.expansions as f64 / wall,
            "simulations_per_s": r.stats.propagations as f64 / wall,
            "coverage_percent": r.coverage_percent,
            // Nearest-neighbour queries: one per iteration.
            "nearest_neighbour_share": kd_us * 1e-6 * r.stats.iterations as f64 / wall,
        }));
        trees.push(r.vertices);
    }
    let same = trees[0] == trees[1];
    let v = serde_json::json!({
        "robot": robot.name,
        "iterations": iterations,
        "snapshot": {"bytes": snapshot_bytes, "snapshot_us": snapshot_us, "snapshot_reused_us": reused_us, "restore_us": restore_us},
        "nearest_neighbour": {"points": points.len(), "kd_tree_us": kd_us, "brute_force_us": brute_us, "check": check},
        "plans": runs,
        "same_tree": same,
    });
    if json {
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!("{}: planning costs", robot.name);
        outln!(
            "  snapshot: {:.1} KB; {reused_us:.1} µs to take into reused memory, {snapshot_us:.1} µs into fresh memory (kept, as a tree keeps them); {restore_us:.1} µs to restore",
            snapshot_bytes / 1024.0
        );
        outln!(
            "  nearest neighbour among {} vertices: k-d tree {kd_us:.2} µs, brute force {brute_us:.2} µs",
            points.len()
        );
        for r in &runs {
            outln!(
                "  {} iterations on {} thread(s): {:.1} s, {} vertices, {:.2} expansions/s, {:.1} simulations/s, coverage {:.2} %, nearest neighbours {:.4} % of the time",
                iterations,
                r["threads"],
                r["wall_s"].as_f64().unwrap_or(0.0),
                r["vertices"],
                r["expansions_per_s"].as_f64().unwrap_or(0.0),
                r["simulations_per_s"].as_f64().unwrap_or(0.0),
                r["coverage_percent"].as_f64().unwrap_or(0.0),
                100.0 * r["nearest_neighbour_share"].as_f64().unwrap_or(0.0)
            );
        }
        outln!("  same tree on both: {}", if same { "yes" } else { "NO" });
    }
    if !same {
        bail!("the tree depends on the thread count");
    }
    Ok(())
}
