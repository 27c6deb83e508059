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

/// Options of [`simulate`], as a JavaScript object; every field may be left out.
#[derive(Debug, Default, serde::Deserialize)]
#[serde(default, rename_all = "camelCase")]
struct SimulateOptions {
    /// A gait file's text (JSON); empty or absent for the default travelling wave.
    gait: String,
    /// "forward" (default), "backward", "left" or "right".
    primitive: Option<String>,
    /// Simulated seconds (default 15).
    seconds: Option<f64>,
    /// Broken modules, as "3:fix,5:free".
    failures: String,
    /// When the failures happen, in seconds (default 0: from the start).
    fail_at_s: f64,
}

/// Simulate a robot file's robot with `options` (see `SimulateOptions`: gait, primitive,
/// seconds, failures, failAtS). Returns the same report as `cosmo simulate --json`.
#[wasm_bindgen]
pub fn simulate(robot_text: &str, file: &str, options: JsValue) -> Result<JsValue, JsError> {
    let report = simulate_report(robot_text, file, options)?;
    serde_wasm_bindgen::to_value(&report).map_err(js_err)
}

/// As [`simulate`], returning the report as a JSON string (an exact decimal round trip of every
/// float, for comparing with the native CLI).
#[wasm_bindgen(js_name = simulateJson)]
pub fn simulate_json(robot_text: &str, file: &str, options: JsValue) -> Result<String, JsError> {
    let report = simulate_report(robot_text, file, options)?;
    serde_json::to_string(&report).map_err(js_err)
}

fn simulate_report(
    robot_text: &str,
    file: &str,
    options: JsValue,
) -> Result<experiment::SimulationReport, JsError> {
    let o: SimulateOptions = if options.is_undefined() || options.is_null() {
        SimulateOptions::default()
    } else {
        // serde-wasm-bindgen reads only the fields it knows; a misspelt option must not be
        // silently ignored.
        const KNOWN: [&str; 5] = ["gait", "primitive", "seconds", "failures", "failAtS"];
        for key in js_sys::Object::keys(&js_sys::Object::from(options.clone())).iter() {
            let key = key.as_string().unwrap_or_default();
            if !KNOWN.contains(&key.as_str()) {
                return Err(JsError::new(&format!(
                    "simulate options: unknown field `{key}`, expected one of {}",
                    KNOWN.join(", ")
                )));
            }
        }
        serde_wasm_bindgen::from_value(options)
            .map_err(|e| JsError::new(&format!("simulate options: {e}")))?
    };
    let robot = experiment::load_robot(robot_text, file).map_err(js_err)?;
    let primitive: Primitive = o
        .primitive
        .as_deref()
        .unwrap_or("forward")
        .parse()
        .map_err(|e: String| JsError::new(&e))?;
    let failures = FailureSet::parse(&o.failures, &robot).map_err(js_err)?;
    let mut req = SimulateRequest::new(robot);
    req.primitive = primitive;
    req.seconds = o.seconds.unwrap_or(req.seconds);
    req.failures = failures;
    req.fail_at_s = o.fail_at_s;
    if !o.gait.trim().is_empty() {
        let gf = GaitFile::from_json(&o.gait, "gait").map_err(js_err)?;
        req = req.with_gait_file(&gf, primitive).map_err(js_err)?;
    }
    experiment::simulate(&req).map_err(js_err)
}
