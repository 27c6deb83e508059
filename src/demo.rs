//! The teaching demos as plain data for a viewer: the basic RRT (A2, method §6.1) in 2D and 3D
//! boxes and bowls, the differential-drive robot among polygons (E2.9, method §6.2), and PSO (A1)
//! on Ackley's function (E2.8): 2D with every particle's position per iteration, and the best
//! value per iteration in any dimension. Each is seeded: same inputs, same drawing.

use crate::optimize::functions::ackley;
use crate::optimize::{Optimizer, Pso, PsoParams};
use crate::plan::basic::{Ball, BasicProblem, Region};
use crate::plan::coverage::CoverageGrid;
use crate::plan::polygon::ObstacleMap;
use crate::plan::{plan, RrtParams, Space, Status, Termination, Tree};
use crate::{OptionError, Result};
use serde::Serialize;

/// A tree to draw: vertex points, each vertex's parent (`None` for the root), the path to the
/// goal (or to the vertex nearest it) and whether the goal was reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreeDrawing {
    /// K floats per vertex, flattened.
    pub points: Vec<f64>,
    /// Per vertex, its parent's index, −1 for the root.
    pub parents: Vec<i64>,
    /// Vertex indices from the root to the goal (or the vertex nearest the goal point).
    pub path: Vec<usize>,
    /// Whether a vertex lies in the goal region.
    pub reached: bool,
    /// Iterations run.
    pub iterations: usize,
}

/// Grow the basic RRT (A2: one expansion per iteration) of `problem` from `root` for
/// `iterations`, stopping at the goal if `stop_at_goal`. The tree after n iterations is the
/// first n iterations' part of the tree after more (same seed), so a viewer can step.
pub fn basic_rrt<const K: usize>(
    problem: &BasicProblem<K>,
    root: [f64; K],
    iterations: usize,
    seed: u64,
    stop_at_goal: bool,
) -> TreeDrawing {
    let params = RrtParams {
        max_iterations: iterations,
        max_expansions: 1,
        goal_bias: 0.0,
        seed,
    };
    let t = Termination {
        stop_at_goal,
        cancel: None,
    };
    let tree = plan(problem, root, &params, t, &mut |_| {});
    // The first vertex in the goal (whether or not the plan stopped there), else the one
    // nearest the goal point.
    let first_in_goal = tree.vertices.iter().position(|v| problem.in_goal(&v.point));
    let (reached, end) = match (first_in_goal, problem.goal_point()) {
        (Some(v), _) => (true, Some(v)),
        (None, Some(g)) => (false, Some(tree.nearest(&g))),
        _ => (false, None),
    };
    TreeDrawing::of(&tree, end, reached)
}

impl TreeDrawing {
    /// Draw `tree`, with the path to `end` (none without an end).
    fn of<S, C: Copy, const K: usize>(
        tree: &Tree<S, C, K>,
        end: Option<usize>,
        reached: bool,
    ) -> TreeDrawing {
        TreeDrawing {
            points: tree.vertices.iter().flat_map(|v| v.point).collect(),
            parents: tree
                .vertices
                .iter()
                .map(|v| v.parent.as_ref().map_or(-1, |(p, _)| *p as i64))
                .collect(),
            path: end.map(|e| tree.path_to(e)).unwrap_or_default(),
            reached,
            iterations: tree.stats.iterations,
        }
    }
}

/// A differential-drive plan to draw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffDrawing {
    /// The tree over (x, y): points, parents, path to the goal, reached.
    pub tree: TreeDrawing,
    /// Per vertex, its heading (radians).
    pub headings: Vec<f64>,
    /// Per vertex, the motion from its parent sampled every 0.2 s as x, y pairs (empty for
    /// the root): the arcs the robot drives, not chords.
    pub motions: Vec<Vec<f64>>,
    /// Coverage of the map's 20 × 20 grid (method §6.4), percent.
    pub coverage_percent: f64,
    /// The robot's side, units.
    pub robot_size: f64,
}

