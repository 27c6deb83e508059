//! The options of each task as the bindings take them (node and the browser pass them as
//! JavaScript objects; field names in camelCase): simulate, learn, plan, recover, and an
//! experiment's overrides ([`ExperimentOverrides`]). Each has the defaults of its `cosmo`
//! command, refuses fields it does not know, and is checked, once turned into its config,
//! against [`crate::limits`] by the core (`LearnConfig::validate`, `CosmoPlanConfig::validate`,
//! `RecoverConfig::validate`), as the CLI's flags are. node/index.d.ts and the front end's
//! types (www/src) declare the same fields: tests/options.rs fails when one side gains a field
//! the other lacks.

use serde::{Deserialize, Serialize};

pub use crate::study::ExperimentOverrides;

/// Options of a simulation (the bindings' `simulate`); every field may be left out.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct SimulateOptions {
    /// A gait file's text (JSON); empty or absent for the default travelling wave.
    pub gait: String,
    /// "forward" (default), "backward", "left" or "right".
    pub primitive: Option<String>,
    /// Simulated seconds (default 15).
    pub seconds: Option<f64>,
    /// Broken modules, as "3:fix,5:free".
    pub failures: String,
    /// When the failures happen, in seconds (default 0: from the start).
    pub fail_at_s: f64,
}

/// Options of a learning run (`cosmo learn`); every field may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct LearnOptions {
    /// Primitive names, or empty for all the robot has.
    pub primitives: Vec<String>,
    /// "pso" (default) or "cmaes".
    pub optimizer: String,
    /// Swarm size or population (default 20).
    pub particles: usize,
    /// Iterations per primitive (default 200).
    pub iterations: usize,
    /// Seed (default 0).
    pub seed: u64,
    /// T_sim, seconds (default 15).
    pub seconds: f64,
    /// Broken modules, "3:fix,5:free".
    pub failures: String,
    /// The accuracy bar, millimetres (default 1).
    pub max_hinge_separation_mm: f64,
    /// A gait file's text to warm-start from.
    pub warm_start: String,
    /// The physics to learn with, as `sim::SimParams` serialises (default: the default
    /// physics). Recovery passes the physics its gaits were learned with, as the CLI does.
    pub physics: Option<crate::sim::SimParams>,
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            primitives: Vec::new(),
            optimizer: "pso".into(),
            particles: 20,
            iterations: 200,
            seed: 0,
            seconds: 15.0,
            failures: String::new(),
            max_hinge_separation_mm: 1.0,
            warm_start: String::new(),
            physics: None,
        }
    }
}

/// Options of a plan (`cosmo plan`) and of its replay's frames; every field may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct PlanOptions {
    /// RRT iterations (default 300).
    pub iterations: usize,
    /// Chained expansions per iteration (default 10).
    pub expansions: usize,
    /// Seed of q_rand (default 0).
    pub seed: u64,
    /// T_prim, seconds (default 15).
    pub seconds: f64,
    /// Broken modules, "3:fix,5:free".
    pub failures: String,
    /// The physics to plan with, as `sim::SimParams` serialises (default: what the gait file
    /// was learned with, as `cosmo plan` plans it). Recovery passes its own.
    pub physics: Option<crate::sim::SimParams>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        let d = crate::cosmo_plan::CosmoPlanConfig::default();
        PlanOptions {
            iterations: d.rrt.max_iterations,
            expansions: d.rrt.max_expansions,
            seed: 0,
            seconds: d.primitive_seconds,
            failures: String::new(),
            physics: None,
        }
    }
}

/// Options of a recovery (`cosmo recover`); every field may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct RecoverOptions {
    /// Broken modules, "3:fix,5:free" (at least one).
    pub failures: String,
    /// Percent; absent: from `healthyRuns` healthy plans, `marginPercent` under their lowest.
    pub threshold: Option<f64>,
    /// Seed of the plans (and, offset per round, of the learning).
    pub seed: u64,
    /// RRT iterations per plan.
    pub plan_iterations: usize,
    /// Chained expansions per RRT iteration.
    pub expansions: usize,
    /// T_prim and T_sim, seconds.
    pub seconds: f64,
    /// PSO iterations per primitive per re-learning.
    pub learn_iterations: usize,
    /// PSO swarm size.
    pub particles: usize,
    /// Re-learning rounds per phase at most.
    pub rounds: usize,
    /// Healthy plans the threshold comes from.
    pub healthy_runs: usize,
    /// Percentage points under the lowest healthy coverage.
    pub margin_percent: f64,
    /// Run the detaching phase even after a recovery without it.
    pub always_detach: bool,
}

impl Default for RecoverOptions {
    fn default() -> Self {
        let d = crate::recovery::RecoverConfig::default();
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
