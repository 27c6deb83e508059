//! Bindings of the teaching demos (`demo`): plain JavaScript objects out.

use super::{js_err, to_js};
use crate::demo;
use wasm_bindgen::prelude::*;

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
        2 => to_js(
            &demo::basic_rrt_in::<2>(
                region,
                size,
                obstacles,
                goal,
                root,
                iterations,
                seed,
                stop_at_goal,
            )
            .map_err(js_err)?,
        ),
        3 => to_js(
            &demo::basic_rrt_in::<3>(
                region,
                size,
                obstacles,
                goal,
                root,
                iterations,
                seed,
                stop_at_goal,
            )
            .map_err(js_err)?,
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

/// What a map's readable lines say, valid map or not: {size, start, goal, obstacles} (the map
/// editor draws it while the user types).
#[wasm_bindgen(js_name = mapSketch)]
pub fn map_sketch(text: &str) -> Result<JsValue, JsError> {
    to_js(&crate::plan::map_edit::sketch(text))
}

/// The map's text with the start at (x, y), heading in degrees.
#[wasm_bindgen(js_name = mapSetStart)]
pub fn map_set_start(text: &str, x: f64, y: f64, heading_degrees: f64) -> String {
    crate::plan::map_edit::set_start(text, x, y, heading_degrees)
}

/// The map's text with the goal at (x, y).
#[wasm_bindgen(js_name = mapSetGoal)]
pub fn map_set_goal(text: &str, x: f64, y: f64) -> String {
    crate::plan::map_edit::set_goal(text, x, y)
}

/// The map's text with an obstacle appended: its vertices as x, y pairs.
#[wasm_bindgen(js_name = mapAddObstacle)]
pub fn map_add_obstacle(text: &str, vertices: &[f64]) -> Result<String, JsError> {
    crate::plan::map_edit::add_obstacle(text, vertices).map_err(js_err)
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

/// The five numbers a box plot draws of `values` ([min, q1, median, q3, max], the CLI's
/// rule); empty for no values.
#[wasm_bindgen(js_name = fiveNumbers)]
pub fn five_numbers(values: &[f64]) -> Vec<f64> {
    crate::study::five_numbers(values).map_or_else(Vec::new, |f| f.to_vec())
}

/// Whether a results file's units carry digests (false: written before them, its numbers
/// not checkable against hand edits). The file is checked as [`results_csv`] checks it.
#[wasm_bindgen(js_name = resultsDigested)]
pub fn results_digested(json: &str, file: &str) -> Result<bool, JsError> {
    let (_, sealed) = crate::study::ExperimentResults::from_json(json, file).map_err(js_err)?;
    Ok(sealed == crate::study::Sealed::Yes)
}
