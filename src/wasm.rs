//! The WebAssembly adapter (wasm-bindgen): converts values between JavaScript and the
//! [`crate::experiment`] facade, nothing else.

use crate::cpg::{GaitFile, Primitive};
use crate::experiment::{self, SimulateRequest};
use crate::failure::FailureSet;
use wasm_bindgen::prelude::*;

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// Validate a robot file; returns its summary (name, modules, docks, bodies).
#[wasm_bindgen(js_name = checkRobot)]
pub fn check_robot(text: &str, file: &str) -> Result<JsValue, JsError> {
    let r = experiment::load_robot(text, file).map_err(js_err)?;
    let summary = serde_json::json!({
        "name": r.name,
        "modules": r.len(),
        "docks": r.docks.len(),
        "bodies": r.rigid_groups().bodies,
    });
    serde_wasm_bindgen::to_value(&summary).map_err(js_err)
}

/// The text of a shipped robot file, by name.
#[wasm_bindgen(js_name = shippedRobotText)]
pub fn shipped_robot_text(name: &str) -> Option<String> {
    crate::robot::BUILTIN_ROBOTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| (*t).to_string())
}

/// Simulate a robot: `gait_json` a gait file or empty for the default gait; `failures` as
/// "3:fix,5:free". Returns the same report as `cosmo simulate --json`.
#[wasm_bindgen]
pub fn simulate(
    robot_text: &str,
    file: &str,
    gait_json: &str,
    primitive: &str,
    seconds: f64,
    failures: &str,
    fail_at_s: f64,
) -> Result<JsValue, JsError> {
    let report = simulate_report(
        robot_text, file, gait_json, primitive, seconds, failures, fail_at_s,
    )?;
    serde_wasm_bindgen::to_value(&report).map_err(js_err)
}

/// As [`simulate`], returning the report as a JSON string (exact decimal round trip of every
/// float, for comparing with the native CLI).
#[wasm_bindgen(js_name = simulateJson)]
pub fn simulate_json(
    robot_text: &str,
    file: &str,
    gait_json: &str,
    primitive: &str,
    seconds: f64,
    failures: &str,
    fail_at_s: f64,
) -> Result<String, JsError> {
    let report = simulate_report(
        robot_text, file, gait_json, primitive, seconds, failures, fail_at_s,
    )?;
    serde_json::to_string(&report).map_err(js_err)
}

fn simulate_report(
    robot_text: &str,
    file: &str,
    gait_json: &str,
    primitive: &str,
    seconds: f64,
    failures: &str,
    fail_at_s: f64,
) -> Result<experiment::SimulationReport, JsError> {
    let robot = experiment::load_robot(robot_text, file).map_err(js_err)?;
    let primitive: Primitive = primitive.parse().map_err(|e: String| JsError::new(&e))?;
    let failures = FailureSet::parse(failures, &robot).map_err(js_err)?;
    let mut req = SimulateRequest::new(robot);
    req.primitive = primitive;
    req.seconds = seconds;
    req.failures = failures;
    req.fail_at_s = fail_at_s;
    if !gait_json.trim().is_empty() {
        let gf = GaitFile::from_json(gait_json, "gait").map_err(js_err)?;
        req = req.with_gait_file(&gf, primitive).map_err(js_err)?;
    }
    experiment::simulate(&req).map_err(js_err)
}
