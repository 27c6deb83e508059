//! Failure experiments (method §9): an experiment file names a robot, failure cases and budgets;
//! running it recovers the robot (A5) from every case, several runs each, and records every
//! run's coverage before and after detaching and its outcome, with the healthy robot's runs
//! first. Runs are independent work units, so an experiment splits into disjoint shards
//! (`shard I/N`) that [`merge`] joins into exactly the unsharded result.
//!
//! The format (robots/experiments/README.md), one statement per line, `#` comments:
//!
//! ```text
//! name cross-failures
//! robot cross                 # a shipped robot, or a robot file beside the experiment
//! runs 10                     # runs per case (and healthy runs)
//! seed 2016                   # run r uses seed + r
//! plan-iterations 300         # RRT iterations (A4)
//! max-expansions 10
//! primitive-seconds 15
//! learn-iterations 200        # PSO per primitive per re-learning (A1)
//! particles 20
//! rounds 3                    # re-learning rounds per phase at most
//! margin 2                    # threshold: healthy minimum minus this (percentage points)
//! threshold 30                # or the threshold itself
//! case centre-fix 0:fix       # a case: name and failures
//! ```

use super::learn::{Fitness, FitnessProblem};
use super::plan::{plan_cosmo, CosmoPlanConfig, Parallel};
use super::recover::{recover_robot, Memo, RecoverConfig, RecoverPhase, RecoverRun};
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::limits::{self, Limit};
use crate::plan::{RrtParams, Termination};
use crate::recovery::{
    threshold_from_healthy, RecoveryOutcome, RecoveryReport, RecoveryStep, ThresholdError,
};
use crate::robot::Robot;
use crate::sim::SimParams;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// An experiment, as read from its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Its name.
    pub name: String,
    /// The robot: a shipped robot's name or a robot file's path (relative to the experiment).
    pub robot: String,
    /// Runs per case, and healthy runs. Default 10.
    pub runs: usize,
    /// Base seed: run r uses seed + r. Default 0.
    pub seed: u64,
    /// Budgets.
    pub budget: Budget,
    /// The threshold (percent), or `None` to compute it from the healthy runs.
    pub threshold_percent: Option<f64>,
    /// Percentage points under the healthy minimum. Default 2.
    pub margin_percent: f64,
    /// The failure cases.
    pub cases: Vec<Case>,
    /// The physics to plan and re-learn with, overriding what the gaits were learned with (set
    /// by the command line's physics flags; experiment files have no such statement).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<SimParams>,
    /// The line of the file that names the robot (errors about the robot name it); not kept in
    /// results files.
    #[serde(skip)]
    pub robot_line: usize,
}

/// What every run may spend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// RRT iterations per plan. Default 300.
    pub plan_iterations: usize,
    /// Chained expansions per RRT iteration. Default 10.
    pub max_expansions: usize,
    /// T_prim and T_sim, seconds. Default 15.
    pub primitive_seconds: f64,
    /// PSO iterations per primitive per re-learning. Default 200.
    pub learn_iterations: usize,
    /// PSO swarm size. Default 20.
    pub particles: usize,
    /// Re-learning rounds per phase at most. Default 3.
    pub rounds: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            plan_iterations: 300,
            max_expansions: 10,
            primitive_seconds: 15.0,
            learn_iterations: 200,
            particles: 20,
            rounds: 3,
        }
    }
}

/// A failure case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Its name.
    pub name: String,
    /// Its failures, "0:fix,4:free".
    pub failures: String,
    /// The line that declared it.
    pub line: usize,
}

/// What is wrong in an experiment file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct ExperimentError {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Read an experiment file; `file` names it in errors.
pub fn parse_experiment(text: &str, file: &str) -> Result<Experiment, ExperimentError> {
    let err = |line: usize, message: String| ExperimentError {
        file: file.to_string(),
        line,
        message,
    };
    let mut e = Experiment {
        name: String::new(),
        robot: String::new(),
        runs: 10,
        seed: 0,
        budget: Budget::default(),
        threshold_percent: None,
        margin_percent: 2.0,
        cases: Vec::new(),
        physics: None,
        robot_line: 0,
    };
    let mut last = 1;
    // The line each single statement was first given on: a statement given twice is an error
    // (the last one winning silently hid typos).
    let mut given: Vec<(&str, usize)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last = line;
        let words: Vec<&str> = raw
            .split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let Some((&key, args)) = words.split_first() else {
            continue;
        };
        let one = |what: &str| -> Result<&str, ExperimentError> {
            match args {
                [v] => Ok(*v),
                _ => Err(err(
                    line,
                    format!("{key} takes one {what}, found {} words", args.len()),
                )),
            }
        };
        let count = |l: Limit| -> Result<usize, ExperimentError> {
            let v = one("number")?;
            v.parse::<usize>()
                .ok()
                .filter(|n| l.contains(*n as f64))
                .ok_or_else(|| {
                    err(
                        line,
                        format!("{key} must be a whole number, {l}, not '{v}'"),
                    )
                })
        };
        let real = |l: Limit| -> Result<f64, ExperimentError> {
            let v = one("number")?;
            v.parse::<f64>()
                .ok()
                .filter(|x| l.contains(*x))
                .ok_or_else(|| err(line, format!("{key} must be a number, {l}, not '{v}'")))
        };
        if key != "case" {
            if let Some(&(_, first)) = given.iter().find(|(k, _)| *k == key) {
                return Err(err(
                    line,
                    format!("{key} is given twice (first on line {first})"),
                ));
            }
            given.push((key, line));
        }
        match key {
            "name" => e.name = one("word")?.to_string(),
            "robot" => {
                e.robot = one("robot name or file")?.to_string();
                e.robot_line = line;
            }
            "runs" => e.runs = count(limits::RUNS)?,
            "seed" => {
                let v = one("number")?;
                e.seed = v
                    .parse()
                    .map_err(|_| err(line, format!("seed must be a whole number, not '{v}'")))?;
            }
            "plan-iterations" => e.budget.plan_iterations = count(limits::PLAN_ITERATIONS)?,
            "max-expansions" => e.budget.max_expansions = count(limits::MAX_EXPANSIONS)?,
            "primitive-seconds" => e.budget.primitive_seconds = real(limits::PRIMITIVE_SECONDS)?,
            "learn-iterations" => e.budget.learn_iterations = count(limits::LEARN_ITERATIONS)?,
            "particles" => e.budget.particles = count(limits::PARTICLES)?,
            "rounds" => e.budget.rounds = count(limits::ROUNDS)?,
            "margin" => e.margin_percent = real(limits::PERCENT)?,
            "threshold" => e.threshold_percent = Some(real(limits::PERCENT)?),
            "case" => {
                let [name, failures] = args else {
                    return Err(err(
                        line,
                        format!("case takes a name and failures (e.g. 'case centre-fix 0:fix'), found {} words", args.len()),
                    ));
                };
                if e.cases.iter().any(|c| c.name == *name) {
                    return Err(err(line, format!("case '{name}' is given twice")));
                }
                e.cases.push(Case {
                    name: name.to_string(),
                    failures: failures.to_string(),
                    line,
                });
            }
            other => {
                return Err(err(
                    line,
                    format!("unknown statement '{other}': expected name, robot, runs, seed, plan-iterations, max-expansions, primitive-seconds, learn-iterations, particles, rounds, margin, threshold or case"),
                ))
            }
        }
    }
    if e.robot.is_empty() {
        return Err(err(last, "the experiment names no robot".into()));
    }
    if e.cases.is_empty() {
        return Err(err(last, "the experiment has no case".into()));
    }
    if e.name.is_empty() {
        e.name = file
            .rsplit('/')
            .next()
            .unwrap_or(file)
            .trim_end_matches(".experiment")
            .to_string();
    }
    Ok(e)
}

