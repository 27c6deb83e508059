//! The WebAssembly adapter (wasm-bindgen): converts values between JavaScript and the core's
//! entry points (trials and learning, planning, recovery, experiments, the demos), nothing
//! else: the options it receives are the core's types ([`crate::options`]), checked by the core.

use crate::assets;
use crate::cpg::{GaitFile, Primitive};
use crate::failure::FailureSet;
use crate::learn::{self, SimulateRequest};
use crate::options::{LearnOptions, SimulateOptions};
use wasm_bindgen::prelude::*;

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// A value as plain JavaScript: objects as objects (not Maps), numbers as numbers.
fn to_js(v: &impl serde::Serialize) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

/// Read an options object (null or undefined: every default), refusing fields it does not
/// know: serde-wasm-bindgen reads only the fields it knows, and a misspelt option must not be
/// silently ignored. The fields known are the options type's own (those of its default, as it
/// serialises), so no list is kept by hand.
fn strict<T: serde::de::DeserializeOwned + serde::Serialize + Default>(
    options: JsValue,
    what: &str,
) -> Result<T, JsError> {
    if options.is_undefined() || options.is_null() {
        return Ok(T::default());
    }
    let known: Vec<String> = match serde_json::to_value(T::default()) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    };
    for key in js_sys::Object::keys(&js_sys::Object::from(options.clone())).iter() {
        let key = key.as_string().unwrap_or_default();
        if !known.contains(&key) {
            return Err(JsError::new(&format!(
                "{what}: unknown field `{key}`, expected one of {}",
                known.join(", ")
            )));
        }
    }
    serde_wasm_bindgen::from_value(options).map_err(|e| JsError::new(&format!("{what}: {e}")))
}

/// Validate a robot file; returns its summary (name, modules, docks, bodies).
#[wasm_bindgen(js_name = checkRobot)]
pub fn check_robot(text: &str, file: &str) -> Result<JsValue, JsError> {
    let r = assets::load_robot(text, file).map_err(js_err)?;
    let summary = serde_json::json!({
        "name": r.name,
        "modules": r.len(),
        "docks": r.docks.len(),
        "bodies": r.rigid_groups().bodies,
    });
    to_js(&summary)
}

/// The text of a shipped robot file, by name.
#[wasm_bindgen(js_name = shippedRobotText)]
pub fn shipped_robot_text(name: &str) -> Option<String> {
    crate::robot::BUILTIN_ROBOTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| (*t).to_string())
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

/// The request `options` describe for a robot file's robot.
fn request(robot_text: &str, file: &str, options: JsValue) -> Result<SimulateRequest, JsError> {
    let o: SimulateOptions = strict(options, "simulate options")?;
    let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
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
        let gf = GaitFile::read_for(&o.gait, "gait", &req.robot).map_err(js_err)?;
        req = req.with_gait_file(&gf, primitive).map_err(js_err)?;
    }
    Ok(req)
}

fn simulate_report(
    robot_text: &str,
    file: &str,
    options: JsValue,
) -> Result<learn::SimulationReport, JsError> {
    learn::simulate(&request(robot_text, file, options)?).map_err(js_err)
}

/// Names of the shipped robots.
#[wasm_bindgen(js_name = shippedRobots)]
pub fn shipped_robots() -> Vec<String> {
    crate::robot::BUILTIN_ROBOTS
        .iter()
        .map(|(n, _)| (*n).to_string())
        .collect()
}

/// The text of a shipped robot's shipped gait file (robots/gaits), by the robot's name.
#[wasm_bindgen(js_name = shippedGaitText)]
pub fn shipped_gait_text(name: &str) -> Option<String> {
    assets::SHIPPED_GAITS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| (*t).to_string())
}

/// Edge of a module, in metres (one unit of the ground grid).
#[wasm_bindgen(js_name = moduleSize)]
pub fn module_size() -> f64 {
    crate::robot::MODULE_SIZE_M
}

/// The boxes of a module's halves in the module's frame, for drawing: for half A then B, two
/// boxes each as [cx, cy, cz, hx, hy, hz] in metres (centre, half extents): 24 numbers.
#[wasm_bindgen(js_name = halfGeometry)]
pub fn half_geometry() -> Vec<f64> {
    [crate::robot::Half::A, crate::robot::Half::B]
        .iter()
        .flat_map(|&h| crate::sim::scene::half_boxes(h))
        .flat_map(|(c, e)| c.into_iter().chain(e))
        .collect()
}

