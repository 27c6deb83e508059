//! `cosmo bench --learning` and `--planning`: the throughput of learning and of planning on one
//! thread against several, each checking that the thread count changes no result.

use crate::common::{load_gaits, run_on, thread_count, thread_pool};
use anyhow::{bail, Result};
use cosmo::cosmo_plan::{plan_cosmo, CosmoState};
use cosmo::cpg::Primitive;
use cosmo::failure::FailureSet;
use cosmo::plan::Termination;
use cosmo::robot::Robot;
use std::time::Instant;

pub fn bench_learning(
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