/// Command-line and binding overrides of an experiment file's runs, seed and budget (`cosmo
/// experiment --runs ...`, the browser's `ExperimentRunner` options); `None` keeps the file's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct ExperimentOverrides {
    /// Runs per case (and healthy runs).
    pub runs: Option<usize>,
    /// Base seed.
    pub seed: Option<u64>,
    /// RRT iterations per plan.
    pub plan_iterations: Option<usize>,
    /// Chained expansions per RRT iteration.
    pub max_expansions: Option<usize>,
    /// T_prim and T_sim, seconds.
    pub primitive_seconds: Option<f64>,
    /// PSO iterations per primitive per re-learning.
    pub learn_iterations: Option<usize>,
    /// PSO swarm size.
    pub particles: Option<usize>,
    /// Re-learning rounds per phase at most.
    pub rounds: Option<usize>,
}

impl ExperimentOverrides {
    /// Apply to `exp`, then check it against [`crate::limits`] as its file is checked.
    pub fn apply(&self, exp: &mut Experiment) -> std::result::Result<(), limits::OutOfRange> {
        let b = &mut exp.budget;
        let set = |v: Option<usize>, field: &mut usize| {
            if let Some(v) = v {
                *field = v;
            }
        };
        set(self.runs, &mut exp.runs);
        set(self.plan_iterations, &mut b.plan_iterations);
        set(self.max_expansions, &mut b.max_expansions);
        set(self.learn_iterations, &mut b.learn_iterations);
        set(self.particles, &mut b.particles);
        set(self.rounds, &mut b.rounds);
        if let Some(t) = self.primitive_seconds {
            b.primitive_seconds = t;
        }
        if let Some(s) = self.seed {
            exp.seed = s;
        }
        exp.validate()
    }
}

impl Experiment {
    /// Check the runs and budget against [`crate::limits`] (the file's statements are checked as
    /// they are read; overrides and results files come here). Errors name the statement.
    pub fn validate(&self) -> std::result::Result<(), limits::OutOfRange> {
        let b = &self.budget;
        limits::RUNS.check_count("runs", self.runs)?;
        limits::PLAN_ITERATIONS.check_count("plan-iterations", b.plan_iterations)?;
        limits::MAX_EXPANSIONS.check_count("max-expansions", b.max_expansions)?;
        limits::PRIMITIVE_SECONDS.check("primitive-seconds", b.primitive_seconds)?;
        limits::LEARN_ITERATIONS.check_count("learn-iterations", b.learn_iterations)?;
        limits::PARTICLES.check_count("particles", b.particles)?;
        limits::ROUNDS.check_count("rounds", b.rounds)?;
        limits::PERCENT.check("margin", self.margin_percent)?;
        if let Some(t) = self.threshold_percent {
            limits::PERCENT.check("threshold", t)?;
        }
        Ok(())
    }

    /// Check every case's failures against the robot; the error names the case's line.
    pub fn check_cases(&self, robot: &Robot, file: &str) -> Result<Vec<FailureSet>> {
        self.cases
            .iter()
            .map(|c| {
                FailureSet::parse(&c.failures, robot).map_err(|e| {
                    ExperimentError {
                        file: file.to_string(),
                        line: c.line,
                        message: format!("case {}: {e}", c.name),
                    }
                    .into()
                })
            })
            .collect()
    }
}

/// Which part of an experiment to run: the `index`-th of `count` disjoint shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// From 0.
    pub index: usize,
    /// How many.
    pub count: usize,
}

impl Shard {
    /// The whole experiment.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse "I/N" (I from 0 to N − 1).
    pub fn parse(s: &str) -> Option<Shard> {
        let (i, n) = s.split_once('/')?;
        let (index, count) = (i.trim().parse().ok()?, n.trim().parse().ok()?);
        (limits::SHARDS.contains(count as f64) && index < count).then_some(Shard { index, count })
    }