/// A simulation stepped by the caller, for watching it: the robot of a robot file with the
/// options of [`simulate`] (gait, primitive, failures, failAtS; seconds is ignored).
#[wasm_bindgen]
pub struct LiveSim {
    run: learn::LiveRun,
    gaits: Option<GaitFile>,
    poses: Vec<f32>,
}

#[wasm_bindgen]
impl LiveSim {
    /// Build it; a bad robot file, gait or option is an error that says what and where.
    #[wasm_bindgen(constructor)]
    pub fn new(robot_text: &str, file: &str, options: JsValue) -> Result<LiveSim, JsError> {
        let gait_text = if options.is_object() {
            js_sys::Reflect::get(&options, &"gait".into())
                .ok()
                .and_then(|g| g.as_string())
                .unwrap_or_default()
        } else {
            String::new()
        };
        let run = learn::LiveRun::new(&request(robot_text, file, options)?).map_err(js_err)?;
        let gaits = if gait_text.trim().is_empty() {
            None
        } else {
            Some(GaitFile::read_for(&gait_text, "gait", run.robot()).map_err(js_err)?)
        };
        let poses = vec![0.0; run.pose_floats()];
        Ok(LiveSim { run, gaits, poses })
    }

    /// Play `primitive` ("forward", "backward", "left", "right") from now on: its gait from the
    /// gait file the simulation was built with, or the default wave without one.
    #[wasm_bindgen(js_name = setPrimitive)]
    pub fn set_primitive(&mut self, primitive: &str) -> Result<(), JsError> {
        let p: Primitive = primitive.parse().map_err(|e: String| JsError::new(&e))?;
        let gait = match &self.gaits {
            Some(g) => Some(g.gait(p, self.run.sim().modules()).map_err(js_err)?),
            None => None,
        };
        self.run.set_gait(gait, p).map_err(js_err)
    }

    /// Set module `m`'s hinge now, the robot going on from where it is: `kind` "fix" or "free"
    /// breaks it, "healthy" mends it; anything else, or a module out of range, is an error.
    #[wasm_bindgen(js_name = setFailure)]
    pub fn set_failure(&mut self, m: usize, kind: &str) -> Result<(), JsError> {
        use crate::failure::FailureKind;
        let n = self.run.sim().modules();
        if m >= n {
            return Err(JsError::new(&format!(
                "module {m} out of range: the robot has {n} modules"
            )));
        }
        let failure = match kind {
            "fix" => Some(FailureKind::Fix),
            "free" => Some(FailureKind::Free),
            "healthy" => None,
            _ => {
                return Err(JsError::new(&format!(
                    "unknown hinge state '{kind}': expected fix, free or healthy"
                )))
            }
        };
        self.run.set_failure(m, failure);
        Ok(())
    }

    /// Modules.
    pub fn modules(&self) -> usize {
        self.run.sim().modules()
    }

    /// Each module's label in the robot file, in module order.
    pub fn labels(&self) -> Vec<String> {
        self.run
            .robot()
            .modules
            .iter()
            .map(|m| m.label.clone())
            .collect()
    }

    /// The primitives the robot has (line-shaped robots: forward and backward).
    pub fn primitives(&self) -> Vec<String> {
        Primitive::for_robot(self.run.robot())
            .iter()
            .map(|p| p.name().to_string())
            .collect()
    }

    /// Step size, seconds.
    pub fn dt(&self) -> f64 {
        self.run.sim().params().dt_s
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.run.sim().time_s()
    }

    /// Advance `steps` steps; a divergence is an error naming when and why.
    pub fn advance(&mut self, steps: u32) -> Result<(), JsError> {
        self.run
            .advance(steps)
            .map_err(|d| JsError::new(&format!("the simulation diverged: {d:?}")))
    }

    /// Every half's pose (module order, A then B): x, y, z in metres then the quaternion x, y,
    /// z, w, 7 floats each, in one new Float32Array (the caller may transfer it).
    #[wasm_bindgen(js_name = halfPoses)]
    pub fn half_poses(&mut self) -> js_sys::Float32Array {
        self.run.half_poses(&mut self.poses);
        js_sys::Float32Array::from(&self.poses[..])
    }

    /// The robot's position (centre of mass), units: [x, y].
    pub fn position(&self) -> Vec<f64> {
        self.run.sim().position().to_vec()
    }

    /// Progress along the primitive since the start, units.
    pub fn progress(&self) -> f64 {
        self.run.progress()
    }

