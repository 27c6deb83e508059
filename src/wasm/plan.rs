//! Bindings of planning in the browser's worker pool (method §6.3): a [`Planner`] on the page
//! holds the tree (snapshots as bytes) and asks for propagations; [`PlanWorker`]s in the pool
//! simulate primitives from those bytes (feature `planning`, the full browser build).

use super::replay::setup;
use super::{js_err, to_js};
use crate::cosmo_plan as p;
use crate::plan::Ask;
use wasm_bindgen::prelude::*;

/// A propagated state as JavaScript: {snapshot: Uint8Array, x, y, hash (16 hex digits)}.
fn wire_to_js(w: &p::WireState) -> Result<JsValue, JsError> {
    let out = js_sys::Object::new();
    let set = |k: &str, v: &JsValue| {
        js_sys::Reflect::set(&out, &k.into(), v).map_err(|_| JsError::new("cannot build a state"))
    };
    set(
        "snapshot",
        &js_sys::Uint8Array::from(&w.snapshot[..]).into(),
    )?;
    set("x", &w.position[0].into())?;
    set("y", &w.position[1].into())?;
    set("hash", &format!("{:016x}", w.pose_hash).into())?;
    Ok(out.into())
}

/// A propagated state from JavaScript, as [`wire_to_js`] writes it.
#[derive(serde::Deserialize)]
struct JsWire {
    snapshot: serde_bytes::ByteBuf,
    x: f64,
    y: f64,
    hash: String,
}

/// The CoSMO RRT (A4) with its propagations done by the page's worker pool. `ask` returns
/// null when done, {type: "iterated"} after each finished iteration, or {type: "propagate",
/// vertex, primitives (indices), snapshot}; the results of a propagate go to `tell`, one per
/// primitive in order (null where the simulation diverged). Same options and seed, same tree
/// as `cosmo plan`, bit for bit.
#[wasm_bindgen]
pub struct Planner {
    plan: p::RemotePlan,
    spec_json: String,
    /// What the plan file records it was planned from.
    inputs: p::PlanInputs,
}

#[wasm_bindgen]
impl Planner {
    /// A plan for a robot file's robot with a gait file's gaits; bad options are an error
    /// naming the option.
    #[wasm_bindgen(constructor)]
    pub fn new(
        robot_text: &str,
        file: &str,
        gait_text: &str,
        options: JsValue,
    ) -> Result<Planner, JsError> {
        let (robot, gaits, failures, config) = setup(robot_text, file, gait_text, options)?;
        let plan = p::RemotePlan::new(&robot, &gaits, &failures, &config).map_err(js_err)?;
        let spec_json = serde_json::to_string(plan.spec()).map_err(js_err)?;
        let inputs = p::PlanInputs {
            robot_text: robot.to_text(),
            gait: gaits,
        };
        Ok(Planner {
            plan,
            spec_json,
            inputs,
        })
    }

    /// A planner over a plan built elsewhere (a route's: [`super::goto::RouteSession`]).
    pub(super) fn from_remote(
        plan: p::RemotePlan,
        inputs: p::PlanInputs,
    ) -> Result<Planner, JsError> {
        let spec_json = serde_json::to_string(plan.spec()).map_err(js_err)?;
        Ok(Planner {
            plan,
            spec_json,
            inputs,
        })
    }

    /// The plan.
    pub(super) fn remote(&self) -> &p::RemotePlan {
        &self.plan
    }

    /// What the workers need ([`PlanWorker`]'s constructor), as JSON text.
    pub fn problem(&self) -> String {
        self.spec_json.clone()
    }

    /// Names of the primitives, in the planner's order.
    pub fn primitives(&self) -> Vec<String> {
        self.plan
            .spec()
            .primitives
            .iter()
            .map(|p| p.name().to_string())
            .collect()
    }

    /// The next step (see the type's documentation).
    pub fn ask(&mut self) -> Result<JsValue, JsError> {
        match self.plan.ask() {
            Ask::Done => Ok(JsValue::NULL),
            Ask::Iterated => to_js(&serde_json::json!({ "type": "iterated" })),
            Ask::Propagate(r) => {
                let out = js_sys::Object::new();
                let set = |k: &str, v: &JsValue| {
                    js_sys::Reflect::set(&out, &k.into(), v)
                        .map_err(|_| JsError::new("ask: cannot build the request"))
                };
                set("type", &"propagate".into())?;
                set("vertex", &(r.vertex as f64).into())?;
                let list = js_sys::Array::new();
                for c in r.controls {
                    list.push(&(c as f64).into());
                }
                set("primitives", &list)?;
                let bytes = self
                    .plan
                    .snapshot(r.vertex)
                    .ok_or_else(|| JsError::new("ask: no such vertex"))?;
                set("snapshot", &js_sys::Uint8Array::from(bytes).into())?;
                Ok(out.into())
            }
        }
    }