    /// Whether work unit `u` (case-major: case c, run r is c·runs + r) is this shard's.
    pub fn owns(&self, u: usize) -> bool {
        u % self.count == self.index
    }
}

/// One healthy run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HealthyRun {
    /// Run index.
    pub run: usize,
    /// Its plan's seed.
    pub seed: u64,
    /// Coverage, percent.
    pub coverage_percent: f64,
    /// Its digest ([`seal`]); empty until the results are sealed, absent in files written
    /// before digests.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub digest: String,
}

/// One recovery run of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    /// Run index.
    pub run: usize,
    /// Its seed.
    pub seed: u64,
    /// The broken robot's coverage with the healthy gaits, percent.
    pub initial_percent: f64,
    /// The best coverage keeping the broken modules (after re-learning), percent.
    pub before_detaching_percent: f64,
    /// The best coverage after detaching them (and re-learning), percent.
    pub after_detaching_percent: Option<f64>,
    /// A5's outcome.
    pub outcome: RecoveryOutcome,
    /// Modules left after detaching.
    pub modules_after_detaching: Option<usize>,
    /// Every step's coverage, in order (percent).
    pub step_coverages: Vec<f64>,
    /// Its digest ([`seal`]); empty until the results are sealed, absent in files written
    /// before digests.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub digest: String,
}

/// One case's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseResult {
    /// The case's name.
    pub name: String,
    /// Its failures.
    pub failures: String,
    /// Its runs (this shard's), by run index.
    pub runs: Vec<RunResult>,
}

/// An experiment's results (or one shard's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentResults {
    /// The experiment as run (runs and seed after command-line overrides).
    pub experiment: Experiment,
    /// The robot's name and module count.
    pub robot: String,
    /// Modules.
    pub modules: usize,
    /// The threshold used, percent.
    pub threshold_percent: f64,
    /// The healthy runs (every shard runs them all: the threshold depends on them).
    pub healthy: Vec<HealthyRun>,
    /// Per case.
    pub cases: Vec<CaseResult>,
    /// The shard this is, `None` for a whole (or merged) experiment.
    pub shard: Option<Shard>,
    /// The physics every plan and re-learning ran with (absent in results written before it
    /// was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<SimParams>,
}

/// What an experiment is doing, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExperimentProgress {
    /// Work units done (healthy runs and this shard's recovery runs).
    pub done: usize,
    /// Of how many.
    pub total: usize,
    /// The work unit reporting (healthy runs first, then this shard's recovery runs).
    pub unit: usize,
    /// What that unit is doing.
    pub phase: RecoverPhase,
}

/// A learning batch evaluator that parallel runs can share.
pub type SharedEvaluator<'a> = dyn Fn(&FitnessProblem, &[Vec<f64>]) -> Vec<Fitness> + Sync + 'a;

/// How an experiment runs its independent work units: `units(n, job)` returns `job(0..n)` in
/// order, one after the other or in parallel (the CLI runs them on its thread pool, each
/// unit's own plans and learning batches nested on the same pool).
pub type UnitMap<'a> = dyn Fn(usize, &(dyn Fn(usize) -> Result<UnitResult> + Sync)) -> Vec<Result<UnitResult>>
    + Sync
    + 'a;

/// What a work unit produced.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitResult {
    /// A healthy run.
    Healthy(HealthyRun),
    /// A recovery run of case `case`.
    Recovery {
        /// The case's index.
        case: usize,
        /// The run.
        run: RunResult,
    },
}

/// Run the units one after the other.
pub fn units_in_order(
    n: usize,
    job: &(dyn Fn(usize) -> Result<UnitResult> + Sync),
) -> Vec<Result<UnitResult>> {
    (0..n).map(job).collect()
}

/// Run (a shard of) an experiment for `robot` (healthy gaits `gaits`): first the healthy runs
/// (every shard runs them all: the threshold depends on them), then this shard's recovery runs,
/// each through `units`. Plans run their primitives through `parallel`, learning batches
/// through `evaluate`. Plans and re-learnings with the same inputs are computed once (a
/// [`Memo`] shared by the runs); the results do not depend on the order the units run in.
#[allow(clippy::too_many_arguments)]
pub fn run_experiment(
    exp: &Experiment,
    robot: &Robot,
    gaits: &GaitFile,
    shard: Shard,
    parallel: &Parallel<'_>,
    evaluate: &SharedEvaluator<'_>,
    units: &UnitMap<'_>,
    memo: &Memo,
    progress: &(dyn Fn(ExperimentProgress) + Sync),
) -> Result<ExperimentResults> {
    let cases = exp.check_cases(robot, &exp.name)?;
    let params = physics_of(exp, gaits)?;
    let plan_config = |seed: u64| plan_config(exp, &params, seed);
    let mine: Vec<usize> = (0..cases.len() * exp.runs)
        .filter(|&u| shard.owns(u))
        .collect();
    let total = exp.runs + mine.len();
    let done = AtomicUsize::new(0);
    let report = |unit: usize, phase: RecoverPhase| {
        progress(ExperimentProgress {
            done: done.load(Ordering::Relaxed),
            total,
            unit,
            phase,
        })
    };
    let healthy_job = |run: usize| -> Result<UnitResult> {
        let seed = exp.seed.wrapping_add(run as u64);
        report(run, RecoverPhase::HealthyPlan);
        let p = plan_cosmo(
            robot,
            gaits,
            &FailureSet::healthy(),
            &plan_config(seed),
            parallel,
            Termination::default(),
            &mut |_| {},
        )?;
        done.fetch_add(1, Ordering::Relaxed);
        Ok(UnitResult::Healthy(HealthyRun {
            run,
            seed,
            coverage_percent: p.report.coverage_percent,
            digest: String::new(),
        }))
    };
    let mut healthy = Vec::new();
    for r in units(exp.runs, &healthy_job) {
        if let UnitResult::Healthy(h) = r? {
            healthy.push(h);
        }
    }
    let threshold = threshold_of(exp, &healthy)?;
    let recovery_job = |i: usize| -> Result<UnitResult> {
        let u = mine[i];
        let (c, run) = (u / exp.runs, u % exp.runs);
        let seed = exp.seed.wrapping_add(run as u64);
        let config = recover_config(exp, &params, threshold, seed);
        let mut eval = |p: &FitnessProblem, batch: &[Vec<f64>]| evaluate(p, batch);
        let r = recover_robot(
            robot,
            gaits,
            &cases[c],
            &config,
            parallel,
            &mut eval,
            memo,
            &mut |phase| report(exp.runs + i, phase),
        )?
        .recovery;
        done.fetch_add(1, Ordering::Relaxed);
        Ok(UnitResult::Recovery {
            case: c,
            run: run_result(&r, run, seed),
        })
    };
    let mut results: Vec<CaseResult> = exp
        .cases
        .iter()
        .map(|c| CaseResult {
            name: c.name.clone(),
            failures: c.failures.clone(),
            runs: Vec::new(),
        })
        .collect();
    for r in units(mine.len(), &recovery_job) {
        if let UnitResult::Recovery { case, run } = r? {
            results[case].runs.push(run);
        }
    }
    let mut r = ExperimentResults {
        experiment: exp.clone(),
        robot: robot.name.clone(),
        modules: robot.len(),
        threshold_percent: threshold,
        healthy,
        cases: results,
        shard: (shard.count > 1).then_some(shard),
        physics: Some(params),
    };
    seal(&mut r);
    Ok(r)
}

