//! Bindings of recovery (A5) in the browser: a `RecoveryRun` ([`Recoverer`]) on the page says what it needs
//! next, a plan or a learning run, with the exact options a [`super::plan::Planner`] or a
//! [`super::Learner`] takes; the page runs them in its worker pool and tells the results back.
//! The same state machine as `cosmo recover`, so the same options give the same steps.

use super::{js_err, strict, to_js};
use crate::assets;
use crate::cpg::GaitFile;
use crate::options::{LearnOptions, PlanOptions, RecoverOptions};
use crate::recovery::run::{RecoveryPhase, RecoveryRun, RecoveryRunNeed};
use crate::recovery::RecoveryMemo;
use crate::recovery::{RecoveryFile, RecoveryInputs};
use wasm_bindgen::prelude::*;

/// A5 driven from JavaScript. `ask` returns null when done, or {type: "plan", phase
/// ("healthy" or "plan"), robot (text), gaits (text), options (a Planner's)} (answer with
/// `tellPlan(coverage)`), or {type: "learn", robot, round, detached, options (a Learner's,
/// warm start included)} (answer with `tellLearned(gait text)`).
/// A recovery run ([`RecoveryRun`] of the core), as JavaScript's `RecoveryRun`.
#[wasm_bindgen(js_name = RecoveryRun)]
pub struct Recoverer {
    run: Option<RecoveryRun>,
    /// What it runs from, for the recovery file (none for an experiment's unit, whose result
    /// goes to its runner).
    inputs: Option<RecoveryInputs>,
    file: String,
    /// Plans and learning runs done, by their inputs: the run's own, or its experiment's.
    memo: std::rc::Rc<RecoveryMemo>,
}

fn set(o: &js_sys::Object, k: &str, v: &JsValue) -> Result<(), JsError> {
    js_sys::Reflect::set(o, &k.into(), v)
        .map(|_| ())
        .map_err(|_| JsError::new("recover: cannot build the request"))
}

#[wasm_bindgen(js_class = RecoveryRun)]
impl Recoverer {
    /// A recovery of a robot file's robot from a gait file's (healthy) gaits.
    #[wasm_bindgen(constructor)]
    pub fn new(
        robot_text: &str,
        file: &str,
        gait_text: &str,
        options: JsValue,
    ) -> Result<Recoverer, JsError> {
        let o: RecoverOptions = strict(options, "recover options")?;
        let robot = assets::load_robot(robot_text, file).map_err(js_err)?;
        let gaits = GaitFile::read_for(gait_text, "gait", &robot).map_err(js_err)?;
        // The physics the gaits were learned with, as `cosmo recover` runs them.
        let params = crate::learn::recorded_physics(&gaits, "gait").map_err(js_err)?;
        let (failures, config) = o.config(&robot, params.clone()).map_err(js_err)?;
        let run = RecoveryRun::new(&robot, &gaits, &failures, &config).map_err(js_err)?;
        Ok(Recoverer {
            run: Some(run),
            inputs: Some(RecoveryInputs {
                robot_text: robot.to_text(),
                gait: gaits,
                options: o,
                physics: params,
            }),
            file: file.to_string(),
            memo: Default::default(),
        })
    }

