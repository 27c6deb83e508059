//! `cosmo plan`, `cosmo plan-diff` and `cosmo replay`: the planners' command-line adapters
//! (arguments, files, progress, JSON, SVG).

use super::svg::{top_view, TopView};
use anyhow::{bail, Context, Result};
use cosmo::cosmo_plan::{
    plan_cosmo, CosmoPlanConfig, CosmoState, PlanFile, PlanInputs, PlanReport,
};
use cosmo::cpg::{GaitFile, Primitive};
use cosmo::failure::FailureSet;
use cosmo::plan::diff::{DiffDriveParams, DiffDriveProblem};
use cosmo::plan::polygon::{parse_map, ObstacleMap};
use cosmo::plan::{plan, CoverageGrid, RrtParams, Status, Termination};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The most worker threads a command takes, as a multiple of the machine's cores: more only
/// queue for the same cores (and ten thousand exhaust what the OS gives a process).
pub const MAX_THREADS_PER_CORE: usize = cosmo::limits::THREADS_PER_CORE;

/// The thread count of `--threads` (default: all cores), from 1 to [`MAX_THREADS_PER_CORE`]
/// times the cores.
pub fn thread_count(threads: Option<usize>) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let Some(t) = threads else { return Ok(cores) };
    let most = MAX_THREADS_PER_CORE * cores;
    if t == 0 || t > most {
        bail!(
            "--threads {t}: expected 1 to {most} ({MAX_THREADS_PER_CORE} per core, {cores} cores)"
        );
    }
    Ok(t)
}

/// A rayon pool of `threads` threads (see [`thread_count`]).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if threads.is_some() {
        builder = builder.num_threads(thread_count(threads)?);
    }
    Ok(builder.build()?)
}

/// The planner's [`cosmo::cosmo_plan::Parallel`] map on a pool: the jobs in parallel,
/// results in order.
pub fn run_on(
    pool: &rayon::ThreadPool,
    n: usize,
    job: &(dyn Fn(usize) -> Option<CosmoState> + Sync),
) -> Vec<Option<CosmoState>> {
    use rayon::prelude::*;
    pool.install(|| (0..n).into_par_iter().map(job).collect())
}

/// A learning batch evaluated in parallel on a pool, results in order.
pub fn evaluate_on(
    pool: &rayon::ThreadPool,
    problem: &cosmo::learn::FitnessProblem,
    batch: &[Vec<f64>],
) -> Vec<cosmo::learn::Fitness> {
    use rayon::prelude::*;
    pool.install(|| batch.par_iter().map(|x| problem.evaluate(x)).collect())
}

/// Parse "X,Y".
pub fn parse_point(s: &str, what: &str) -> Result<[f64; 2]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite()))
        .with_context(|| format!("{what}: '{s}' is not a point X,Y in units"))?;
    Ok([v[0], v[1]])
}

/// A gait file from a path, or the shipped gaits of a shipped robot.
pub fn load_gaits(path: Option<&str>, robot: &Robot) -> Result<GaitFile> {
    match path {
        Some(p) => {
            let text = super::cli::read_input(p, "gait file")?;
            Ok(GaitFile::read_for(&text, p, robot)?)
        }
        None => match cosmo::assets::shipped_gaits(&robot.name) {
            Some(g) => Ok(g?),
            None => bail!(
                "{} is not a shipped robot: give its gaits with --gait GAIT.json",
                robot.name
            ),
        },
    }
}

/// The physics a gait file was learned with, with the physics flags given over it.
pub fn gait_physics(gaits: &GaitFile, flags: &crate::cli::PhysicsArgs) -> Result<SimParams> {
    let p = flags.over(cosmo::learn::recorded_physics(gaits, "gait file")?);
    p.validate()?;
    Ok(p)
}

/// What a plan run measured, beside the plan itself.
#[derive(Serialize)]
struct Measured {
    threads: usize,
    wall_s: f64,
    expansions_per_s: f64,
    /// Seconds of primitive simulation summed over threads, over wall time × threads.
    physics_share: f64,
    /// Heap growth while planning, per vertex (snapshot, k-d tree, memo), bytes.
    bytes_per_vertex: f64,
}