/// The experiment's physics: its override, else what its gaits were learned with.
fn physics_of(exp: &Experiment, gaits: &GaitFile) -> Result<SimParams> {
    match &exp.physics {
        Some(p) => {
            p.validate()?;
            Ok(p.clone())
        }
        None => super::learn::recorded_physics(gaits, "the experiment's gait file"),
    }
}

/// The plan of a run with seed `seed`.
fn plan_config(exp: &Experiment, params: &SimParams, seed: u64) -> CosmoPlanConfig {
    let b = &exp.budget;
    CosmoPlanConfig {
        rrt: RrtParams {
            max_iterations: b.plan_iterations,
            max_expansions: b.max_expansions,
            goal_bias: 0.0,
            seed,
        },
        primitive_seconds: b.primitive_seconds,
        params: params.clone(),
        goal: None,
    }
}

/// The threshold: the file's, else under the healthy runs' lowest coverage.
fn threshold_of(exp: &Experiment, healthy: &[HealthyRun]) -> Result<f64, ThresholdError> {
    match exp.threshold_percent {
        Some(t) => Ok(t),
        None => {
            let c: Vec<f64> = healthy.iter().map(|h| h.coverage_percent).collect();
            // Experiments have at least one run (the parser's and check_whole's rule).
            threshold_from_healthy(&c, exp.margin_percent).unwrap_or(Ok(0.0))
        }
    }
}

/// How a recovery run with seed `seed` recovers.
fn recover_config(
    exp: &Experiment,
    params: &SimParams,
    threshold: f64,
    seed: u64,
) -> RecoverConfig {
    let b = &exp.budget;
    RecoverConfig {
        plan: plan_config(exp, params, seed),
        learn_iterations: b.learn_iterations,
        particles: b.particles,
        seed,
        max_rounds: b.rounds,
        threshold_percent: Some(threshold),
        healthy_runs: 1,
        margin_percent: exp.margin_percent,
        always_detach: true,
    }
}

/// What a recovery run records.
fn run_result(r: &RecoveryReport, run: usize, seed: u64) -> RunResult {
    let modules_after = r.steps.iter().find_map(|s| match s {
        RecoveryStep::Detach { modules_after, .. } => Some(*modules_after),
        _ => None,
    });
    RunResult {
        run,
        seed,
        initial_percent: r.initial_coverage_percent,
        before_detaching_percent: r.best_before_detaching_percent,
        after_detaching_percent: r.best_after_detaching_percent,
        outcome: r.outcome,
        modules_after_detaching: modules_after,
        step_coverages: r.plan_coverages(),
        digest: String::new(),
    }
}

/// An experiment whose work units run elsewhere (the browser's worker pool), one at a time or
/// resumed from stored results: it says what each unit is (a healthy plan, or a recovery as a
/// [`RecoverRun`]) and gathers their results into the [`ExperimentResults`] that
/// [`run_experiment`] gives for the same file. Units: the healthy runs first (0..runs), then
/// case c's run r as runs + c·runs + r.
#[derive(Debug, Clone)]
pub struct ExperimentRun {
    exp: Experiment,
    robot: Robot,
    gaits: GaitFile,
    cases: Vec<FailureSet>,
    params: SimParams,
    healthy: Vec<Option<HealthyRun>>,
    runs: Vec<Option<RunResult>>,
}

impl ExperimentRun {
    /// The experiment `exp` (read from `file`) for `robot` with healthy gaits `gaits`; a case
    /// that does not fit the robot is an error naming the file and its line.
    pub fn new(
        exp: &Experiment,
        robot: &Robot,
        gaits: &GaitFile,
        file: &str,
    ) -> Result<ExperimentRun> {
        let cases = exp.check_cases(robot, file)?;
        Ok(ExperimentRun {
            exp: exp.clone(),
            robot: robot.clone(),
            gaits: gaits.clone(),
            params: physics_of(exp, gaits)?,
            healthy: vec![None; exp.runs],
            runs: vec![None; cases.len() * exp.runs],
            cases,
        })
    }