    /// What the recovery needs next (see the type's documentation): new work only, what the
    /// memo holds is answered from it first.
    pub fn ask(&mut self) -> Result<JsValue, JsError> {
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| JsError::new("ask: the recovery is finished"))?;
        run.answer_from(&self.memo).map_err(js_err)?;
        let run = &*run;
        let out = js_sys::Object::new();
        match run.need() {
            RecoveryRunNeed::Done => return Ok(JsValue::NULL),
            RecoveryRunNeed::Plan {
                phase,
                robot,
                failures,
                gaits,
                config,
            } => {
                set(&out, "type", &"plan".into())?;
                let phase = if phase == RecoveryPhase::HealthyPlan {
                    "healthy"
                } else {
                    "plan"
                };
                set(&out, "phase", &phase.into())?;
                set(&out, "robot", &robot.to_text().into())?;
                set(&out, "file", &self.file.as_str().into())?;
                let g = serde_json::to_string(gaits).map_err(js_err)?;
                set(&out, "gaits", &g.into())?;
                set(
                    &out,
                    "options",
                    &to_js(&PlanOptions::of(&config, failures))?,
                )?;
            }
            RecoveryRunNeed::Learn {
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
                set(
                    &out,
                    "options",
                    &to_js(&LearnOptions::of(&config, failures))?,
                )?;
            }
        }
        Ok(out.into())
    }

    /// The coverage of the plan asked for, percent.
    #[wasm_bindgen(js_name = tellPlan)]
    pub fn tell_plan(&mut self, coverage: f64) -> Result<(), JsError> {
        self.run
            .as_mut()
            .ok_or_else(|| JsError::new("tellPlan: the recovery is finished"))?
            .tell_plan_to(coverage, &self.memo)
            .map_err(js_err)
    }

    /// The gait file (text) of the learning run asked for.
    #[wasm_bindgen(js_name = tellLearned)]
    pub fn tell_learned(&mut self, gait_text: &str) -> Result<(), JsError> {
        let g = GaitFile::from_json(gait_text, "learned gait").map_err(js_err)?;
        self.run
            .as_mut()
            .ok_or_else(|| JsError::new("tellLearned: the recovery is finished"))?
            .tell_learned_to(g, &self.memo);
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

    /// The recovery file (JSON text: the report with its inputs, as `cosmo recover --json`
    /// writes it, which `cosmo recover --rerun` runs again); the run cannot go on after.
    pub fn finish(&mut self) -> Result<String, JsError> {
        let run = self
            .run
            .take()
            .ok_or_else(|| JsError::new("finish: the recovery is already finished"))?;
        let inputs = self.inputs.clone().ok_or_else(|| {
            JsError::new("finish: an experiment's recovery is told to its runner (tellRecovery)")
        })?;
        let file = RecoveryFile {
            report: run.finish().map_err(js_err)?,
            inputs,
            measured: None,
        };
        Ok(file.to_json())
    }
}

/// Names of the shipped experiments.
#[wasm_bindgen(js_name = shippedExperiments)]
pub fn shipped_experiments() -> Vec<String> {
    assets::SHIPPED_EXPERIMENTS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect()
}

/// A shipped experiment file's text.
#[wasm_bindgen(js_name = shippedExperimentText)]
pub fn shipped_experiment_text(name: &str) -> Option<String> {
    assets::SHIPPED_EXPERIMENTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| t.to_string())
}

/// An experiment (method §9) run unit by unit from JavaScript: the healthy plans first
/// (`healthyRequest`, `tellHealthy`), then each recovery run (`recoverer(u)`, driven like any
/// [`Recoverer`], then `tellRecovery(u, it)`); stored unit results come back with
/// `tellHealthy`/`restoreRecovery`. `results()` is the file `cosmo experiment --out` writes.
#[wasm_bindgen]
pub struct ExperimentRunner {
    run: crate::study::ExperimentRun,
    file: String,
    /// Plans and re-learnings done by any of its recoveries, by their inputs.
    memo: std::rc::Rc<RecoveryMemo>,
}

#[wasm_bindgen]
impl ExperimentRunner {
    /// Read an experiment file (errors name its line), apply the overrides, and take its robot:
    /// `robotText` if given, else the shipped robot it names, with that robot's shipped gaits.
    #[wasm_bindgen(constructor)]
    pub fn new(
        text: &str,
        file: &str,
        overrides: JsValue,
        robot_text: &str,
    ) -> Result<ExperimentRunner, JsError> {
        use crate::study::{parse_experiment, ExperimentRun};
        let mut exp = parse_experiment(text, file).map_err(js_err)?;
        let o: crate::study::ExperimentOverrides = strict(overrides, "experiment overrides")?;
        o.apply(&mut exp)
            .map_err(|e| JsError::new(&format!("experiment overrides: {e}")))?;
        let given = if robot_text.trim().is_empty() {
            None
        } else {
            Some(assets::load_robot(robot_text, &exp.robot).map_err(js_err)?)
        };
        let (robot, gaits) = exp.robot_and_gaits(file, given).map_err(js_err)?;
        let run = ExperimentRun::new(&exp, &robot, &gaits, file).map_err(js_err)?;
        Ok(ExperimentRunner {
            run,
            file: file.to_string(),
            memo: Default::default(),
        })
    }

    /// {name, robot, modules, runs, seed, budget, threshold (the file's, or null), margin,
    /// cases: [{name, failures}], units}.
    pub fn info(&self) -> Result<JsValue, JsError> {
        let e = self.run.experiment();
        to_js(&serde_json::json!({
            "name": e.name,
            "robot": self.run.robot().name,
            "modules": self.run.robot().len(),
            "runs": e.runs,
            "seed": e.seed,
            "budget": e.budget,
            "threshold": e.threshold_percent,
            "margin": e.margin_percent,
            "cases": e.cases.iter().map(|c| serde_json::json!({"name": c.name, "failures": c.failures})).collect::<Vec<_>>(),
            "units": self.run.units(),
        }))
    }

