//! Bindings of recovery (A5) in the browser: a [`Recoverer`] on the page says what it needs
//! next, a plan or a learning run, with the exact options a [`super::plan::Planner`] or a
//! [`super::Learner`] takes; the page runs them in its worker pool and tells the results back.
//! The same state machine as `cosmo recover`, so the same options give the same steps.

use super::{js_err, strict, to_js};
use crate::cpg::GaitFile;
use crate::experiment::learn::OptimizerChoice;
use crate::experiment::plan::CosmoPlanConfig;
use crate::experiment::recover::{RecoverConfig, RecoverNeed, RecoverPhase, RecoverRun};
use crate::experiment::{self};
use crate::failure::FailureSet;
use crate::plan::RrtParams;
use wasm_bindgen::prelude::*;

/// Options of a [`Recoverer`]; every field may be left out (defaults: `cosmo recover`'s).
#[derive(Debug, serde::Deserialize)]
#[serde(default, rename_all = "camelCase")]
struct RecoverOptions {
    failures: String,
    /// Percent; absent: from `healthyRuns` healthy plans, `marginPercent` under their lowest.
    threshold: Option<f64>,
    seed: u64,
    plan_iterations: usize,
    expansions: usize,
    seconds: f64,
    learn_iterations: usize,
    particles: usize,
    rounds: usize,
    healthy_runs: usize,
    margin_percent: f64,
    always_detach: bool,
}

impl Default for RecoverOptions {
    fn default() -> Self {
        let d = RecoverConfig::default();
        RecoverOptions {
            failures: String::new(),
            threshold: None,
            seed: 0,
            plan_iterations: d.plan.rrt.max_iterations,
            expansions: d.plan.rrt.max_expansions,
            seconds: d.plan.primitive_seconds,
            learn_iterations: d.learn_iterations,
            particles: d.particles,
            rounds: d.max_rounds,
            healthy_runs: d.healthy_runs,
            margin_percent: d.margin_percent,
            always_detach: d.always_detach,
        }
    }
}

/// A5 driven from JavaScript. `ask` returns null when done, or {type: "plan", phase
/// ("healthy" or "plan"), robot (text), gaits (text), options (a Planner's)} (answer with
/// `tellPlan(coverage)`), or {type: "learn", robot, round, detached, options (a Learner's,
/// warm start included)} (answer with `tellLearned(gait text)`).
#[wasm_bindgen]
pub struct Recoverer {
    run: Option<RecoverRun>,
    file: String,
}

fn set(o: &js_sys::Object, k: &str, v: &JsValue) -> Result<(), JsError> {
    js_sys::Reflect::set(o, &k.into(), v)
        .map(|_| ())
        .map_err(|_| JsError::new("recover: cannot build the request"))
}

#[wasm_bindgen]
impl Recoverer {
    /// A recovery of a robot file's robot from a gait file's (healthy) gaits.
    #[wasm_bindgen(constructor)]
    pub fn new(
        robot_text: &str,
        file: &str,
        gait_text: &str,
        options: JsValue,
    ) -> Result<Recoverer, JsError> {
        let o: RecoverOptions = if options.is_undefined() || options.is_null() {
            RecoverOptions::default()
        } else {
            strict(
                options,
                &[
                    "failures",
                    "threshold",
                    "seed",
                    "planIterations",
                    "expansions",
                    "seconds",
                    "learnIterations",
                    "particles",
                    "rounds",
                    "healthyRuns",
                    "marginPercent",
                    "alwaysDetach",
                ],
                "recover options",
            )?
        };
        let robot = experiment::load_robot(robot_text, file).map_err(js_err)?;
        let gaits = GaitFile::from_json(gait_text, "gait").map_err(js_err)?;
        let failures = FailureSet::parse(&o.failures, &robot).map_err(js_err)?;
        if failures.is_empty() {
            return Err(JsError::new(
                "recover: the robot has no failures to recover from (click modules to break them)",
            ));
        }
        if let Some(t) = o.threshold {
            if !(t.is_finite() && (0.0..=100.0).contains(&t)) {
                return Err(JsError::new(&format!(
                    "recover options: threshold must be a percentage from 0 to 100, not {t}"
                )));
            }
        }
        let config = RecoverConfig {
            plan: CosmoPlanConfig {
                rrt: RrtParams {
                    max_iterations: o.plan_iterations,
                    max_expansions: o.expansions,
                    seed: o.seed,
                    ..RrtParams::default()
                },
                primitive_seconds: o.seconds,
                ..CosmoPlanConfig::default()
            },
            learn_iterations: o.learn_iterations,
            particles: o.particles,
            seed: o.seed,
            max_rounds: o.rounds,
            threshold_percent: o.threshold,
            healthy_runs: o.healthy_runs,
            margin_percent: o.margin_percent,
            always_detach: o.always_detach,
        };
        let run = RecoverRun::new(&robot, &gaits, &failures, &config).map_err(js_err)?;
        Ok(Recoverer {
            run: Some(run),
            file: file.to_string(),
        })
    }