/// Options of `cosmo plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// A robot file, or the name of a shipped robot.
    pub robot: String,
    /// Its gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    pub gait: Option<String>,
    /// RRT iterations.
    #[arg(long, default_value_t = 300)]
    pub iterations: usize,
    /// Expansions chained per iteration while they get closer to the sample.
    #[arg(long, default_value_t = 10)]
    pub max_expansions: usize,
    /// A goal X,Y (units): report the path to the vertex nearest it.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// Broken modules, e.g. 3:fix,5:free (present from the start).
    #[arg(long, default_value = "")]
    pub fail: String,
    /// Seed of the samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads for the primitives of an expansion (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Simulated seconds per primitive (T_prim).
    #[arg(long, default_value_t = 15.0)]
    pub seconds: f64,
    /// Print the plan as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the plan (JSON, with what `cosmo replay` needs) here.
    #[arg(long)]
    pub out: Option<String>,
    /// Draw the tree's top view (SVG) here.
    #[arg(long)]
    pub svg: Option<String>,
    #[command(flatten)]
    pub physics: crate::cli::PhysicsArgs,
}

pub fn plan_cmd(a: PlanArgs) -> Result<()> {
    use indicatif::{ProgressBar, ProgressStyle};
    use rayon::prelude::*;
    let robot = &crate::cli::load_robot(&a.robot)?;
    let failures = FailureSet::parse(&a.fail, robot).context("--fail")?;
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    let config = CosmoPlanConfig {
        rrt: RrtParams {
            max_iterations: a.iterations,
            max_expansions: a.max_expansions,
            goal_bias: 0.0,
            seed: a.seed,
        },
        primitive_seconds: a.seconds,
        params: gait_physics(&gaits, &a.physics)?,
        goal: a
            .goal
            .as_deref()
            .map(|g| parse_point(g, "--goal"))
            .transpose()?,
    };
    let pool = thread_pool(a.threads)?;
    let threads = pool.current_num_threads();
    let physics_ns = AtomicU64::new(0);
    let parallel = |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .map(|i| {
                    let t = Instant::now();
                    let r = job(i);
                    physics_ns.fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
                    r
                })
                .collect()
        })
    };
    let bar = ProgressBar::new(a.iterations as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "plan [{bar:30}] {pos}/{len} iterations, {msg}, {elapsed} elapsed, ETA {eta}",
        )?
        .progress_chars("=> "),
    );
    let heap_before = super::heap_bytes();
    let started = Instant::now();
    let result = plan_cosmo(
        robot,
        &gaits,
        &failures,
        &config,
        &parallel,
        Termination::default(),
        &mut |tree| {
            let area = CoverageGrid::centred(tree.vertices[0].point);
            let pts = tree.vertices.iter().map(|v| v.point);
            bar.set_position(tree.stats.iterations as u64);
            bar.set_message(format!(
                "{} vertices, coverage {:.1} %",
                tree.vertices.len(),
                area.percent(pts)
            ));
        },
    )?;
    let wall = started.elapsed().as_secs_f64();
    let heap_after = super::heap_bytes();
    bar.finish_and_clear();
    let measured = Measured {
        threads,
        wall_s: wall,
        expansions_per_s: result.report.stats.expansions as f64 / wall,
        physics_share: physics_ns.load(Ordering::Relaxed) as f64 * 1e-9 / (wall * threads as f64),
        bytes_per_vertex: heap_after.saturating_sub(heap_before) as f64
            / result.report.vertices.len().max(1) as f64,
    };
    // The plan file (the core's): the report, what it was planned from (so `cosmo replay`
    // needs nothing else), and what this run measured.
    let file = PlanFile {
        report: result.report,
        inputs: PlanInputs {
            robot_text: robot.to_text(),
            gait: gaits,
        },
        measured: Some(serde_json::to_value(&measured)?),
    };
    let m = &measured;
    let report = &file.report;
    let json = file.to_json() + "\n";
    if let Some(path) = &a.out {
        crate::cli::write_file(path, &json)?;
    }
    if let Some(path) = &a.svg {
        let svg = cosmo_svg(report)?;
        crate::cli::write_file(path, svg)?;
    }
    if a.json {
        out!("{json}");
    } else {
        let s = &report.stats;
        outln!(
            "{}{}: {} iterations, {} vertices, coverage {:.2} % of {} cells ({:?})",
            report.robot,
            if report.failures.is_empty() {
                String::new()
            } else {
                format!(" with {}", report.failures)
            },
            s.iterations,
            report.vertices.len(),
            report.coverage_percent,
            report.cells.len(),
            report.status
        );
        outln!(
            "  {} expansions, {} primitive simulations, {} revisits, {} invalid",
            s.expansions,
            s.propagations,
            s.revisits,
            s.invalid
        );
        outln!(
            "  {:.1} s on {} threads, {:.2} expansions/s, {:.0} % of thread time in physics, {:.1} KB per vertex",
            m.wall_s,
            m.threads,
            m.expansions_per_s,
            100.0 * m.physics_share,
            m.bytes_per_vertex / 1024.0
        );
        if let Some(p) = &report.path {
            outln!(
                "  path to ({:.1}, {:.1}): vertex {} at ({:.2}, {:.2}), {:.2} units away, {} primitives: {}",
                p.goal[0],
                p.goal[1],
                p.vertex,
                p.end[0],
                p.end[1],
                p.distance,
                p.primitives.len(),
                p.primitives
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
    Ok(())
}

fn cosmo_svg(r: &PlanReport) -> Result<String> {
    let point = |i: usize| [r.vertices[i].x, r.vertices[i].y];
    let colour = |p: Primitive| Primitive::ALL.iter().position(|q| *q == p).unwrap_or(0);
    top_view(&TopView {
        title: format!(
            "{}{}: {} iterations, {} vertices, coverage {:.1} %",
            r.robot,
            if r.failures.is_empty() {
                String::new()
            } else {
                format!(" ({})", r.failures)
            },
            r.stats.iterations,
            r.vertices.len(),
            r.coverage_percent
        ),
        origin: r.area.origin,
        size: [r.area.size, r.area.size],
        cells: Some((&r.cells, r.area.cells_per_side, r.area.cell_size())),
        obstacles: Vec::new(),
        edges: r
            .edges
            .iter()
            .map(|e| (point(e.from), point(e.to), colour(e.primitive)))
            .collect(),
        legend: Primitive::ALL
            .iter()
            .map(|p| p.name().to_string())
            .collect(),
        path: r
            .path
            .as_ref()
            .map(|p| p.vertices.iter().map(|&v| point(v)).collect())
            .unwrap_or_default(),
        start: point(0),
        goal: r.path.as_ref().map(|p| (p.goal, 1.0)),
    })
}

/// `cosmo replay PLAN.json [--goal X,Y]`: re-run the path from the start in one simulation and
/// check it ends on the planned vertex, bit for bit.
pub fn replay_cmd(path: &str, goal: Option<&str>, json: bool) -> Result<bool> {
    let text = super::cli::read_input(path, "plan file")?;
    let plan = PlanFile::from_json(&text, path)?;
    // The vertex: the given goal's nearest, or the plan's own path's end.
    let target = match goal {
        Some(g) => plan.nearest(parse_point(g, "--goal")?),
        None => match &plan.report.path {
            Some(p) => p.vertex,
            None => bail!("{path}: the plan was planned without a goal (no path): give --goal X,Y"),
        },
    };
    let (r, same) = plan.replay(target)?;
    let planned_hash = &plan.report.vertices[target].pose_hash;
    let planned = [
        plan.report.vertices[target].x,
        plan.report.vertices[target].y,
    ];
    let primitives = &r.primitives;
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "vertex": target,
                "replay": r,
                "planned": {"position": planned, "pose_hash": planned_hash},
                "same_state": same,
            }))?
        );
    } else {
        outln!(
            "replayed {} primitives to vertex {target}: ({:.4}, {:.4}), planned ({:.4}, {:.4}); {}",
            primitives.len(),
            r.position[0],
            r.position[1],
            planned[0],
            planned[1],
            if same {
                "the same state, bit for bit"
            } else {
                "DIFFERENT from the planned state"
            }
        );
    }
    Ok(same)
}