    /// The experiment.
    pub fn experiment(&self) -> &Experiment {
        &self.exp
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The healthy gaits.
    pub fn gaits(&self) -> &GaitFile {
        &self.gaits
    }

    /// Work units in all.
    pub fn units(&self) -> usize {
        self.healthy.len() + self.runs.len()
    }

    /// Work units done.
    pub fn done(&self) -> usize {
        self.healthy.iter().filter(|h| h.is_some()).count()
            + self.runs.iter().filter(|r| r.is_some()).count()
    }

    /// Whether unit `u` is done.
    pub fn is_done(&self, u: usize) -> bool {
        match u.checked_sub(self.exp.runs) {
            None => self.healthy.get(u).is_some_and(Option::is_some),
            Some(i) => self.runs.get(i).is_some_and(Option::is_some),
        }
    }

    /// The plan of healthy run `run` (its coverage goes to [`Self::tell_healthy`]).
    pub fn healthy_plan(&self, run: usize) -> CosmoPlanConfig {
        plan_config(
            &self.exp,
            &self.params,
            self.exp.seed.wrapping_add(run as u64),
        )
    }

    /// Healthy run `run`'s coverage.
    pub fn tell_healthy(&mut self, run: usize, coverage_percent: f64) {
        if let Some(h) = self.healthy.get_mut(run) {
            *h = Some(HealthyRun {
                run,
                seed: self.exp.seed.wrapping_add(run as u64),
                coverage_percent,
                digest: String::new(),
            });
        }
    }

    /// The threshold, once every healthy run is done (an error if they cover too little to
    /// set one).
    pub fn threshold(&self) -> Option<Result<f64, ThresholdError>> {
        let healthy: Option<Vec<HealthyRun>> = self.healthy.iter().cloned().collect();
        healthy.map(|h| threshold_of(&self.exp, &h))
    }

    /// The case and run of recovery unit `u` (from `runs` on).
    pub fn case_run(&self, u: usize) -> Option<(usize, usize)> {
        let i = u.checked_sub(self.exp.runs)?;
        (i < self.runs.len()).then(|| (i / self.exp.runs, i % self.exp.runs))
    }

    /// The recovery of unit `u`, once the threshold is known.
    pub fn recovery(&self, u: usize) -> Result<RecoverRun> {
        let bad = |expected| crate::RequestError::NoSuch {
            what: "unit",
            index: u,
            expected,
        };
        let (c, run) = self
            .case_run(u)
            .ok_or(bad("a recovery unit (after the healthy runs)"))?;
        let threshold = self
            .threshold()
            .ok_or(bad("the healthy runs done first (they set the threshold)"))??;
        let seed = self.exp.seed.wrapping_add(run as u64);
        RecoverRun::new(
            &self.robot,
            &self.gaits,
            &self.cases[c],
            &recover_config(&self.exp, &self.params, threshold, seed),
        )
    }

    /// Unit `u`'s recovery report; returns what the results record of it.
    pub fn tell_recovery(&mut self, u: usize, report: &RecoveryReport) -> Option<RunResult> {
        let (c, run) = self.case_run(u)?;
        let r = run_result(report, run, self.exp.seed.wrapping_add(run as u64));
        self.runs[c * self.exp.runs + run] = Some(r.clone());
        Some(r)
    }

    /// A recorded run result for unit `u` (resuming from stored results).
    pub fn restore_recovery(&mut self, u: usize, result: RunResult) -> Result<()> {
        let ok = self.case_run(u).filter(|&(_, run)| {
            run == result.run && result.seed == self.exp.seed.wrapping_add(run as u64)
        });
        let Some((c, run)) = ok else {
            return Err(crate::RequestError::NoSuch {
                what: "stored run of unit",
                index: u,
                expected: "the result of this unit's run and seed",
            }
            .into());
        };
        self.runs[c * self.exp.runs + run] = Some(result);
        Ok(())
    }

    /// The results so far: every healthy run done and every recovery run done (by case, in run
    /// order); complete, they equal [`run_experiment`]'s.
    pub fn results(&self) -> ExperimentResults {
        let mut r = ExperimentResults {
            experiment: self.exp.clone(),
            robot: self.robot.name.clone(),
            modules: self.robot.len(),
            threshold_percent: self.threshold().and_then(|t| t.ok()).unwrap_or(0.0),
            healthy: self.healthy.iter().flatten().cloned().collect(),
            cases: self
                .exp
                .cases
                .iter()
                .enumerate()
                .map(|(c, case)| CaseResult {
                    name: case.name.clone(),
                    failures: case.failures.clone(),
                    runs: self.runs[c * self.exp.runs..(c + 1) * self.exp.runs]
                        .iter()
                        .flatten()
                        .cloned()
                        .collect(),
                })
                .collect(),
            shard: None,
            physics: Some(self.params.clone()),
        };
        seal(&mut r);
        r
    }
}

/// Join shard results into the result of the unsharded run: the same experiment, every shard
/// of one split exactly once, runs back in order.
pub fn merge(parts: &[ExperimentResults]) -> std::result::Result<ExperimentResults, String> {
    let first = parts.first().ok_or("nothing to merge")?;
    for (i, p) in parts.iter().enumerate() {
        check_whole(p).map_err(|e| format!("part {}: {e}", i + 1))?;
    }
    let count = first.shard.map_or(1, |s| s.count);
    let mut seen = vec![false; count];
    for p in parts {
        let s = p.shard.unwrap_or(Shard::ALL);
        let what = |field: &str| {
            format!(
                "shard {}/{} is of another experiment than shard {}: its {field} differs",
                s.index,
                s.count,
                first
                    .shard
                    .map_or("0/1".into(), |f| format!("{}/{}", f.index, f.count))
            )
        };
        if p.experiment != first.experiment {
            return Err(what("experiment"));
        }
        if p.robot != first.robot || p.modules != first.modules {
            return Err(what("robot"));
        }
        if p.physics != first.physics {
            return Err(what("physics"));
        }
        if p.threshold_percent.to_bits() != first.threshold_percent.to_bits()
            || p.healthy != first.healthy
        {
            return Err(what("healthy runs or threshold"));
        }
        if s.count != count {
            return Err(format!("shards of {} and {} parts mixed", count, s.count));
        }
        if std::mem::replace(&mut seen[s.index], true) {
            return Err(format!("shard {}/{} given twice", s.index, s.count));
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(format!("shard {i}/{count} is missing"));
    }
    let mut merged = first.clone();
    merged.shard = None;
    for (c, case) in merged.cases.iter_mut().enumerate() {
        case.runs = parts.iter().flat_map(|p| p.cases[c].runs.clone()).collect();
        case.runs.sort_by_key(|r| r.run);
    }
    check_whole(&merged).map_err(|e| format!("merged: {e}"))?;
    Ok(merged)
}

impl ExperimentResults {
    /// Read a results file (whole, merged or one shard) strictly: unknown fields refused,
    /// errors naming the file and the JSON path, then [`check_whole`] (the message naming the
    /// unit). Says whether its units carry digests.
    pub fn from_json(text: &str, file: &str) -> Result<(ExperimentResults, Sealed)> {
        let r: ExperimentResults = crate::json::read(text, file)?;
        let sealed = check_whole(&r).map_err(|m| crate::json::JsonError::at(file, "", m))?;
        Ok((r, sealed))
    }
}

/// Whether a results file's units carry digests (see [`seal`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sealed {
    /// Every unit has its digest, and each matches the unit's content.
    Yes,
    /// No unit has one: a file written before digests. Everything else is checked; its
    /// numbers cannot be checked against hand edits.
    BeforeDigests,
}

/// What a unit's digest covers beside the unit itself: everything that says what it is a
/// result of, so a run moved to another case or experiment no longer matches.
#[derive(Serialize)]
struct DigestInput<'a, T> {
    format: &'static str,
    experiment: &'a Experiment,
    robot: &'a str,
    modules: usize,
    physics: &'a Option<SimParams>,
    case: Option<(&'a str, &'a str)>,
    unit: &'a T,
}