    /// Each module's hinge: "healthy", "fixed", "free" or "locked".
    #[wasm_bindgen(js_name = hingeStates)]
    pub fn hinge_states(&self) -> Vec<String> {
        use crate::sim::HingeState;
        self.run
            .sim()
            .hinge_states()
            .map(|h| {
                match h {
                    HingeState::Healthy => "healthy",
                    HingeState::Fixed { .. } => "fixed",
                    HingeState::Free => "free",
                    HingeState::Locked => "locked",
                }
                .to_string()
            })
            .collect()
    }

    /// Module `m`'s hinge angle and its servo setpoint, radians: [actual, commanded].
    pub fn hinge(&self, m: usize) -> Vec<f64> {
        let s = self.run.sim();
        if m >= s.modules() {
            return vec![f64::NAN, f64::NAN];
        }
        vec![s.hinge_angle(m), s.setpoint(m)]
    }
}

/// The size of a robot's failure space (E2.2): states of `modules` modules with at most
/// `max_broken` broken, each as fix-joint or free-joint (`both_kinds`) or one kind only. As a
/// decimal string: it can pass 2^53.
#[wasm_bindgen(js_name = failureSpaceSize)]
pub fn failure_space_size(
    modules: usize,
    max_broken: usize,
    both_kinds: bool,
) -> Result<String, JsError> {
    use crate::failure::FailureKind;
    let kinds: &[FailureKind] = if both_kinds {
        &[FailureKind::Fix, FailureKind::Free]
    } else {
        &[FailureKind::Fix]
    };
    let space = crate::failure::space::FailureSpace::new(modules, kinds, max_broken.min(modules))
        .map_err(js_err)?;
    Ok(space.count().to_string())
}

/// Check a robot file: `null` when it is valid, else the error as {line, message, text} (line
/// from 1, 0 when the error is not at a line).
#[wasm_bindgen(js_name = robotError)]
pub fn robot_error(text: &str, file: &str) -> JsValue {
    match crate::robot::parse_robot(text, file) {
        Ok(_) => JsValue::NULL,
        Err(e) => {
            let v = serde_json::json!({
                "line": e.line,
                "message": e.kind.to_string(),
                "text": e.to_string(),
            });
            to_js(&v).unwrap_or(JsValue::NULL)
        }
    }
}

/// The `module` lines of a robot file's text that read on their own, valid robot or not:
/// [{line, id, x, y, z, orientation}] (the grid editor draws them).
#[wasm_bindgen(js_name = robotModules)]
pub fn robot_modules(text: &str) -> Result<JsValue, JsError> {
    to_js(&crate::robot::edit::scan_modules(text))
}

/// The text with a module added in ground cell (x, y) (see [`crate::robot::edit::add_module`]).
#[wasm_bindgen(js_name = robotAddModule)]
pub fn robot_add_module(text: &str, x: i32, y: i32) -> String {
    crate::robot::edit::add_module(text, x, y)
}

/// The text without module `id` and its dock lines.
#[wasm_bindgen(js_name = robotRemoveModule)]
pub fn robot_remove_module(text: &str, id: &str) -> String {
    crate::robot::edit::remove_module(text, id)
}

/// The text with module `id`'s hinge turned to the next orientation.
#[wasm_bindgen(js_name = robotRotateModule)]
pub fn robot_rotate_module(text: &str, id: &str) -> String {
    crate::robot::edit::rotate_module(text, id)
}

/// A learning run (A1 over A3) driven from JavaScript: `ask` gives the next batch, whoever
/// evaluates it (the page's worker pool, through [`Evaluator`]) hands the scores to `tell`,
/// until `ask` returns null; `finish` gives the gait file, the same text `cosmo learn` writes
/// for the same options. The same code as the native loop: same options and seed, same gaits.
#[wasm_bindgen]
pub struct Learner {
    run: Option<learn::Learning>,
}

#[wasm_bindgen]
impl Learner {
    /// Start a run for a robot file's robot; bad options are an error naming the option.
    #[wasm_bindgen(constructor)]
    pub fn new(robot_text: &str, file: &str, options: JsValue) -> Result<Learner, JsError> {
        let o: LearnOptions = strict(options, "learn options")?;
        let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
        let (failures, config) = o.config(&robot).map_err(js_err)?;
        let run = learn::Learning::new(&robot, &failures, &config).map_err(js_err)?;
        Ok(Learner { run: Some(run) })
    }