/// Options of `cosmo plan-diff`.
#[derive(clap::Args)]
pub struct PlanDiffArgs {
    /// A map file (maps/README.md), or a shipped map: open, wall, maze, forest.
    pub map: String,
    /// RRT iterations.
    #[arg(long, default_value_t = 300)]
    pub iterations: usize,
    /// Seed of the samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Probability of sampling the goal instead of a uniform point (OMPL's default 0.05).
    #[arg(long, default_value_t = 0.05)]
    pub goal_bias: f64,
    /// Print the tree and path as JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw the top view (SVG) here.
    #[arg(long)]
    pub svg: Option<String>,
}

fn load_map(arg: &str) -> Result<ObstacleMap> {
    if !std::path::Path::new(arg).exists() {
        if let Some(m) = cosmo::assets::shipped_map(arg) {
            return Ok(m?);
        }
    }
    let text = super::cli::read_input(arg, "map file")
        .with_context(|| format!("{arg}: not a readable map file (nor is it a shipped map)"))?;
    Ok(parse_map(&text, arg)?)
}

pub fn plan_diff_cmd(a: PlanDiffArgs) -> Result<()> {
    cosmo::limits::GOAL_BIAS.check("--goal-bias", a.goal_bias)?;
    let map = load_map(&a.map)?;
    let problem = DiffDriveProblem {
        map,
        robot: DiffDriveParams::default(),
    };
    if !problem.is_free(&problem.map.start) {
        bail!(
            "{}:{}: the robot does not fit at the start ({}, {}): it overlaps an obstacle or the edge",
            a.map,
            problem.map.start_line,
            problem.map.start[0],
            problem.map.start[1]
        );
    }
    if !cosmo::limits::PLAN_ITERATIONS.contains(a.iterations as f64) {
        bail!(
            "--iterations {}: expected {} (as cosmo plan)",
            a.iterations,
            cosmo::limits::PLAN_ITERATIONS
        );
    }
    let params = RrtParams {
        max_iterations: a.iterations,
        max_expansions: 1,
        goal_bias: a.goal_bias,
        seed: a.seed,
    };
    let t = Termination {
        stop_at_goal: true,
        cancel: None,
    };
    let started = Instant::now();
    let tree = plan(&problem, problem.map.start, &params, t, &mut |_| {});
    let wall = started.elapsed().as_secs_f64();
    // Coverage (method §6.4) over the space: the thesis's 20 × 20 grid (5-unit cells on 100 × 100).
    let grid = CoverageGrid {
        origin: [0.0, 0.0],
        size: problem.map.size[0].max(problem.map.size[1]),
        cells_per_side: 20,
    };
    let cells = grid.visited(tree.vertices.iter().map(|v| v.point));
    let coverage = grid.percent(tree.vertices.iter().map(|v| v.point));
    let (reached, end) = match tree.status {
        Status::Reached { vertex } => (true, vertex),
        _ => (false, tree.nearest(&problem.map.goal)),
    };
    let path_ids = tree.path_to(end);
    let path: Vec<[f64; 3]> = path_ids.iter().map(|&v| tree.vertices[v].state).collect();
    let controls = tree.controls_to(end);
    if let Some(out) = &a.svg {
        let s = problem.robot.size;
        let svg = top_view(&TopView {
            title: format!(
                "{}: {} iterations, {} vertices, coverage {:.1} %, goal {}",
                problem.map.name,
                tree.stats.iterations,
                tree.vertices.len(),
                coverage,
                if reached { "reached" } else { "not reached" }
            ),
            origin: [0.0, 0.0],
            size: problem.map.size,
            cells: Some((&cells, grid.cells_per_side, grid.cell_size())),
            obstacles: problem
                .map
                .obstacles
                .iter()
                .map(|o| o.vertices.clone())
                .collect(),
            edges: tree
                .edges()
                .map(|(p, c, _)| (tree.vertices[p].point, tree.vertices[c].point, 0))
                .collect(),
            legend: vec!["tree".into()],
            path: path.iter().map(|p| [p[0], p[1]]).collect(),
            start: [problem.map.start[0], problem.map.start[1]],
            goal: Some((problem.map.goal, s / 2.0)),
        })?;
        crate::cli::write_file(out, svg)?;
    }
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "map": problem.map,
                "robot": problem.robot,
                "rrt": params,
                "status": tree.status,
                "reached_goal": reached,
                "coverage_percent": coverage,
                "stats": tree.stats,
                "vertices": tree.vertices.iter().map(|v| v.state).collect::<Vec<_>>(),
                "edges": tree.edges().map(|(p, c, u)| serde_json::json!({"from": p, "to": c, "wheels": [u.0, u.1]})).collect::<Vec<_>>(),
                "path": path,
                "path_controls": controls.iter().map(|u| [u.0, u.1]).collect::<Vec<_>>(),
                "wall_s": wall,
            }))?
        );
    } else {
        outln!(
            "{}: {} after {} iterations, {} vertices; path of {} controls ending at ({:.2}, {:.2}), goal ({}, {}); {:.3} s",
            problem.map.name,
            if reached { "goal reached" } else { "goal NOT reached" },
            tree.stats.iterations,
            tree.vertices.len(),
            controls.len(),
            path.last().map_or(f64::NAN, |p| p[0]),
            path.last().map_or(f64::NAN, |p| p[1]),
            problem.map.goal[0],
            problem.map.goal[1],
            wall
        );
    }
    Ok(())
}

