//! The options of each task (node and the browser pass them as JavaScript objects, field names
//! in camelCase; the CLI maps its flags into them): simulate, learn, plan, recover, and an
//! experiment's overrides ([`ExperimentOverrides`]). Each has the defaults of its `cosmo`
//! command and refuses fields it does not know; [`LearnOptions::config`],
//! [`PlanOptions::config`] and [`RecoverOptions::config`] turn them into the task's config for
//! a robot, checking every value (the numbers against [`crate::limits`]) in one place for the
//! CLI, node and the browser, so the adapters check nothing themselves. node/index.d.ts and the front end's
//! types (www/src) declare the same fields: tests/options.rs fails when one side gains a field
//! the other lacks.

use crate::cosmo_plan::CosmoPlanConfig;
use crate::cpg::{GaitFile, Primitive};
use crate::failure::FailureSet;
use crate::learn::{recorded_physics, LearnConfig, OptimizerChoice};
use crate::plan::diff::{DiffDriveParams, DiffDriveProblem};
use crate::plan::polygon::{MapError, MapErrorKind, ObstacleMap};
use crate::plan::RrtParams;
use crate::recovery::RecoveryRunConfig;
use crate::robot::Robot;
use crate::sim::SimParams;
use crate::{OptionError, Result};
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

/// Options of a plan for the differential-drive robot of E2.9 among a map's polygons
/// (`cosmo plan-diff`, the demos page).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct PlanDiffOptions {
    /// RRT iterations (default 300).
    pub iterations: usize,
    /// Seed of the samples (default 0).
    pub seed: u64,
    /// Probability of sampling the goal instead of a uniform point (default 0.05, OMPL's).
    pub goal_bias: f64,
}

