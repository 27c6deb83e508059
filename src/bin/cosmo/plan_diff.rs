//! `cosmo plan-diff`: plan for the differential-drive robot (E2.9) among a map's polygons.

use crate::common::{read_input, write_file};
use crate::svg::{top_view, TopView};
use anyhow::{Context, Result};
use cosmo::plan::polygon::{parse_map, ObstacleMap};
use cosmo::plan::{plan, CoverageGrid, Status, Termination};
use std::time::Instant;

/// Options of `cosmo plan-diff`.
#[derive(clap::Args)]
pub struct Args {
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
    let text = read_input(arg, "map file")
        .with_context(|| format!("{arg}: not a readable map file (nor is it a shipped map)"))?;
    Ok(parse_map(&text, arg)?)
}

pub fn run(a: Args) -> Result<()> {
    let map = load_map(&a.map)?;
    let options = cosmo::options::PlanDiffOptions {
        iterations: a.iterations,
        seed: a.seed,
        goal_bias: a.goal_bias,
    };
    let (problem, params) = options.setup(&map, &a.map)?;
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
            path_label: "path",
            start: [problem.map.start[0], problem.map.start[1]],
            goal: Some((problem.map.goal, s / 2.0)),
            goal_disc: false,
        })?;
        write_file(out, svg)?;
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