    /// What the recovery needs next (see the type's documentation).
    pub fn ask(&self) -> Result<JsValue, JsError> {
        let run = self
            .run
            .as_ref()
            .ok_or_else(|| JsError::new("ask: the recovery is finished"))?;
        let out = js_sys::Object::new();
        match run.need() {
            RecoverNeed::Done => return Ok(JsValue::NULL),
            RecoverNeed::Plan {
                phase,
                robot,
                failures,
                gaits,
                config,
            } => {
                set(&out, "type", &"plan".into())?;
                let phase = if phase == RecoverPhase::HealthyPlan {
                    "healthy"
                } else {
                    "plan"
                };
                set(&out, "phase", &phase.into())?;
                set(&out, "robot", &robot.to_text().into())?;
                set(&out, "file", &self.file.as_str().into())?;
                let g = serde_json::to_string(gaits).map_err(js_err)?;
                set(&out, "gaits", &g.into())?;
                let options = serde_json::json!({
                    "iterations": config.rrt.max_iterations,
                    "expansions": config.rrt.max_expansions,
                    "seed": config.rrt.seed,
                    "seconds": config.primitive_seconds,
                    "failures": failures.to_string(),
                });
                set(&out, "options", &to_js(&options)?)?;
            }
            RecoverNeed::Learn {
                robot,
                failures,
                config,
                round,
            } => {
                set(&out, "type", &"learn".into())?;
                set(&out, "robot", &robot.to_text().into())?;
                set(&out, "file", &self.file.as_str().into())?;
                set(&out, "round", &(round.round as f64).into())?;
                set(&out, "detached", &round.detached.into())?;
                let particles = match &config.optimizer {
                    OptimizerChoice::Pso(p) => p.particles,
                    OptimizerChoice::Cmaes(c) => c.population,
                };
                let warm = match &config.warm_start {
                    Some(g) => serde_json::to_string(g).map_err(js_err)?,
                    None => String::new(),
                };
                let options = serde_json::json!({
                    "primitives": config.primitives.iter().map(|p| p.name()).collect::<Vec<_>>(),
                    "optimizer": "pso",
                    "particles": particles,
                    "iterations": config.iterations,
                    "seed": config.seed,
                    "seconds": config.seconds,
                    "failures": failures.to_string(),
                    "maxHingeSeparationMm": config.max_hinge_separation_m * 1e3,
                    "warmStart": warm,
                });
                set(&out, "options", &to_js(&options)?)?;
            }
        }
        Ok(out.into())
    }

    /// The coverage of the plan asked for, percent.
    #[wasm_bindgen(js_name = tellPlan)]
    pub fn tell_plan(&mut self, coverage: f64) -> Result<(), JsError> {
        if !coverage.is_finite() {
            return Err(JsError::new("tellPlan: the coverage must be a number"));
        }
        self.run
            .as_mut()
            .ok_or_else(|| JsError::new("tellPlan: the recovery is finished"))?
            .tell_plan(coverage)
            .map_err(js_err)
    }

    /// The gait file (text) of the learning run asked for.
    #[wasm_bindgen(js_name = tellLearned)]
    pub fn tell_learned(&mut self, gait_text: &str) -> Result<(), JsError> {
        let g = GaitFile::from_json(gait_text, "learned gait").map_err(js_err)?;
        self.run
            .as_mut()
            .ok_or_else(|| JsError::new("tellLearned: the recovery is finished"))?
            .tell_learned(g);
        Ok(())
    }

    /// The steps so far (as `cosmo recover --json` lists them).
    pub fn steps(&self) -> Result<JsValue, JsError> {
        to_js(&self.run.as_ref().map_or(&[][..], |r| r.steps()))
    }

    /// The threshold, once known (percent), else null.
    pub fn threshold(&self) -> Option<f64> {
        self.run.as_ref().and_then(|r| r.threshold())
    }

    /// Coverages of the healthy plans so far.
    pub fn healthy(&self) -> Vec<f64> {
        self.run
            .as_ref()
            .map_or_else(Vec::new, |r| r.healthy().to_vec())
    }

    /// The robot being worked on now (the detached one after detaching): {robot (text), name,
    /// modules, failures}.
    pub fn current(&self) -> Result<JsValue, JsError> {
        let run = self
            .run
            .as_ref()
            .ok_or_else(|| JsError::new("current: the recovery is finished"))?;
        let (r, f) = run.current();
        to_js(&serde_json::json!({
            "robot": r.to_text(),
            "name": r.name,
            "modules": r.len(),
            "failures": f.to_string(),
        }))
    }

    /// The report (JSON text, as `cosmo recover --json` writes it); the run cannot go on after.
    pub fn finish(&mut self) -> Result<String, JsError> {
        let run = self
            .run
            .take()
            .ok_or_else(|| JsError::new("finish: the recovery is already finished"))?;
        let report = run.finish().map_err(js_err)?;
        serde_json::to_string_pretty(&report).map_err(js_err)
    }
}