/// Plan for the E2.9 robot on `map` (the default robot) with `iterations` and `goal_bias`,
/// stopping at the goal. The start must be free: otherwise an error says so.
pub fn diff_drive(
    map: &ObstacleMap,
    iterations: usize,
    seed: u64,
    goal_bias: f64,
) -> Result<DiffDrawing> {
    // 0 iterations is the demo's "draw the map and the start" (the page calls it so): the
    // options checked as one iteration's, the tree left at its root; more than a plan may take
    // is refused, as `cosmo plan-diff` refuses it.
    let options = crate::options::PlanDiffOptions {
        iterations: iterations.max(1),
        seed,
        goal_bias,
    };
    check_demo_iterations(iterations)?;
    let (problem, mut params) = options.setup(map, &map.name)?;
    params.max_iterations = iterations;
    let t = Termination {
        stop_at_goal: true,
        cancel: None,
    };
    let tree = plan(&problem, map.start, &params, t, &mut |_| {});
    let (reached, end) = match tree.status {
        Status::Reached { vertex } => (true, vertex),
        _ => (false, tree.nearest(&map.goal)),
    };
    let grid = CoverageGrid {
        origin: [0.0, 0.0],
        size: map.size[0].max(map.size[1]),
        cells_per_side: 20,
    };
    let motions = tree
        .vertices
        .iter()
        .map(|v| match v.parent {
            None => Vec::new(),
            Some((p, u)) => {
                let from = tree.vertices[p].state;
                // Sample until the child's pose (a motion stops early in the goal square).
                let mut out = vec![from[0], from[1]];
                let mut k = 1;
                loop {
                    let t = (0.2 * k as f64).min(problem.robot.duration_s);
                    let q = problem.pose_after(&from, u, t);
                    let close = (q[0] - v.state[0]).hypot(q[1] - v.state[1]) < 1e-9;
                    out.extend([q[0], q[1]]);
                    if close || t >= problem.robot.duration_s {
                        break;
                    }
                    k += 1;
                }
                if out[out.len() - 2..] != [v.state[0], v.state[1]] {
                    out.extend([v.state[0], v.state[1]]);
                }
                out
            }
        })
        .collect();
    Ok(DiffDrawing {
        tree: TreeDrawing::of(&tree, Some(end), reached),
        headings: tree.vertices.iter().map(|v| v.state[2]).collect(),
        motions,
        coverage_percent: grid.percent(tree.vertices.iter().map(|v| problem.project(&v.state))),
        robot_size: problem.robot.size,
    })
}

/// The demos' options errors: what the page asked for that is none of its values.
fn bad(option: &'static str, message: impl Into<String>) -> crate::Error {
    OptionError {
        option,
        message: message.into(),
    }
    .into()
}

/// The most iterations a demo runs (a plan's limit, [`crate::limits::PLAN_ITERATIONS`]).
fn check_demo_iterations(iterations: usize) -> Result<()> {
    // 0 draws the problem alone (the demos page calls it so).
    if iterations > 0 {
        crate::limits::PLAN_ITERATIONS.check_count("iterations", iterations)?;
    }
    Ok(())
}

/// Balls from a flat array: K centre coordinates then the radius, each.
fn balls<const K: usize>(what: &'static str, flat: &[f64]) -> Result<Vec<Ball<K>>> {
    if !flat.len().is_multiple_of(K + 1) || flat.iter().any(|x| !x.is_finite()) {
        return Err(bad(
            what,
            format!(
                "{} numbers is not a whole number of {K}-D balls ({} finite numbers each)",
                flat.len(),
                K + 1
            ),
        ));
    }
    Ok(flat
        .chunks_exact(K + 1)
        .map(|c| {
            let mut centre = [0.0; K];
            centre.copy_from_slice(&c[..K]);
            Ball {
                centre,
                radius: c[K],
            }
        })
        .collect())
}