impl Default for PlanDiffOptions {
    fn default() -> Self {
        PlanDiffOptions {
            iterations: 300,
            seed: 0,
            goal_bias: 0.05,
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
        let d = crate::recovery::RecoveryRunConfig::default();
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

impl LearnOptions {
    /// A learning run the core asks its driver for (a recovery's re-learning) as options: what
    /// [`LearnOptions::config`] turns back into `config` and `failures`.
    pub fn of(config: &LearnConfig, failures: &FailureSet) -> LearnOptions {
        let (optimizer, particles) = match &config.optimizer {
            OptimizerChoice::Pso(p) => ("pso", p.particles),
            OptimizerChoice::Cmaes(c) => ("cmaes", c.population),
        };
        LearnOptions {
            primitives: config
                .primitives
                .iter()
                .map(|p| p.name().to_string())
                .collect(),
            optimizer: optimizer.into(),
            particles,
            iterations: config.iterations,
            seed: config.seed,
            seconds: config.seconds,
            failures: failures.to_string(),
            max_hinge_separation_mm: config.max_hinge_separation_m * 1e3,
            warm_start: config.warm_start.as_ref().map_or_else(String::new, |g| {
                serde_json::to_string(g).expect("a gait file serialises (plain data)")
            }),
            physics: Some(config.params.clone()),
        }
    }

    /// The learning run these options ask for, of `robot`: its failures, the primitives (by
    /// name, each one the robot has; none: all it has), the optimiser, the physics (given, or
    /// the defaults) and the warm start (a gait file's text, named `warm start` in errors),
    /// every number checked ([`LearnConfig::validate`]).
    pub fn config(&self, robot: &Robot) -> Result<(FailureSet, LearnConfig)> {
        let failures = FailureSet::parse(&self.failures, robot)?;
        let mut config = LearnConfig::new(robot);
        if !self.primitives.is_empty() {
            let has = Primitive::for_robot(robot);
            let mut ps = Vec::new();
            for name in &self.primitives {
                let p: Primitive = name.parse().map_err(|message| OptionError {
                    option: "primitive",
                    message,
                })?;
                if !has.contains(&p) {
                    return Err(OptionError {
                        option: "primitive",
                        message: format!(
                            "{} is line-shaped: it has forward and backward primitives only",
                            robot.name
                        ),
                    }
                    .into());
                }
                ps.push(p);
            }
            config.primitives = ps;
        }
        config.optimizer = match self.optimizer.as_str() {
            "pso" => OptimizerChoice::Pso(crate::optimize::PsoParams {
                particles: self.particles,
                ..Default::default()
            }),
            "cmaes" => OptimizerChoice::Cmaes(crate::optimize::CmaesParams {
                population: self.particles,
                ..Default::default()
            }),
            other => {
                return Err(OptionError {
                    option: "optimizer",
                    message: format!("expected pso or cmaes, not '{other}'"),
                }
                .into())
            }
        };
        config.iterations = self.iterations;
        config.seed = self.seed;
        config.seconds = self.seconds;
        config.max_hinge_separation_m = self.max_hinge_separation_mm * 1e-3;
        if let Some(physics) = &self.physics {
            config.params = physics.clone();
        }
        if !self.warm_start.trim().is_empty() {
            config.warm_start = Some(GaitFile::read_for(&self.warm_start, "warm start", robot)?);
        }
        config.validate()?;
        Ok((failures, config))
    }
}

impl PlanOptions {
    /// A plan the core asks its driver for (a recovery's, an experiment's healthy runs) as
    /// options: what [`PlanOptions::config`] turns back into `config` and `failures`.
    pub fn of(config: &CosmoPlanConfig, failures: &FailureSet) -> PlanOptions {
        PlanOptions {
            iterations: config.rrt.max_iterations,
            expansions: config.rrt.max_expansions,
            seed: config.rrt.seed,
            seconds: config.primitive_seconds,
            failures: failures.to_string(),
            physics: Some(config.params.clone()),
        }
    }

    /// The plan these options ask for, of `robot` with `gaits`: its failures, the budget, and
    /// the physics given or else the one the gaits were learned with ([`recorded_physics`]:
    /// a gait file plans at its own physics for every caller), every number checked
    /// ([`CosmoPlanConfig::validate`]).
    pub fn config(&self, robot: &Robot, gaits: &GaitFile) -> Result<(FailureSet, CosmoPlanConfig)> {
        let failures = FailureSet::parse(&self.failures, robot)?;
        let params = match &self.physics {
            Some(p) => p.clone(),
            None => recorded_physics(gaits, "gait file")?,
        };
        let config = CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: self.iterations,
                max_expansions: self.expansions,
                seed: self.seed,
                ..RrtParams::default()
            },
            primitive_seconds: self.seconds,
            params,
            ..CosmoPlanConfig::default()
        };
        config.validate()?;
        Ok((failures, config))
    }
}

impl RecoverOptions {
    /// The recovery these options ask for, of `robot` whose healthy gaits plan and re-learn at
    /// `params` (the gait file's physics, [`recorded_physics`], with the CLI's flags over it):
    /// its failures (at least one), the budgets and the threshold, every number checked
    /// ([`RecoveryRunConfig::validate`]).
    pub fn config(
        &self,
        robot: &Robot,
        params: SimParams,
    ) -> Result<(FailureSet, RecoveryRunConfig)> {
        let failure = |message: String| OptionError {
            option: "failures",
            message,
        };
        let failures =
            FailureSet::parse(&self.failures, robot).map_err(|e| failure(e.to_string()))?;
        if failures.is_empty() {
            return Err(failure(
                "nothing is broken: name the broken modules, e.g. 1:fix,2:fix".into(),
            )
            .into());
        }
        // Recovery keeps or detaches the broken modules and walks with the rest: with none
        // healthy there is nothing to walk with (every plan would cover the start cell alone).
        let broken = failures.iter().count();
        if broken == robot.len() {
            return Err(failure(format!(
                "every module of the {} is broken ({} of {}): a recovery needs at least one \
                 healthy module",
                robot.name,
                broken,
                robot.len()
            ))
            .into());
        }
        let config = RecoveryRunConfig {
            plan: CosmoPlanConfig {
                rrt: RrtParams {
                    max_iterations: self.plan_iterations,
                    max_expansions: self.expansions,
                    seed: self.seed,
                    ..RrtParams::default()
                },
                primitive_seconds: self.seconds,
                params,
                goal: None,
            },
            learn_iterations: self.learn_iterations,
            particles: self.particles,
            seed: self.seed,
            max_rounds: self.rounds,
            threshold_percent: self.threshold,
            healthy_runs: self.healthy_runs,
            margin_percent: self.margin_percent,
            always_detach: self.always_detach,
        };
        config.validate()?;
        Ok((failures, config))
    }
}

impl PlanDiffOptions {
    /// The problem on `map` (read from `file`, which errors name) and the RRT's parameters:
    /// the robot must fit at the map's start, the goal bias be a probability and the iterations
    /// within a plan's limit ([`crate::limits`]).
    pub fn setup(&self, map: &ObstacleMap, file: &str) -> Result<(DiffDriveProblem, RrtParams)> {
        let problem = DiffDriveProblem {
            map: map.clone(),
            robot: DiffDriveParams::default(),
        };
        if !problem.is_free(&map.start) {
            return Err(MapError {
                file: file.to_string(),
                line: map.start_line,
                kind: MapErrorKind::StartBlocked,
            }
            .into());
        }
        crate::limits::GOAL_BIAS.check("goal_bias", self.goal_bias)?;
        crate::limits::PLAN_ITERATIONS.check_count("iterations", self.iterations)?;
        let params = RrtParams {
            max_iterations: self.iterations,
            max_expansions: 1,
            goal_bias: self.goal_bias,
            seed: self.seed,
        };
        Ok((problem, params))
    }
}

/// Options of a route (`cosmo route`, node's `route`, method §11); every field but the goal may
/// be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct RouteOptions {
    /// The goal [x, y] (units; default [30, 0]).
    pub goal: [f64; 2],
    /// The goal's radius (default 3 units).
    pub radius: f64,
    /// RRT iterations per plan (default 300).
    pub iterations: usize,
    /// Chained expansions per iteration (default 10).
    pub expansions: usize,
    /// Probability of sampling the goal (default 0.2).
    pub goal_bias: f64,
    /// Seed of the plans and of the world's noise (default 0).
    pub seed: u64,
    /// T_prim, seconds (default 15).
    pub seconds: f64,
    /// The walking world, "friction=0.8,servo-gain=0.9,noise=0.02" (default: the model).
    pub world: String,
    /// Modules that break in the walking world, "3:fix".
    pub failures: String,
    /// When they break, seconds of the walk (default 0).
    pub fail_at: f64,
    /// Off-path tolerance before a re-plan (default 3 units).
    pub tolerance: f64,
    /// Re-plans before giving up (default 10).
    pub max_replans: usize,
    /// Primitives walked before giving up (default 40).
    pub max_primitives: usize,
    /// Whether the robot watches its servos for failures (default true).
    pub detector: bool,
    /// The model's physics (default: what the gait file was learned with, as plans use).
    pub physics: Option<SimParams>,
}