/// The digest of a unit (its `digest` field emptied) of results `r`, for case `case` (name
/// and failures; `None` for a healthy run): SHA-256 over the JSON of the unit and its context,
/// the first 16 bytes in hex. It is not a signature (anyone can compute it); it catches a
/// number edited by hand, a run moved between cases, a unit of another experiment.
fn unit_digest<T: Serialize>(
    r: &ExperimentResults,
    case: Option<(&str, &str)>,
    unit: &T,
) -> String {
    use sha2::Digest;
    let input = DigestInput {
        format: "cosmo-lab results unit 1",
        experiment: &r.experiment,
        robot: &r.robot,
        modules: r.modules,
        physics: &r.physics,
        case,
        unit,
    };
    let json = serde_json::to_vec(&input).expect("results serialise");
    sha2::Sha256::digest(&json)[..16]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn healthy_digest(r: &ExperimentResults, h: &HealthyRun) -> String {
    let unit = HealthyRun {
        digest: String::new(),
        ..h.clone()
    };
    unit_digest(r, None, &unit)
}

fn run_digest(r: &ExperimentResults, case: &CaseResult, run: &RunResult) -> String {
    let unit = RunResult {
        digest: String::new(),
        ..run.clone()
    };
    unit_digest(r, Some((&case.name, &case.failures)), &unit)
}

/// Give every unit of `r` its digest (what [`check_whole`] checks). Results are sealed where
/// they are made ([`run_experiment`], [`ExperimentRun::results`]); merging keeps the shards'
/// digests and never seals, so a file written before digests stays one.
pub fn seal(r: &mut ExperimentResults) {
    let healthy: Vec<String> = r.healthy.iter().map(|h| healthy_digest(r, h)).collect();
    let runs: Vec<Vec<String>> = r
        .cases
        .iter()
        .map(|c| c.runs.iter().map(|x| run_digest(r, c, x)).collect())
        .collect();
    for (h, d) in r.healthy.iter_mut().zip(healthy) {
        h.digest = d;
    }
    for (c, ds) in r.cases.iter_mut().zip(runs) {
        for (x, d) in c.runs.iter_mut().zip(ds) {
            x.digest = d;
        }
    }
}

/// Check the units' digests: all present and matching, or none present (a file written before
/// digests). The message names the unit.
fn check_digests(r: &ExperimentResults) -> std::result::Result<Sealed, String> {
    let mut units: Vec<(String, &str, String)> = r
        .healthy
        .iter()
        .map(|h| {
            (
                format!("healthy run {}", h.run),
                h.digest.as_str(),
                healthy_digest(r, h),
            )
        })
        .collect();
    for c in &r.cases {
        for x in &c.runs {
            units.push((
                format!("case '{}' run {}", c.name, x.run),
                x.digest.as_str(),
                run_digest(r, c, x),
            ));
        }
    }
    if units.iter().all(|(_, d, _)| d.is_empty()) {
        return Ok(Sealed::BeforeDigests);
    }
    for (what, got, want) in &units {
        if got.is_empty() {
            return Err(format!(
                "{what}: no digest, though the file's other units have one (a unit added by hand?)"
            ));
        }
        if got != want {
            return Err(format!(
                "{what}: digest {got} does not match its content ({want}): the unit was edited \
                 after it was written, or belongs to another case or experiment"
            ));
        }
    }
    Ok(Sealed::Yes)
}

/// The most shards an experiment may be split into (a cluster's job array is far smaller).
pub const MAX_SHARDS: usize = limits::SHARDS.hi as usize;

/// Check that a results file (whole, merged or one shard) is exactly what its experiment says it
/// holds: a valid shard, every case of the experiment in order with its failures, every healthy
/// run once, every run of this shard once and no other (by run index and seed), coverages within
/// 0–100 %, module counts within the robot's, the threshold the one the experiment and its
/// healthy runs give, and every unit's digest its content's (or none: a file written before
/// digests, which the answer says). The message names the unit that is wrong.
pub fn check_whole(r: &ExperimentResults) -> std::result::Result<Sealed, String> {
    let e = &r.experiment;
    let shard = r.shard.unwrap_or(Shard::ALL);
    if shard.count == 0 || shard.count > MAX_SHARDS || shard.index >= shard.count {
        return Err(format!(
            "shard {}/{}: expected I/N with 1 ≤ N ≤ {MAX_SHARDS} and I < N",
            shard.index, shard.count
        ));
    }
    e.validate().map_err(|err| format!("experiment: {err}"))?;
    for (what, p) in [("physics", &r.physics), ("experiment.physics", &e.physics)] {
        if let Some(p) = p {
            p.validate().map_err(|err| format!("{what}: {err}"))?;
        }
    }
    let percent = |what: String, p: f64| {
        if (0.0..=100.0).contains(&p) {
            Ok(())
        } else {
            Err(format!("{what}: {p} %, expected 0–100"))
        }
    };
    percent("threshold_percent".into(), r.threshold_percent)?;
    if r.modules == 0 {
        return Err("modules: 0".into());
    }
    if r.healthy.len() != e.runs {
        return Err(format!(
            "healthy: {} runs, the experiment has {}",
            r.healthy.len(),
            e.runs
        ));
    }
    for (i, h) in r.healthy.iter().enumerate() {
        if h.run != i || h.seed != e.seed.wrapping_add(i as u64) {
            return Err(format!(
                "healthy run {i}: holds run {} with seed {}, expected run {i} with seed {}",
                h.run,
                h.seed,
                e.seed.wrapping_add(i as u64)
            ));
        }
        percent(format!("healthy run {i}"), h.coverage_percent)?;
    }
    if r.cases.len() != e.cases.len() {
        return Err(format!(
            "cases: {} cases, the experiment has {}",
            r.cases.len(),
            e.cases.len()
        ));
    }
    for (c, (got, want)) in r.cases.iter().zip(&e.cases).enumerate() {
        if got.name != want.name || got.failures != want.failures {
            return Err(format!(
                "case {c}: '{}' ({}), the experiment's is '{}' ({})",
                got.name, got.failures, want.name, want.failures
            ));
        }
        let owned: Vec<usize> = (0..e.runs)
            .filter(|&run| shard.owns(c * e.runs + run))
            .collect();
        let held: Vec<usize> = got.runs.iter().map(|x| x.run).collect();
        if held != owned {
            let missing: Vec<_> = owned.iter().filter(|r| !held.contains(r)).collect();
            let extra: Vec<_> = held.iter().filter(|r| !owned.contains(r)).collect();
            return Err(format!(
                "case '{}': runs {held:?}, expected {owned:?} (missing {missing:?}, extra or \
                 repeated {extra:?})",
                got.name
            ));
        }
        for run in &got.runs {
            let at = |what: &str| format!("case '{}' run {}: {what}", got.name, run.run);
            if run.seed != e.seed.wrapping_add(run.run as u64) {
                return Err(at(&format!(
                    "seed {}, expected {}",
                    run.seed,
                    e.seed.wrapping_add(run.run as u64)
                )));
            }
            percent(at("initial_percent"), run.initial_percent)?;
            percent(at("before_detaching_percent"), run.before_detaching_percent)?;
            if let Some(p) = run.after_detaching_percent {
                percent(at("after_detaching_percent"), p)?;
            }
            for (k, &p) in run.step_coverages.iter().enumerate() {
                percent(at(&format!("step_coverages[{k}]")), p)?;
            }
            if let Some(m) = run.modules_after_detaching {
                if m == 0 || m > r.modules {
                    return Err(at(&format!(
                        "modules_after_detaching {m}, the robot has {}",
                        r.modules
                    )));
                }
            }
        }
    }
    // The threshold is the experiment's, or follows from the healthy runs.
    match threshold_of(e, &r.healthy) {
        Ok(t) if t.to_bits() == r.threshold_percent.to_bits() => {}
        Ok(t) => {
            return Err(format!(
                "threshold_percent: {} %, but the experiment and its healthy runs give {t} %",
                r.threshold_percent
            ))
        }
        Err(err) => return Err(format!("threshold_percent: {err}")),
    }
    check_digests(r)
}

/// The results as CSV: one row per run (healthy runs first, case "healthy").
pub fn to_csv(r: &ExperimentResults) -> String {
    let mut s = String::from(
        "experiment,robot,case,failures,run,seed,threshold_percent,initial_percent,before_detaching_percent,after_detaching_percent,modules_after_detaching,outcome\n",
    );
    let e = &r.experiment.name;
    for h in &r.healthy {
        s.push_str(&format!(
            "{e},{},healthy,,{},{},{},{},,,,\n",
            r.robot, h.run, h.seed, r.threshold_percent, h.coverage_percent
        ));
    }
    for c in &r.cases {
        for run in &c.runs {
            let outcome = serde_json::to_value(run.outcome)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            s.push_str(&format!(
                "{e},{},{},\"{}\",{},{},{},{},{},{},{},{}\n",
                r.robot,
                c.name,
                c.failures,
                run.run,
                run.seed,
                r.threshold_percent,
                run.initial_percent,
                run.before_detaching_percent,
                run.after_detaching_percent
                    .map_or(String::new(), |v| v.to_string()),
                run.modules_after_detaching
                    .map_or(String::new(), |v| v.to_string()),
                outcome
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_good_file_parses_and_bad_ones_say_where() {
        let e = parse_experiment(
            "name t\nrobot cross\nruns 3\nseed 9\nplan-iterations 5\nthreshold 20\ncase c-fix 0:fix\ncase arm 1:free,2:free\n",
            "x.experiment",
        )
        .unwrap();
        assert_eq!(e.runs, 3);
        assert_eq!(e.budget.plan_iterations, 5);
        assert_eq!(e.budget.learn_iterations, 200);
        assert_eq!(e.threshold_percent, Some(20.0));
        assert_eq!(e.cases[1].failures, "1:free,2:free");
        let cases: &[(&str, usize, &str)] = &[
            ("robot cross\ncase a\n", 2, "case takes a name and failures"),
            (
                "robot cross\nruns zero\ncase a 0:fix\n",
                2,
                "whole number, 1 to 10 000, not 'zero'",
            ),
            ("robot cross\ncase a 0:fix\ncase a 1:fix\n", 3, "twice"),
            (
                "robot cross\nruns 2\nrobot dog\ncase a 0:fix\n",
                3,
                "robot is given twice (first on line 1)",
            ),
            (
                "name a\nrobot cross\nname b\ncase a 0:fix\n",
                3,
                "name is given twice",
            ),
            (
                "robot cross\nruns 2\nruns 3\ncase a 0:fix\n",
                3,
                "runs is given twice",
            ),
            ("case a 0:fix\n", 1, "no robot"),
            ("robot cross\n", 1, "no case"),
            (
                "robot cross\nbudget 3\ncase a 0:fix\n",
                2,
                "unknown statement 'budget'",
            ),
            (
                "robot cross\nthreshold 120\ncase a 0:fix\n",
                2,
                "0 to 100 %",
            ),
        ];
        for (text, line, needle) in cases {
            let err = parse_experiment(text, "x.experiment").unwrap_err();
            assert_eq!(err.line, *line, "{text}: {err}");
            assert!(err.to_string().contains(needle), "{err}");
        }
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let bad = parse_experiment(
            "robot cross\ncase a 0:fix\n\ncase b 12:fix\n",
            "x.experiment",
        )
        .unwrap();
        let e = bad
            .check_cases(&robot, "x.experiment")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.experiment:4: case b:"), "{e}");
    }

    #[test]
    fn shards_split_the_work_disjointly() {
        assert_eq!(Shard::parse("1/3"), Some(Shard { index: 1, count: 3 }));
        assert_eq!(Shard::parse("3/3"), None);
        assert_eq!(Shard::parse("0/0"), None);
        let shards: Vec<Shard> = (0..3).map(|i| Shard { index: i, count: 3 }).collect();
        for u in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.owns(u)).count(), 1);
        }
    }

    #[test]
    fn units_run_one_by_one_and_resumed_give_run_experiments_results() {
        use crate::experiment::recover::RecoverNeed;
        let text = include_str!("../../robots/experiments/tiny.experiment");
        let mut exp = parse_experiment(text, "tiny.experiment").unwrap();
        // No threshold: it comes from the healthy runs (which cover little at this budget: a
        // margin under their lowest coverage).
        exp.threshold_percent = None;
        exp.margin_percent = 0.1;
        let robot = crate::experiment::shipped_robot(&exp.robot)
            .unwrap()
            .unwrap();
        let gaits = crate::experiment::shipped_gaits(&exp.robot)
            .unwrap()
            .unwrap();
        let whole = run_experiment(
            &exp,
            &robot,
            &gaits,
            Shard::ALL,
            &crate::experiment::plan::sequential,
            &|p, b| p.evaluate_all(b),
            &units_in_order,
            &Memo::default(),
            &|_| {},
        )
        .unwrap();
        let plan = |r: &Robot, f: &FailureSet, g: &GaitFile, c: &CosmoPlanConfig| {
            plan_cosmo(
                r,
                g,
                f,
                c,
                &crate::experiment::plan::sequential,
                Termination::default(),
                &mut |_| {},
            )
            .unwrap()
            .report
            .coverage_percent
        };
        let mut run = ExperimentRun::new(&exp, &robot, &gaits, "tiny.experiment").unwrap();
        assert_eq!(run.units(), 2 + 2 * 2);
        assert!(
            run.recovery(2).is_err(),
            "no threshold before the healthy runs"
        );
        for h in 0..2 {
            let c = plan(&robot, &FailureSet::healthy(), &gaits, &run.healthy_plan(h));
            run.tell_healthy(h, c);
        }
        assert_eq!(run.threshold(), Some(Ok(whole.threshold_percent)));
        // Units in another order, and one of them "stored" and restored in a fresh run.
        let mut stored = None;
        for u in [5, 2, 4, 3] {
            let mut rec = run.recovery(u).unwrap();
            loop {
                match rec.need() {
                    RecoverNeed::Plan {
                        robot: r,
                        failures: f,
                        gaits: g,
                        config: c,
                        ..
                    } => {
                        let c = plan(r, f, g, &c);
                        rec.tell_plan(c).unwrap();
                    }
                    RecoverNeed::Learn {
                        robot: r,
                        failures: f,
                        config: lc,
                        ..
                    } => {
                        let g = crate::experiment::learn::learn(
                            r,
                            f,
                            &lc,
                            &mut |p, b| p.evaluate_all(b),
                            &mut |_| {},
                        )
                        .unwrap();
                        rec.tell_learned(g);
                    }
                    RecoverNeed::Done => break,
                }
            }
            let r = run
                .tell_recovery(u, &rec.finish().unwrap().recovery)
                .unwrap();
            if u == 4 {
                stored = Some(serde_json::to_string(&r).unwrap());
            }
        }
        assert_eq!(run.done(), 6);
        assert_eq!(run.results(), whole);
        let mut resumed = ExperimentRun::new(&exp, &robot, &gaits, "tiny.experiment").unwrap();
        let back: RunResult = serde_json::from_str(&stored.unwrap()).unwrap();
        assert!(
            resumed.restore_recovery(5, back.clone()).is_err(),
            "another unit's result"
        );
        resumed.restore_recovery(4, back).unwrap();
        assert!(resumed.is_done(4) && !resumed.is_done(5));
    }
}