    /// A key for the experiment as it runs (file, overrides, robot): stored results belong to
    /// it (16 hex digits of an FNV-1a hash).
    pub fn key(&self) -> String {
        self.run.key()
    }

    /// Work units in all (healthy runs, then case c's run r as runs + c·runs + r).
    pub fn units(&self) -> usize {
        self.run.units()
    }

    /// Work units done.
    pub fn done(&self) -> usize {
        self.run.done()
    }

    /// Whether unit `u` is done.
    #[wasm_bindgen(js_name = isDone)]
    pub fn is_done(&self, u: usize) -> bool {
        self.run.is_done(u)
    }

    /// [case, run] of recovery unit `u`, or null for a healthy unit.
    #[wasm_bindgen(js_name = caseRun)]
    pub fn case_run(&self, u: usize) -> Option<Vec<usize>> {
        self.run.case_run(u).map(|(c, r)| vec![c, r])
    }

    /// The plan of healthy run `run`: {robot, file, gaits, options} for a Planner.
    #[wasm_bindgen(js_name = healthyRequest)]
    pub fn healthy_request(&self, run: usize) -> Result<JsValue, JsError> {
        let c = self.run.healthy_plan(run).map_err(js_err)?;
        let out = js_sys::Object::new();
        set(&out, "robot", &self.run.robot().to_text().into())?;
        set(&out, "file", &self.file.as_str().into())?;
        let g = serde_json::to_string(self.run.gaits()).map_err(js_err)?;
        set(&out, "gaits", &g.into())?;
        let options = PlanOptions::of(&c, &crate::failure::FailureSet::healthy());
        set(&out, "options", &to_js(&options)?)?;
        Ok(out.into())
    }

    /// Healthy run `run`'s coverage (percent), computed or stored.
    #[wasm_bindgen(js_name = tellHealthy)]
    pub fn tell_healthy(&mut self, run: usize, coverage: f64) -> Result<(), JsError> {
        self.run.tell_healthy(run, coverage).map_err(js_err)
    }

    /// The threshold once the healthy runs are done, else null; an error if they cover too
    /// little to set one.
    pub fn threshold(&self) -> Result<Option<f64>, JsError> {
        self.run.threshold().transpose().map_err(js_err)
    }

    /// The recovery of unit `u`, to drive like any [`Recoverer`].
    pub fn recovery(&self, u: usize) -> Result<Recoverer, JsError> {
        Ok(Recoverer {
            run: Some(self.run.recovery(u).map_err(js_err)?),
            inputs: None,
            file: self.file.clone(),
            memo: self.memo.clone(),
        })
    }

    /// The plans and re-learnings its recoveries did, as JSON text (to store with the
    /// experiment: a reload reuses them).
    pub fn memo(&self) -> String {
        self.memo.to_json()
    }

    /// Reuse stored plans and re-learnings ([`ExperimentRunner::memo`]'s text).
    #[wasm_bindgen(js_name = restoreMemo)]
    pub fn restore_memo(&self, text: &str) -> Result<(), JsError> {
        self.memo.restore(text, "stored memo").map_err(js_err)
    }

    /// Unit `u`'s finished recovery; returns the run's result as JSON text (to store).
    #[wasm_bindgen(js_name = tellRecovery)]
    pub fn tell_recovery(&mut self, u: usize, rec: &mut Recoverer) -> Result<String, JsError> {
        let run = rec
            .run
            .take()
            .ok_or_else(|| JsError::new("tellRecovery: that recovery was already finished"))?;
        let report = run.finish().map_err(js_err)?;
        let r = self
            .run
            .tell_recovery(u, &report.recovery)
            .ok_or_else(|| JsError::new(&format!("tellRecovery: unit {u} is not a recovery")))?;
        serde_json::to_string(&r).map_err(js_err)
    }

    /// A stored run result of unit `u` (as `tellRecovery` returned it).
    #[wasm_bindgen(js_name = restoreRecovery)]
    pub fn restore_recovery(&mut self, u: usize, json: &str) -> Result<(), JsError> {
        let r: crate::study::RunResult = serde_json::from_str(json)
            .map_err(|e| JsError::new(&format!("stored run {u}: {e}")))?;
        self.run.restore_recovery(u, r).map_err(js_err)
    }

    /// The results so far, as the JSON `cosmo experiment --out` writes (complete: the same
    /// file).
    pub fn results(&self) -> Result<String, JsError> {
        Ok(serde_json::to_string_pretty(&self.run.results()).map_err(js_err)? + "\n")
    }
}