impl Default for RouteOptions {
    fn default() -> Self {
        let d = crate::route::RouteConfig::default();
        RouteOptions {
            goal: d.goal,
            radius: d.radius,
            iterations: d.rrt.max_iterations,
            expansions: d.rrt.max_expansions,
            goal_bias: d.rrt.goal_bias,
            seed: d.rrt.seed,
            seconds: d.primitive_seconds,
            world: String::new(),
            failures: String::new(),
            fail_at: d.fail_at_s,
            tolerance: d.tolerance,
            max_replans: d.max_replans,
            max_primitives: d.max_primitives,
            detector: true,
            physics: None,
        }
    }
}

impl RouteOptions {
    /// The route these options ask for, of `robot` with `gaits`, every number checked
    /// ([`crate::route::RouteConfig::validate`]).
    pub fn config(&self, robot: &Robot, gaits: &GaitFile) -> Result<crate::route::RouteConfig> {
        let d = crate::route::RouteConfig::default();
        let config = crate::route::RouteConfig {
            goal: self.goal,
            radius: self.radius,
            rrt: RrtParams {
                max_iterations: self.iterations,
                max_expansions: self.expansions,
                goal_bias: self.goal_bias,
                seed: self.seed,
            },
            primitive_seconds: self.seconds,
            params: match &self.physics {
                Some(p) => p.clone(),
                None => recorded_physics(gaits, "gait file")?,
            },
            world: crate::route::World::parse(&self.world)?,
            failures: FailureSet::parse(&self.failures, robot)?,
            fail_at_s: self.fail_at,
            tolerance: self.tolerance,
            max_replans: self.max_replans,
            max_primitives: self.max_primitives,
            detector: self
                .detector
                .then(|| d.detector.clone().unwrap_or_default()),
            trace_s: d.trace_s,
        };
        config.validate()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::{shipped_gaits, shipped_map, shipped_robot};

    #[test]
    fn options_become_configs_or_name_what_is_wrong() {
        let snake = shipped_robot("snake").unwrap().unwrap();
        let (failures, config) = LearnOptions {
            primitives: vec!["backward".into()],
            failures: "2:free".into(),
            iterations: 7,
            ..LearnOptions::default()
        }
        .config(&snake)
        .unwrap();
        assert_eq!(failures.to_string(), "2:free");
        assert_eq!(config.primitives, vec![Primitive::Backward]);
        assert_eq!(config.iterations, 7);
        let bad = |o: LearnOptions| o.config(&snake).unwrap_err().to_string();
        let left = bad(LearnOptions {
            primitives: vec!["left".into()],
            ..LearnOptions::default()
        });
        assert!(
            left.starts_with("primitive: snake is line-shaped"),
            "{left}"
        );
        let opt = bad(LearnOptions {
            optimizer: "sgd".into(),
            ..LearnOptions::default()
        });
        assert_eq!(opt, "optimizer: expected pso or cmaes, not 'sgd'");
        let n = bad(LearnOptions {
            iterations: 0,
            ..LearnOptions::default()
        });
        assert!(n.contains("iterations = 0 is out of range"), "{n}");

        // A plan plans at the physics the gaits were learned with unless told otherwise.
        let gaits = shipped_gaits("snake").unwrap().unwrap();
        let (_, plan) = PlanOptions::default().config(&snake, &gaits).unwrap();
        assert_eq!(plan.params, recorded_physics(&gaits, "g").unwrap());
        let coarse = SimParams {
            dt_s: 1.0 / 60.0,
            ..SimParams::default()
        };
        let (_, plan) = PlanOptions {
            physics: Some(coarse.clone()),
            ..PlanOptions::default()
        }
        .config(&snake, &gaits)
        .unwrap();
        assert_eq!(plan.params, coarse);

        // A recovery needs something broken, and its threshold is a percentage.
        let healthy = RecoverOptions::default().config(&snake, SimParams::default());
        assert!(healthy
            .unwrap_err()
            .to_string()
            .starts_with("failures: nothing is broken"));
        let over = RecoverOptions {
            failures: "0:fix".into(),
            threshold: Some(120.0),
            ..RecoverOptions::default()
        }
        .config(&snake, SimParams::default());
        assert!(over.unwrap_err().to_string().contains("120"));

        // What the core asks a driver for comes back as the same config.
        let (f, c) = RecoverOptions {
            failures: "1:fix".into(),
            ..RecoverOptions::default()
        }
        .config(&snake, SimParams::default())
        .unwrap();
        let (f2, c2) = PlanOptions::of(&c.plan, &f).config(&snake, &gaits).unwrap();
        assert_eq!(
            (f2, c2.rrt, c2.params),
            (f.clone(), c.plan.rrt, c.plan.params)
        );
        let mut lc = config.clone();
        lc.warm_start = Some(gaits.clone());
        let (f3, lc3) = LearnOptions::of(&lc, &f).config(&snake).unwrap();
        assert_eq!(f3, f);
        assert_eq!(
            (lc3.primitives, lc3.iterations, lc3.warm_start, lc3.params),
            (lc.primitives, lc.iterations, lc.warm_start, lc.params)
        );

        // The differential-drive robot must fit at the map's start.
        let open = shipped_map("open").unwrap().unwrap();
        let (_, rrt) = PlanDiffOptions::default().setup(&open, "open.map").unwrap();
        assert_eq!((rrt.max_iterations, rrt.goal_bias), (300, 0.05));
        let mut blocked = open.clone();
        blocked.start = [-5.0, -5.0, 0.0];
        let e = PlanDiffOptions::default()
            .setup(&blocked, "b.map")
            .unwrap_err();
        assert!(e.to_string().starts_with("b.map:"), "{e}");
    }
}
