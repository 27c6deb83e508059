//! `cosmo plan`: plan with the CoSMO RRT (A4), report coverage and paths, write the plan file
//! and its top view.

use crate::common::{
    gait_physics, load_gaits, load_robot, parse_point, thread_pool, write_file, PhysicsArgs,
};
use crate::svg::{top_view, TopView};
use anyhow::Result;
use cosmo::cosmo_plan::{plan_cosmo, CosmoState, PlanFile, PlanInputs, PlanReport};
use cosmo::cpg::Primitive;
use cosmo::plan::{CoverageGrid, Termination};
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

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
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    pub robot: String,
    /// Its gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    pub gait: Option<String>,
    /// RRT iterations.
    #[arg(long, default_value_t = cosmo::options::PlanOptions::default().iterations)]
    pub iterations: usize,
    /// Expansions chained per iteration while they get closer to the sample.
    #[arg(long, default_value_t = cosmo::options::PlanOptions::default().expansions)]
    pub max_expansions: usize,
    /// A goal X,Y (units): report the path to the vertex nearest it.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// Broken modules, e.g. 3:fix,5:free (present from the start).
    #[arg(long, default_value = "")]
    pub fail: String,
    /// Seed of the samples.
    #[arg(long, default_value_t = cosmo::options::PlanOptions::default().seed)]
    pub seed: u64,
    /// Worker threads for the primitives of an expansion (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Simulated seconds per primitive (T_prim).
    #[arg(long, default_value_t = cosmo::options::PlanOptions::default().seconds)]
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
    pub physics: PhysicsArgs,
}

pub fn run(a: Args) -> Result<()> {
    use indicatif::{ProgressBar, ProgressStyle};
    use rayon::prelude::*;
    let robot = &load_robot(&a.robot)?;
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    // The flags as the core's options (the same checks and messages as node's and the
    // browser's), the gait file's physics with the physics flags over it.
    let options = cosmo::options::PlanOptions {
        iterations: a.iterations,
        expansions: a.max_expansions,
        seed: a.seed,
        seconds: a.seconds,
        failures: a.fail.clone(),
        physics: Some(gait_physics(&gaits, &a.physics)?),
    };
    let (failures, mut config) = options.config(robot, &gaits)?;
    config.goal = a
        .goal
        .as_deref()
        .map(|g| parse_point(g, "--goal"))
        .transpose()?;
    config.validate()?;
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
    let heap_before = crate::heap_bytes();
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
    let heap_after = crate::heap_bytes();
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
    let file = PlanFile::new(
        result.report,
        PlanInputs {
            robot_text: robot.to_text(),
            gait: gaits,
        },
        Some(serde_json::to_value(&measured)?),
    );
    let m = &measured;
    let report = &file.report;
    let json = file.to_json() + "\n";
    if let Some(path) = &a.out {
        write_file(path, &json)?;
    }
    if let Some(path) = &a.svg {
        let svg = cosmo_svg(report)?;
        write_file(path, svg)?;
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
        path_label: "path",
        start: point(0),
        goal: r.path.as_ref().map(|p| (p.goal, 1.0)),
        goal_disc: false,
    })
}
