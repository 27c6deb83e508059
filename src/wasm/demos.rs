//! Bindings of the teaching demos (`demo`): plain JavaScript objects out.

use super::{js_err, to_js};
use crate::demo;
use crate::plan::basic::{Ball, BasicProblem, Region};
use wasm_bindgen::prelude::*;

/// Obstacles and goal of a basic RRT: flat arrays of balls, K centre coordinates then the
/// radius each.
fn balls<const K: usize>(flat: &[f64]) -> Result<Vec<Ball<K>>, JsError> {
    if !flat.len().is_multiple_of(K + 1) {
        return Err(JsError::new(&format!(
            "balls: {} numbers is not a whole number of {K}-D balls ({} numbers each)",
            flat.len(),
            K + 1
        )));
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

#[allow(clippy::too_many_arguments)]
fn basic<const K: usize>(
    region: &str,
    size: f64,
    obstacles: &[f64],
    goal: &[f64],
    root: &[f64],
    iterations: usize,
    seed: u64,
    stop_at_goal: bool,
) -> Result<JsValue, JsError> {
    if !(size.is_finite() && size > 0.0) || iterations > 100_000 || root.len() != K {
        return Err(JsError::new(
            "basic RRT: size must be positive, iterations at most 100000, the root K numbers",
        ));
    }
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
            return Err(JsError::new(&format!(
                "basic RRT: region must be box or bowl, not '{other}'"
            )))
        }
    };
    let mut p = BasicProblem::new(region);
    p.obstacles = balls::<K>(obstacles)?;
    p.goal = balls::<K>(goal)?.first().copied();
    let mut r = [0.0; K];
    r.copy_from_slice(root);
    if !p.is_free(&r) {
        return Err(JsError::new(
            "basic RRT: the root is outside the region or in an obstacle",
        ));
    }
    to_js(&demo::basic_rrt(&p, r, iterations, seed, stop_at_goal))
}

/// The basic RRT (A2) in 2D or 3D (`dim`), in a box [0, size]^dim or a bowl (the lower half of
/// the ball of diameter `size` whose rim is at height `size`), with ball obstacles and an
/// optional goal ball (flat arrays: centre then radius), grown from `root`.
/// Returns {points, parents, path, reached, iterations}.
#[allow(clippy::too_many_arguments)]
#[wasm_bindgen(js_name = basicRrt)]
pub fn basic_rrt(
    dim: usize,
    region: &str,
    size: f64,
    obstacles: &[f64],
    goal: &[f64],
    root: &[f64],
    iterations: usize,
    seed: u64,
    stop_at_goal: bool,
) -> Result<JsValue, JsError> {
    match dim {
        2 => basic::<2>(
            region,
            size,
            obstacles,
            goal,
            root,
            iterations,
            seed,
            stop_at_goal,
        ),
        3 => basic::<3>(
            region,
            size,
            obstacles,
            goal,
            root,
            iterations,
            seed,
            stop_at_goal,
        ),
        _ => Err(JsError::new("basic RRT: dim must be 2 or 3")),
    }
}

/// The differential-drive robot (E2.9) on a map file's text: {tree, headings, motions,
/// coverage_percent, robot_size}. A malformed map is an error naming its line.
#[wasm_bindgen(js_name = diffDrive)]
pub fn diff_drive(
    map_text: &str,
    file: &str,
    iterations: usize,
    seed: u64,
    goal_bias: f64,
) -> Result<JsValue, JsError> {
    let map = crate::plan::polygon::parse_map(map_text, file).map_err(js_err)?;
    if iterations > 100_000 {
        return Err(JsError::new(
            "differential drive: at most 100000 iterations",
        ));
    }
    to_js(&demo::diff_drive(&map, iterations, seed, goal_bias).map_err(js_err)?)
}

/// PSO (A1) on Ackley's function (E2.8) in `dim` dimensions: {dim, best (per iteration),
/// positions (per iteration, when `keep_positions`), best_point}.
#[wasm_bindgen(js_name = psoAckley)]
pub fn pso_ackley(
    dim: usize,
    particles: usize,
    iterations: usize,
    seed: u64,
    keep_positions: bool,
) -> Result<JsValue, JsError> {
    if !(1..=256).contains(&dim) || iterations > 100_000 {
        return Err(JsError::new(
            "PSO on Ackley: dim from 1 to 256, iterations at most 100000",
        ));
    }
    to_js(&demo::pso_ackley(dim, particles, iterations, seed, keep_positions).map_err(js_err)?)
}

/// Ackley's function at a point (for contour plots).
#[wasm_bindgen]
pub fn ackley(x: &[f64]) -> f64 {
    crate::optimize::functions::ackley(x)
}

/// The text of a shipped obstacle map, by name (open, wall, maze, forest).
#[wasm_bindgen(js_name = shippedMapText)]
pub fn shipped_map_text(name: &str) -> Option<String> {
    crate::assets::SHIPPED_MAPS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| (*t).to_string())
}

/// Ackley's function (2D) on an n × n grid over [−r, r]², rows from y = −r up: for contour
/// plots.
#[wasm_bindgen(js_name = ackleyGrid)]
pub fn ackley_grid(n: usize, r: f64) -> Vec<f64> {
    let n = n.clamp(2, 2000);
    let at = |i: usize| -r + 2.0 * r * i as f64 / (n - 1) as f64;
    (0..n)
        .flat_map(|j| (0..n).map(move |i| crate::optimize::functions::ackley(&[at(i), at(j)])))
        .collect()
}

/// An experiment results file (`cosmo experiment --out`, or `cosmo merge`) checked as `cosmo
/// merge` checks it and turned into the CSV the CLI writes (`--csv`). A file that is not one,
/// or whose units do not match their digests, is an error naming where.
#[wasm_bindgen(js_name = resultsCsv)]
pub fn results_csv(json: &str, file: &str) -> Result<String, JsError> {
    let (r, _) = crate::study::ExperimentResults::from_json(json, file).map_err(js_err)?;
    Ok(crate::study::to_csv(&r))
}

/// Whether a results file's units carry digests (false: written before them, its numbers
/// not checkable against hand edits). The file is checked as [`results_csv`] checks it.
#[wasm_bindgen(js_name = resultsDigested)]
pub fn results_digested(json: &str, file: &str) -> Result<bool, JsError> {
    let (_, sealed) = crate::study::ExperimentResults::from_json(json, file).map_err(js_err)?;
    Ok(sealed == crate::study::Sealed::Yes)
}