/// `cosmo bench --planning`: what a vertex costs (snapshot size and time, restore time), what a
/// nearest-neighbour query costs, and a plan's wall time on one thread and on `threads`.
pub fn bench_planning(
    robot: &Robot,
    iterations: usize,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    use cosmo::cpg::SineCpg;
    use cosmo::plan::nn::{brute_force_nearest, Neighbours};
    use cosmo::sim::Simulation;
    use rand::{Rng, SeedableRng};
    let gaits = load_gaits(None, robot)?;
    let params = cosmo::learn::recorded_physics(&gaits, "gait file")?;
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
    let before = super::heap_bytes();
    let t = Instant::now();
    let snaps: Vec<_> = (0..n).map(|_| sim.snapshot()).collect();
    let snapshot_us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    let snapshot_bytes = super::heap_bytes().saturating_sub(before) as f64 / n as f64;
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
        let config = CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: iterations,
                ..RrtParams::default()
            },
            params: params.clone(),
            ..CosmoPlanConfig::default()
        };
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

/// Options of `cosmo recover`.
#[derive(clap::Args)]
pub struct RecoverArgs {
    /// A robot file, or the name of a shipped robot.
    pub robot: String,
    /// Its healthy gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    pub gait: Option<String>,
    /// Broken modules, e.g. 1:fix,2:fix.
    #[arg(long)]
    pub fail: String,
    /// The coverage to reach, percent (default: 2 points under the lowest of
    /// --healthy-runs plans of the healthy robot).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Seed of the plans (and, offset per round, of the learning).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// RRT iterations per plan.
    #[arg(long, default_value_t = 300)]
    pub iterations: usize,
    /// Chained expansions per RRT iteration.
    #[arg(long, default_value_t = 10)]
    pub max_expansions: usize,
    /// PSO iterations per primitive per re-learning.
    #[arg(long, default_value_t = 200)]
    pub learn_iterations: usize,
    /// PSO swarm size.
    #[arg(long, default_value_t = 20)]
    pub particles: usize,
    /// Re-learning rounds per phase at most.
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// Healthy plans the threshold is computed from.
    #[arg(long, default_value_t = 3)]
    pub healthy_runs: usize,
    /// How far under the lowest healthy coverage the threshold sits, percentage points.
    #[arg(long, default_value_t = 2.0)]
    pub margin: f64,
    /// Simulated seconds per primitive and per fitness evaluation.
    #[arg(long, default_value_t = 15.0)]
    pub seconds: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub physics: crate::cli::PhysicsArgs,
}

