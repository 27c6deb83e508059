//! The binding of routes (method §11) for node and the browser: a whole route run in this
//! thread, its plans' primitives one after the other, the report as `cosmo route --json` writes
//! it for the same options, bit for bit.

use super::{js_err, strict};
use crate::assets;
use crate::cpg::GaitFile;
use crate::options::RouteOptions;
use crate::route::GaitLibrary;
use wasm_bindgen::prelude::*;

/// Plan to a goal and walk there (method §11) with a gait file's healthy gaits; the route
/// report as JSON text. Bad options are an error naming the option.
#[wasm_bindgen]
pub fn route(
    robot_text: &str,
    file: &str,
    gait_text: &str,
    options: JsValue,
) -> Result<String, JsError> {
    let o: RouteOptions = strict(options, "route options")?;
    let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
    let gaits = GaitFile::read_for(gait_text, "gait", &robot).map_err(js_err)?;
    let config = o.config(&robot, &gaits).map_err(js_err)?;
    let report = crate::route::route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &config,
        &crate::cosmo_plan::sequential,
        None,
        None,
    )
    .map_err(js_err)?;
    serde_json::to_string_pretty(&report).map_err(js_err)
}