/// The basic RRT demo as the page asks for it: in a `region` ("box": [0, size]^K; "bowl": the
/// lower half of the ball of diameter `size` whose rim is at height `size`), with ball
/// obstacles and an optional goal ball (flat arrays: centre then radius), grown from `root`.
#[allow(clippy::too_many_arguments)]
pub fn basic_rrt_in<const K: usize>(
    region: &str,
    size: f64,
    obstacles: &[f64],
    goal: &[f64],
    root: &[f64],
    iterations: usize,
    seed: u64,
    stop_at_goal: bool,
) -> Result<TreeDrawing> {
    if !(size.is_finite() && size > 0.0) {
        return Err(bad("size", format!("{size}: expected a positive size")));
    }
    check_demo_iterations(iterations)?;
    let root: [f64; K] = root
        .try_into()
        .map_err(|_| bad("root", format!("{} numbers, expected {K}", root.len())))?;
    let region = match region {
        "box" => Region::Box {
            lower: [0.0; K],
            upper: [size; K],
        },
        "bowl" => {
            let mut centre = [size / 2.0; K];
            centre[K - 1] = size;
            Region::Bowl {
                centre,
                radius: size / 2.0,
            }
        }
        other => {
            return Err(bad(
                "region",
                format!("expected box or bowl, not '{other}'"),
            ))
        }
    };
    let mut p = BasicProblem::new(region);
    p.obstacles = balls::<K>("obstacles", obstacles)?;
    p.goal = balls::<K>("goal", goal)?.first().copied();
    if !p.is_free(&root) {
        return Err(bad("root", "outside the region or in an obstacle"));
    }
    Ok(basic_rrt(&p, root, iterations, seed, stop_at_goal))
}

/// PSO on Ackley: per iteration the best value so far, and (kept when `keep_positions`) every
/// particle's position, flattened.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsoTrace {
    /// Dimensions.
    pub dim: usize,
    /// The best value after each iteration.
    pub best: Vec<f64>,
    /// Per iteration (before it is scored), the particles' positions: dim floats each.
    pub positions: Vec<Vec<f64>>,
    /// The best point found.
    pub best_point: Vec<f64>,
}