/// `cosmo recover`: A5 with progress on stderr.
pub fn recover_cmd(a: RecoverArgs) -> Result<()> {
    use cosmo::recovery::run::{recover_robot, RecoverConfig, RecoverPhase};
    use cosmo::recovery::RecoveryStep;
    let robot = &crate::cli::load_robot(&a.robot)?;
    let failures = FailureSet::parse(&a.fail, robot).context("--fail")?;
    if failures.is_empty() {
        bail!("--fail: name the broken modules, e.g. 1:fix,2:fix");
    }
    if let Some(t) = a.threshold {
        if !(0.0..=100.0).contains(&t) {
            bail!("--threshold must be a coverage percentage from 0 to 100, not {t}");
        }
    }
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    let config = RecoverConfig {
        plan: CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: a.iterations,
                max_expansions: a.max_expansions,
                seed: a.seed,
                ..RrtParams::default()
            },
            primitive_seconds: a.seconds,
            params: gait_physics(&gaits, &a.physics)?,
            goal: None,
        },
        learn_iterations: a.learn_iterations,
        particles: a.particles,
        seed: a.seed,
        max_rounds: a.rounds,
        threshold_percent: a.threshold,
        healthy_runs: a.healthy_runs,
        margin_percent: a.margin,
        ..RecoverConfig::default()
    };
    // Every number checked before the healthy plans start (crate::limits, as node and the
    // browser check them).
    config.validate()?;
    let pool = thread_pool(a.threads)?;
    let parallel =
        |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| run_on(&pool, n, job);
    let mut evaluate = |problem: &cosmo::learn::FitnessProblem, batch: &[Vec<f64>]| {
        evaluate_on(&pool, problem, batch)
    };
    let started = Instant::now();
    let mut step = 0;
    let report = recover_robot(
        robot,
        &gaits,
        &failures,
        &config,
        &parallel,
        &mut evaluate,
        &cosmo::recovery::run::Memo::default(),
        &mut |phase| {
            step += 1;
            let what = match phase {
                RecoverPhase::HealthyPlan => "planning the healthy robot (threshold)",
                RecoverPhase::Plan => "planning",
                RecoverPhase::Relearn => "re-learning every primitive (warm start)",
            };
            eprintln!(
                "recover [{:>6.1} s] step {step}: {what}",
                started.elapsed().as_secs_f64()
            );
        },
    )?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let r = &report.recovery;
    if !report.healthy_coverage_percent.is_empty() {
        outln!(
            "threshold {:.2} % (healthy plans: {})",
            r.threshold_percent,
            report
                .healthy_coverage_percent
                .iter()
                .map(|c| format!("{c:.2} %"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for s in &r.steps {
        match s {
            RecoveryStep::Plan {
                detached,
                round,
                coverage_percent,
            } => outln!(
                "  plan{}{}: coverage {coverage_percent:.2} %",
                if *detached { " (detached)" } else { "" },
                if *round > 0 {
                    format!(" after re-learning round {round}")
                } else {
                    String::new()
                }
            ),
            RecoveryStep::Relearn { detached, round } => outln!(
                "  re-learn round {round}{}",
                if *detached { " (detached)" } else { "" }
            ),
            RecoveryStep::Detach {
                modules_before,
                modules_after,
                ..
            } => outln!("  detach: {modules_before} → {modules_after} modules"),
        }
    }
    outln!(
        "{} with {}: {:?} (threshold {:.2} %) in {:.0} s",
        robot.name,
        failures,
        r.outcome,
        r.threshold_percent,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
