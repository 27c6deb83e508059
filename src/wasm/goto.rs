//! The browser's "go to" mode (method §11): a route driven from the page ([`RouteSession`]
//! over [`crate::route::RouteDriver`]). Its plans grow in the worker pool as every plan does
//! (a [`Planner`] per plan, from where the robot stands); the page walks it a frame's worth of
//! steps at a time, draws it, and may break a module of it now. Same options, seed and break
//! time, same report as `cosmo route --json` (with `--fail M:K --fail-at T`), bit for bit.

use super::plan::Planner;
use super::{js_err, strict, to_js};
use crate::assets;
use crate::cosmo_plan::{PlanInputs, RemotePlan};
use crate::cpg::GaitFile;
use crate::failure::{Failure, FailureKind};
use crate::options::RouteOptions;
use crate::robot::ModuleId;
use crate::route::{GaitLibrary, Next, PlanOutcome, RouteDriver};
use crate::sim::HingeState;
use wasm_bindgen::prelude::*;

/// A route walked from the page. `ask()` says what it needs: "plan" (run `planner()` in the
/// pool as any plan, then hand it to `planned`), "walk" (`walk(steps)`, then draw `poses()`),
/// or "done" (`report()`).
#[wasm_bindgen]
pub struct RouteSession {
    driver: RouteDriver,
    robot_text: String,
    poses: Vec<f32>,
}

#[wasm_bindgen]
impl RouteSession {
    /// A route of a robot file's robot with a gait file's gaits; the options are node's
    /// `route()`'s (`cosmo route`'s flags); bad options are an error naming the option.
    #[wasm_bindgen(constructor)]
    pub fn new(
        robot_text: &str,
        file: &str,
        gait_text: &str,
        options: JsValue,
    ) -> Result<RouteSession, JsError> {
        let o: RouteOptions = strict(options, "route options")?;
        let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
        let gaits = GaitFile::read_for(gait_text, "gait", &robot).map_err(js_err)?;
        let config = o.config(&robot, &gaits).map_err(js_err)?;
        let driver =
            RouteDriver::new(&robot, &gaits, &GaitLibrary::default(), &config).map_err(js_err)?;
        let poses = vec![0.0; driver.sim().body_count() * crate::sim::POSE_FLOATS];
        Ok(RouteSession {
            robot_text: robot.to_text(),
            driver,
            poses,
        })
    }

    /// What the route needs next: "plan", "walk" or "done".
    pub fn ask(&mut self) -> Result<String, JsError> {
        Ok(match self.driver.ask().map_err(js_err)? {
            Next::Plan => "plan",
            Next::Walk => "walk",
            Next::Done => "done",
            // The session does not ask the driver to re-learn.
            Next::Relearn(_) => return Err(JsError::new("a route here does not re-learn")),
        }
        .into())
    }

    /// The plan the route needs, to run in the pool (after `ask()` said "plan").
    pub fn planner(&self) -> Result<Planner, JsError> {
        let r = self
            .driver
            .plan_request()
            .ok_or_else(|| JsError::new("the route is not waiting for a plan"))?;
        let robot = crate::robot::parse_robot(&self.robot_text, "route").map_err(js_err)?;
        let plan =
            RemotePlan::from_state(&robot, &r.gaits, &r.model, &r.config, &r.snapshot, r.goal)
                .map_err(js_err)?;
        Planner::from_remote(
            plan,
            PlanInputs {
                robot_text: self.robot_text.clone(),
                gait: r.gaits.clone(),
            },
        )
    }

    /// The plan asked for, grown (or cancelled: the route then ends "cancelled").
    pub fn planned(&mut self, planner: &Planner) -> Result<(), JsError> {
        let goal = self.driver.config().goal;
        let outcome = PlanOutcome::of(planner.remote().tree(), goal).map_err(js_err)?;
        self.driver.planned(outcome).map_err(js_err)
    }

    /// Walk up to `steps` steps (fewer when a primitive ends): {steps, legEnded, alarms:
    /// [{module, kind, time_s}]}.
    pub fn walk(&mut self, steps: u32) -> Result<JsValue, JsError> {
        let w = self.driver.walk(u64::from(steps)).map_err(js_err)?;
        to_js(&serde_json::json!({
            "steps": w.steps,
            "legEnded": w.leg_ended,
            "alarms": w.alarms,
        }))
    }

    /// Break module `m` of the walking robot now ("fix" or "free"); the planner is not told.
    /// A route breaks once.
    #[wasm_bindgen(js_name = breakModule)]
    pub fn break_module(&mut self, m: usize, kind: &str) -> Result<(), JsError> {
        let kind = match kind {
            "fix" => FailureKind::Fix,
            "free" => FailureKind::Free,
            _ => {
                return Err(JsError::new(&format!(
                    "unknown failure '{kind}': expected fix or free"
                )))
            }
        };
        self.driver
            .break_now(Failure {
                module: ModuleId(m),
                kind,
            })
            .map_err(js_err)
    }

    /// Stop: the route ends "cancelled".
    pub fn cancel(&mut self) {
        self.driver.cancel();
    }

    /// Every half's pose, as `Simulation.halfPoses`.
    #[wasm_bindgen(js_name = halfPoses)]
    pub fn half_poses(&mut self) -> js_sys::Float32Array {
        self.driver.sim().half_poses(&mut self.poses);
        js_sys::Float32Array::from(&self.poses[..])
    }

    /// Per module [actual, commanded] hinge angle, radians, flattened.
    pub fn hinges(&self) -> Vec<f64> {
        let s = self.driver.sim();
        (0..s.modules())
            .flat_map(|m| [s.hinge_angle(m), s.setpoint(m)])
            .collect()
    }

    /// Each module's hinge in the walking world: "healthy", "fixed", "free" or "locked".
    #[wasm_bindgen(js_name = hingeStates)]
    pub fn hinge_states(&self) -> Vec<String> {
        self.driver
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

    /// Walk time, seconds.
    pub fn time(&self) -> f64 {
        self.driver.sim().time_s()
    }

    /// The step, seconds.
    pub fn dt(&self) -> f64 {
        self.driver.sim().params().dt_s
    }

    /// The robot's position, units: [x, y].
    pub fn position(&self) -> Vec<f64> {
        self.driver.sim().position().to_vec()
    }

    /// The failures the planner has been told of ("3:fix", "" for none).
    pub fn told(&self) -> String {
        self.driver.model().to_string()
    }

    /// The report so far, as `cosmo route --json` writes it.
    pub fn report(&self) -> Result<String, JsError> {
        serde_json::to_string_pretty(self.driver.report()).map_err(js_err)
    }
}