/// Minimise Ackley's function in `dim` dimensions over [−32.768, 32.768]^dim with PSO.
pub fn pso_ackley(
    dim: usize,
    particles: usize,
    iterations: usize,
    seed: u64,
    keep_positions: bool,
) -> Result<PsoTrace> {
    crate::limits::BENCH_DIM.check_count("dim", dim)?;
    check_demo_iterations(iterations)?;
    let r = 32.768;
    let mut pso = Pso::new(
        PsoParams {
            particles,
            ..PsoParams::default()
        },
        vec![-r; dim],
        vec![r; dim],
        seed,
    )?;
    let mut best = Vec::with_capacity(iterations);
    let mut positions = Vec::new();
    for _ in 0..iterations {
        let batch = pso.ask()?.to_vec();
        if keep_positions {
            positions.push(batch.iter().flatten().copied().collect());
        }
        // PSO maximises; Ackley is minimised.
        let f: Vec<f64> = batch.iter().map(|x| -ackley(x)).collect();
        pso.tell(&f)?;
        best.push(pso.best().map_or(f64::INFINITY, |b| -b.fitness));
    }
    Ok(PsoTrace {
        dim,
        best,
        positions,
        best_point: pso.best().map(|b| b.params.clone()).unwrap_or_default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::basic::{Ball, Region};

    #[test]
    fn a_basic_tree_steps_as_a_prefix_and_reaches_its_goal() {
        let mut p = BasicProblem::new(Region::Box {
            lower: [0.0, 0.0],
            upper: [100.0, 100.0],
        });
        p.goal = Some(Ball {
            centre: [90.0, 90.0],
            radius: 5.0,
        });
        let small = basic_rrt(&p, [10.0, 10.0], 20, 3, false);
        let big = basic_rrt(&p, [10.0, 10.0], 2000, 3, true);
        assert!(big.reached);
        assert_eq!(big.points[..small.points.len()], small.points[..]);
        assert_eq!(big.parents[0], -1);
        // The path runs from the root to a vertex in the goal, each step to a child.
        let last = *big.path.last().unwrap();
        let (x, y) = (big.points[2 * last], big.points[2 * last + 1]);
        assert!((x - 90.0).hypot(y - 90.0) <= 5.0);
        for w in big.path.windows(2) {
            assert_eq!(big.parents[w[1]], w[0] as i64);
        }
    }

    #[test]
    fn a_diff_drive_drawing_follows_arcs_to_its_children() {
        let map = crate::assets::shipped_map("wall").unwrap().unwrap();
        let d = diff_drive(&map, 300, 1, 0.05).unwrap();
        assert!(d.tree.reached);
        for (i, m) in d.motions.iter().enumerate().skip(1) {
            // Every motion ends on its vertex and starts on its parent.
            let p = d.tree.parents[i] as usize;
            assert_eq!(m[..2], d.tree.points[2 * p..2 * p + 2]);
            assert_eq!(m[m.len() - 2..], d.tree.points[2 * i..2 * i + 2]);
        }
        assert!(d.coverage_percent > 0.0);
        let mut blocked = map.clone();
        blocked.start = [-10.0, 50.0, 0.0];
        assert!(diff_drive(&blocked, 10, 1, 0.0).is_err());
    }

    #[test]
    fn pso_on_ackley_improves_and_keeps_positions_in_2d() {
        let t = pso_ackley(2, 10, 30, 5, true).unwrap();
        assert_eq!(t.positions.len(), 30);
        assert_eq!(t.positions[0].len(), 20);
        assert!(t.best.windows(2).all(|w| w[1] <= w[0]));
        assert!(t.best[29] < t.best[0]);
        assert!((ackley(&t.best_point) - t.best[29]).abs() < 1e-12);
        let t32 = pso_ackley(32, 20, 20, 5, false).unwrap();
        assert!(t32.positions.is_empty() && t32.best.len() == 20);
    }

    #[test]
    fn the_basic_demo_names_what_the_page_got_wrong() {
        let ok = basic_rrt_in::<2>(
            "box",
            100.0,
            &[50.0, 50.0, 10.0],
            &[],
            &[5.0, 5.0],
            20,
            1,
            false,
        );
        assert!(ok.is_ok());
        let err = |r: Result<TreeDrawing>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let cases = [
            (
                basic_rrt_in::<2>("cube", 100.0, &[], &[], &[5.0, 5.0], 20, 1, false),
                "region: expected box or bowl",
            ),
            (
                basic_rrt_in::<2>("box", -1.0, &[], &[], &[5.0, 5.0], 20, 1, false),
                "size: -1",
            ),
            (
                basic_rrt_in::<2>("box", 100.0, &[1.0, 2.0], &[], &[5.0, 5.0], 20, 1, false),
                "obstacles: 2 numbers",
            ),
            (
                basic_rrt_in::<2>("box", 100.0, &[], &[], &[5.0], 20, 1, false),
                "root: 1 numbers, expected 2",
            ),
            (
                basic_rrt_in::<2>(
                    "box",
                    100.0,
                    &[5.0, 5.0, 3.0],
                    &[],
                    &[5.0, 5.0],
                    20,
                    1,
                    false,
                ),
                "root: outside the region or in an obstacle",
            ),
            (
                basic_rrt_in::<2>("box", 100.0, &[], &[], &[5.0, 5.0], 200_000, 1, false),
                "iterations = 200000 is out of range",
            ),
        ];
        for (r, want) in cases {
            let e = err(r);
            assert!(e.starts_with(want), "{e}, expected {want}");
        }
    }
}
