//! The options planning takes in the browser, and the replay of a planned path for watching
//! it (in the simulation worker, so in the build the page opens with).

use super::{js_err, strict, to_js};
use crate::assets;
use crate::cosmo_plan as p;
use crate::cpg::{GaitFile, Primitive};
use crate::failure::FailureSet;
use crate::options::PlanOptions;
use wasm_bindgen::prelude::*;

/// The robot, gaits, failures and config that options describe.
pub(super) fn setup(
    robot_text: &str,
    file: &str,
    gait_text: &str,
    options: JsValue,
) -> Result<
    (
        crate::robot::Robot,
        GaitFile,
        FailureSet,
        p::CosmoPlanConfig,
    ),
    JsError,
> {
    let o: PlanOptions = strict(options, "plan options")?;
    let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
    let gaits = GaitFile::read_for(gait_text, "gait", &robot).map_err(js_err)?;
    let (failures, config) = o.config(&robot, &gaits).map_err(js_err)?;
    Ok((robot, gaits, failures, config))
}

/// Replay `primitives` (names) from the start with the plan's options, recording every half's
/// pose every `frame_s` seconds of simulated time (rounded to whole steps, at least one): {poses (Float32Array, frame after frame), poseFloats, times,
/// primitiveStarts, end: {position, pose_hash, diverged}}.
#[wasm_bindgen(js_name = replayFrames)]
pub fn replay_frames(
    robot_text: &str,
    file: &str,
    gait_text: &str,
    options: JsValue,
    primitives: Vec<String>,
    frame_s: f64,
) -> Result<JsValue, JsError> {
    let (robot, gaits, failures, config) = setup(robot_text, file, gait_text, options)?;
    let mut list = Vec::new();
    for name in &primitives {
        list.push(
            name.parse::<Primitive>()
                .map_err(|e: String| JsError::new(&e))?,
        );
    }
    let r = p::replay_frames(&robot, &gaits, &failures, &config, &list, frame_s).map_err(js_err)?;
    let out = js_sys::Object::new();
    let set = |k: &str, v: &JsValue| {
        js_sys::Reflect::set(&out, &k.into(), v)
            .map_err(|_| JsError::new("replay: cannot build the result"))
    };
    set("poses", &js_sys::Float32Array::from(&r.poses[..]).into())?;
    set("poseFloats", &(r.pose_floats as f64).into())?;
    set("times", &js_sys::Float64Array::from(&r.times[..]).into())?;
    set("primitiveStarts", &to_js(&r.primitive_starts)?)?;
    set("end", &to_js(&r.end)?)?;
    Ok(out.into())
}