    /// The next batch: {problem (JSON text for [`Evaluator`]), primitive, candidates (one
    /// Float64Array each)}, or null when the run is done.
    pub fn ask(&self) -> Result<JsValue, JsError> {
        let Some((problem, batch)) = self.run.as_ref().and_then(|r| r.ask()) else {
            return Ok(JsValue::NULL);
        };
        let spec = problem.spec();
        let out = js_sys::Object::new();
        let set = |k: &str, v: &JsValue| js_sys::Reflect::set(&out, &k.into(), v);
        let json = serde_json::to_string(&spec).map_err(js_err)?;
        set("problem", &json.into()).map_err(|_| JsError::new("ask: cannot build the batch"))?;
        set("primitive", &spec.primitive.name().into())
            .map_err(|_| JsError::new("ask: cannot build the batch"))?;
        let list = js_sys::Array::new();
        for x in batch {
            list.push(&js_sys::Float64Array::from(&x[..]));
        }
        set("candidates", &list).map_err(|_| JsError::new("ask: cannot build the batch"))?;
        Ok(out.into())
    }

    /// Scores of the batch `ask` gave, in order: values, and per candidate whether it diverged
    /// and whether it broke the accuracy bar (1 or 0). Returns the progress after an iteration
    /// ({primitive, iteration, iterations, best, mean, evaluations}) or null after a warm start.
    pub fn tell(
        &mut self,
        values: &[f64],
        diverged: &[u8],
        inaccurate: &[u8],
    ) -> Result<JsValue, JsError> {
        use crate::learn::Fitness;
        if diverged.len() != values.len() || inaccurate.len() != values.len() {
            return Err(JsError::new(
                "tell: values, diverged and inaccurate differ in length",
            ));
        }
        let scores: Vec<Fitness> = values
            .iter()
            .zip(diverged.iter().zip(inaccurate))
            .map(|(&value, (&d, &i))| Fitness {
                value,
                diverged: d != 0,
                inaccurate: i != 0,
                unconverged: false,
            })
            .collect();
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| JsError::new("tell: the run is finished"))?;
        match run.tell(&scores).map_err(js_err)? {
            None => Ok(JsValue::NULL),
            Some(p) => to_js(&serde_json::json!({
                "primitive": p.primitive.name(),
                "iteration": p.iteration,
                "iterations": p.iterations,
                "best": p.best,
                "mean": p.mean,
                "evaluations": p.evaluations,
            })),
        }
    }

    /// Iterations done and in all, every primitive: [done, total].
    pub fn iterations(&self) -> Vec<usize> {
        let (d, t) = self.run.as_ref().map_or((0, 0), |r| r.iterations());
        vec![d, t]
    }

    /// The gait file (JSON text, as `cosmo learn` writes it); the run cannot go on after.
    pub fn finish(&mut self) -> Result<String, JsError> {
        let run = self
            .run
            .take()
            .ok_or_else(|| JsError::new("finish: the run is already finished"))?;
        Ok(serde_json::to_string_pretty(&run.finish()).map_err(js_err)? + "\n")
    }
}

/// Scores gait vectors for one fitness problem (a [`Learner`]'s batch's `problem`): a pool
/// worker keeps one per problem it has seen.
#[wasm_bindgen]
pub struct Evaluator {
    problem: learn::FitnessProblem,
}

#[wasm_bindgen]
impl Evaluator {
    /// Build from a problem's JSON text.
    #[wasm_bindgen(constructor)]
    pub fn new(problem_json: &str) -> Result<Evaluator, JsError> {
        let spec: learn::ProblemSpec = serde_json::from_str(problem_json)
            .map_err(|e| JsError::new(&format!("problem: {e}")))?;
        Ok(Evaluator {
            problem: learn::FitnessProblem::from_spec(&spec).map_err(js_err)?,
        })
    }

    /// Score one gait vector (A3): [value, diverged (1/0), inaccurate (1/0)].
    pub fn evaluate(&self, params: &[f64]) -> Vec<f64> {
        let f = self.problem.evaluate(params);
        vec![
            f.value,
            f64::from(u8::from(f.diverged)),
            f64::from(u8::from(f.inaccurate)),
        ]
    }
}

#[cfg(feature = "planning")]
mod demos;
#[cfg(feature = "planning")]
mod goto;
#[cfg(feature = "planning")]
mod plan;
#[cfg(feature = "planning")]
mod recover;
mod replay;
mod route;