    /// The results of the last propagate request: an array, per primitive asked for, of a
    /// state ({snapshot, x, y, hash}) or null.
    pub fn tell(&mut self, results: JsValue) -> Result<(), JsError> {
        let list: Vec<Option<JsWire>> = serde_wasm_bindgen::from_value(results)
            .map_err(|e| JsError::new(&format!("tell: {e}")))?;
        let mut states = Vec::with_capacity(list.len());
        for w in list {
            states.push(match w {
                None => None,
                Some(w) => Some(p::WireState {
                    snapshot: w.snapshot.into_vec(),
                    position: [w.x, w.y],
                    pose_hash: u64::from_str_radix(&w.hash, 16)
                        .map_err(|_| JsError::new(&format!("tell: bad hash '{}'", w.hash)))?,
                }),
            });
        }
        self.plan.tell(states);
        Ok(())
    }

    /// Stop at the next iteration boundary (`ask` then returns null).
    pub fn cancel(&mut self) {
        self.plan.cancel();
    }

    /// Iterations finished, and the budget: [done, total].
    pub fn iterations(&self) -> Vec<usize> {
        vec![self.plan.completed(), self.plan.budget()]
    }

    /// Vertices so far.
    #[wasm_bindgen(js_name = vertexCount)]
    pub fn vertex_count(&self) -> usize {
        self.plan.tree().vertices.len()
    }

    /// The vertices from number `from` on, five numbers each: x, y, parent (−1 for the root),
    /// primitive index (−1 for the root), iteration.
    pub fn vertices(&self, from: usize) -> js_sys::Float64Array {
        let mut out = Vec::new();
        for v in self.plan.tree().vertices.iter().skip(from) {
            let (parent, prim) = match v.parent {
                Some((p, c)) => (
                    p as f64,
                    self.plan
                        .spec()
                        .primitives
                        .iter()
                        .position(|q| *q == c)
                        .map_or(-1.0, |i| i as f64),
                ),
                None => (-1.0, -1.0),
            };
            out.extend_from_slice(&[v.point[0], v.point[1], parent, prim, v.iteration as f64]);
        }
        js_sys::Float64Array::from(&out[..])
    }

    /// The pose hash of a vertex (16 hex digits), to check a replay against.
    #[wasm_bindgen(js_name = vertexHash)]
    pub fn vertex_hash(&self, vertex: usize) -> Option<String> {
        use crate::cosmo_plan::Placed;
        self.plan
            .tree()
            .vertices
            .get(vertex)
            .map(|v| format!("{:016x}", v.state.pose_hash()))
    }

    /// Coverage of the tree so far (method §6.4), percent.
    pub fn coverage(&self) -> f64 {
        self.plan
            .area()
            .percent(self.plan.tree().vertices.iter().map(|v| v.point))
    }

    /// The area: [origin x, origin y, size, cells per side].
    pub fn area(&self) -> Vec<f64> {
        let a = self.plan.area();
        vec![a.origin[0], a.origin[1], a.size, a.cells_per_side as f64]
    }

    /// Row-major visited flags of the coverage grid's cells (1/0).
    pub fn cells(&self) -> Vec<u8> {
        self.plan
            .area()
            .visited(self.plan.tree().vertices.iter().map(|v| v.point))
            .into_iter()
            .map(u8::from)
            .collect()
    }

    /// The path from the root to the vertex nearest (x, y): {goal, vertex, end, distance,
    /// primitives (names), vertices}.
    pub fn path(&self, x: f64, y: f64) -> Result<JsValue, JsError> {
        to_js(&p::path_to_goal(self.plan.tree(), [x, y]).map_err(js_err)?)
    }

    /// The plan file, as `cosmo plan --out` writes it (without its timings) and `cosmo replay`
    /// replays it, with the path to (x, y) when both are given.
    pub fn report(&self, x: Option<f64>, y: Option<f64>) -> Result<String, JsError> {
        let goal = x.zip(y).map(|(x, y)| [x, y]);
        let file = p::PlanFile::new(
            self.plan.report(goal).map_err(js_err)?,
            self.inputs.clone(),
            None,
        );
        Ok(file.to_json())
    }
}

/// A pool worker's propagator for one plan (a [`Planner`]'s `problem`).
#[wasm_bindgen]
pub struct PlanWorker {
    propagator: p::Propagator,
}

#[wasm_bindgen]
impl PlanWorker {
    /// Build from a plan's problem text.
    #[wasm_bindgen(constructor)]
    pub fn new(problem_json: &str) -> Result<PlanWorker, JsError> {
        let spec: p::PlanSpec = serde_json::from_str(problem_json)
            .map_err(|e| JsError::new(&format!("plan problem: {e}")))?;
        Ok(PlanWorker {
            propagator: p::Propagator::new(&spec).map_err(js_err)?,
        })
    }

    /// Simulate primitive number `primitive` from a snapshot's bytes for T_prim: the state
    /// ({snapshot, x, y, hash}) or null where the simulation diverged.
    pub fn propagate(&mut self, snapshot: &[u8], primitive: usize) -> Result<JsValue, JsError> {
        match self
            .propagator
            .propagate(snapshot, primitive)
            .map_err(js_err)?
        {
            None => Ok(JsValue::NULL),
            Some(w) => wire_to_js(&w),
        }
    }
}
