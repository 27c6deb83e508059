//! The recovery run of a broken CoSMO robot (A5, method §8) with the real planner and learner:
//! the procedure of [`super::procedure`], planning with the CoSMO RRT (coverage) and re-learning
//! with warm-started PSO, and the threshold computed from healthy plans when not given.
//!
//! The procedure itself is in `procedure`, the memo of work already done in `memo`, the file
//! in `file`.

use super::memo::{learn_key, plan_key, NeedKind, RecoveryMemo};
use super::{
    threshold_from_healthy, Need, Recovery, RecoveryParams, RecoveryReport, RecoveryStep, Round,
};
use crate::cosmo_plan::{plan_cosmo, CosmoPlanConfig, Parallel};
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::learn::{learn, BatchEvaluator, LearnConfig, OptimizerChoice};
use crate::optimize::PsoParams;
use crate::plan::Termination;
use crate::robot::Robot;
use crate::Result;
use serde::Serialize;

/// How to recover.
#[derive(Debug, Clone)]
pub struct RecoveryRunConfig {
    /// Every plan's budget (default 300 iterations, 10 expansions, 15 s primitives). Every plan
    /// uses the same RRT seed, so coverages differ by the robot and its gaits, not the samples.
    pub plan: CosmoPlanConfig,
    /// PSO iterations per primitive of a re-learning (default 200) and swarm size (20).
    pub learn_iterations: usize,
    /// Swarm size.
    pub particles: usize,
    /// Seed of the learning runs: round k of a phase uses seed + 1000·k (+ 500 after detaching).
    pub seed: u64,
    /// Re-learning rounds per phase at most (default 3).
    pub max_rounds: usize,
    /// The threshold (percent); `None`: computed from `healthy_runs` plans of the healthy robot.
    pub threshold_percent: Option<f64>,
    /// Healthy plans for the threshold (seeds plan seed, +1, ...). Default 3.
    pub healthy_runs: usize,
    /// How far under the healthy minimum the threshold sits, percentage points. Default 2.
    pub margin_percent: f64,
    /// Run the detaching phase even after a recovery without it, for the record (default
    /// false; experiments set it).
    pub always_detach: bool,
}

impl Default for RecoveryRunConfig {
    fn default() -> Self {
        RecoveryRunConfig {
            plan: CosmoPlanConfig::default(),
            learn_iterations: 200,
            particles: 20,
            seed: 0,
            max_rounds: 3,
            threshold_percent: None,
            healthy_runs: 3,
            margin_percent: 2.0,
            always_detach: false,
        }
    }
}

impl RecoveryRunConfig {
    /// Check every number against [`crate::limits`] before anything runs (a budget that would
    /// fail at the first re-learning, after the healthy plans, is refused at once).
    pub fn validate(&self) -> Result<()> {
        use crate::limits::{HEALTHY_RUNS, LEARN_ITERATIONS, PARTICLES, PERCENT, ROUNDS};
        self.plan.validate()?;
        LEARN_ITERATIONS.check_count("learn_iterations", self.learn_iterations)?;
        PARTICLES.check_count("particles", self.particles)?;
        ROUNDS.check_count("rounds", self.max_rounds)?;
        HEALTHY_RUNS.check_count("healthy_runs", self.healthy_runs)?;
        PERCENT.check("margin_percent", self.margin_percent)?;
        if let Some(t) = self.threshold_percent {
            PERCENT.check("threshold_percent", t)?;
        }
        Ok(())
    }
}

/// A recovery and where its threshold came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecoveryRunReport {
    /// Coverages of the healthy plans the threshold came from (empty when it was given).
    pub healthy_coverage_percent: Vec<f64>,
    /// The recovery.
    #[serde(flatten)]
    pub recovery: RecoveryReport,
}

/// What a recovery is doing, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecoveryPhase {
    /// Planning the healthy robot for the threshold.
    HealthyPlan,
    /// Planning.
    Plan,
    /// Re-learning.
    Relearn,
}

/// What a [`RecoveryRun`] needs next.
// One at a time, never stored in bulk: the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum RecoveryRunNeed<'a> {
    /// The coverage of a plan of `robot` with `failures` and `gaits` under `config`: answer
    /// with [`RecoveryRun::tell_plan`].
    Plan {
        /// What the plan is for.
        phase: RecoveryPhase,
        /// The robot.
        robot: &'a Robot,
        /// Its failures.
        failures: &'a FailureSet,
        /// Its gaits.
        gaits: &'a GaitFile,
        /// The plan's budget and seed.
        config: CosmoPlanConfig,
    },
    /// Gaits learned for `robot` with `failures` under `config` (warm-started): answer with
    /// [`RecoveryRun::tell_learned`].
    Learn {
        /// The robot.
        robot: &'a Robot,
        /// Its failures.
        failures: &'a FailureSet,
        /// The learning run, its warm start and seed included.
        config: LearnConfig,
        /// Which round of which phase.
        round: Round,
    },
    /// Finished: [`RecoveryRun::finish`] gives the report.
    Done,
}

/// A recovery with the real planner's and learner's settings (the threshold from healthy plans
/// when not given, each round's learning seed), as a state machine: the browser answers its
/// needs from the worker pool, [`recover_robot`] natively.
#[derive(Debug, Clone)]
pub struct RecoveryRun {
    config: RecoveryRunConfig,
    robot: Robot,
    gaits: GaitFile,
    failures: FailureSet,
    healthy: Vec<f64>,
    recovery: Option<Recovery>,
}

impl RecoveryRun {
    /// A recovery of `robot` broken as `failures`, from `gaits` (the healthy robot's).
    pub fn new(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &RecoveryRunConfig,
    ) -> Result<RecoveryRun> {
        config.validate()?;
        let mut run = RecoveryRun {
            config: config.clone(),
            robot: robot.clone(),
            gaits: gaits.clone(),
            failures: failures.clone(),
            healthy: Vec::new(),
            recovery: None,
        };
        if let Some(t) = config.threshold_percent {
            run.start(t);
        }
        Ok(run)
    }

    fn start(&mut self, threshold: f64) {
        let params = RecoveryParams {
            threshold_percent: threshold,
            max_rounds: self.config.max_rounds,
            always_detach: self.config.always_detach,
        };
        self.recovery = Some(Recovery::new(
            &self.robot,
            &self.failures,
            &self.gaits,
            &params,
        ));
    }

    /// The threshold, once known.
    pub fn threshold(&self) -> Option<f64> {
        self.config.threshold_percent.or_else(|| {
            (self.healthy.len() >= self.config.healthy_runs)
                .then(|| threshold_from_healthy(&self.healthy, self.config.margin_percent))
                .flatten()
                .and_then(|t| t.ok())
        })
    }

    /// Coverages of the healthy plans so far.
    pub fn healthy(&self) -> &[f64] {
        &self.healthy
    }

    /// The recovery's steps so far.
    pub fn steps(&self) -> &[RecoveryStep] {
        self.recovery.as_ref().map_or(&[], |r| r.steps())
    }

    /// The robot and failures being worked on (the detached robot after detaching).
    pub fn current(&self) -> (&Robot, &FailureSet) {
        self.recovery
            .as_ref()
            .map_or((&self.robot, &self.failures), |r| r.current())
    }

    /// The memo key of what the run needs now (`None` when it is done): a plan's or a learning
    /// run's exact inputs and budget.
    fn need_key(&self) -> Option<(NeedKind, String)> {
        match self.need() {
            RecoveryRunNeed::Plan {
                robot,
                failures,
                gaits,
                config,
                ..
            } => Some((
                NeedKind::Plan,
                plan_key(robot, failures, gaits, &config, &self.config.plan),
            )),
            RecoveryRunNeed::Learn {
                robot,
                failures,
                config,
                ..
            } => Some((
                NeedKind::Learn,
                learn_key(robot, failures, &config, &self.gaits, &self.config),
            )),
            RecoveryRunNeed::Done => None,
        }
    }

    /// Answer every need `memo` holds the result of, so that what [`RecoveryRun::need`] says
    /// next is new work (or done). The browser's driver calls it before each request.
    pub fn answer_from(&mut self, memo: &RecoveryMemo) -> Result<()> {
        loop {
            match self.need_key() {
                Some((NeedKind::Plan, key)) => match memo.cached(&memo.plans, &key) {
                    Some(c) => self.tell_plan(c)?,
                    None => return Ok(()),
                },
                Some((NeedKind::Learn, key)) => match memo.cached(&memo.learned, &key) {
                    Some(g) => self.tell_learned(g),
                    None => return Ok(()),
                },
                None => return Ok(()),
            }
        }
    }

    /// [`RecoveryRun::tell_plan`], remembering the coverage in `memo`.
    pub fn tell_plan_to(&mut self, coverage: f64, memo: &RecoveryMemo) -> Result<()> {
        crate::limits::PERCENT.check("coverage_percent", coverage)?;
        if let Some((NeedKind::Plan, key)) = self.need_key() {
            memo.insert(&memo.plans, key, coverage);
        }
        self.tell_plan(coverage)
    }

    /// [`RecoveryRun::tell_learned`], remembering the gaits in `memo`.
    pub fn tell_learned_to(&mut self, gaits: GaitFile, memo: &RecoveryMemo) {
        if let Some((NeedKind::Learn, key)) = self.need_key() {
            memo.insert(&memo.learned, key, gaits.clone());
        }
        self.tell_learned(gaits);
    }

    /// What the run needs next.
    pub fn need(&self) -> RecoveryRunNeed<'_> {
        let Some(rec) = &self.recovery else {
            let mut c = self.config.plan.clone();
            c.rrt.seed = self
                .config
                .plan
                .rrt
                .seed
                .wrapping_add(self.healthy.len() as u64);
            return RecoveryRunNeed::Plan {
                phase: RecoveryPhase::HealthyPlan,
                robot: &self.robot,
                failures: FailureSet::healthy_ref(),
                gaits: &self.gaits,
                config: c,
            };
        };
        match rec.need() {
            Need::Plan {
                robot,
                failures,
                gaits,
            } => RecoveryRunNeed::Plan {
                phase: RecoveryPhase::Plan,
                robot,
                failures,
                gaits,
                config: self.config.plan.clone(),
            },
            Need::Relearn {
                robot,
                failures,
                gaits,
                round,
            } => {
                let config = &self.config;
                let mut lc = LearnConfig::new(robot);
                lc.optimizer = OptimizerChoice::Pso(PsoParams {
                    particles: config.particles,
                    ..PsoParams::default()
                });
                lc.iterations = config.learn_iterations;
                lc.seed = config
                    .seed
                    .wrapping_add(1000 * round.round as u64 + if round.detached { 500 } else { 0 });
                lc.seconds = config.plan.primitive_seconds;
                lc.params = config.plan.params.clone();
                lc.warm_start = Some(gaits.clone());
                RecoveryRunNeed::Learn {
                    robot,
                    failures,
                    config: lc,
                    round,
                }
            }
            Need::Done => RecoveryRunNeed::Done,
        }
    }

    /// The coverage of the plan asked for (percent).
    pub fn tell_plan(&mut self, coverage: f64) -> Result<()> {
        crate::limits::PERCENT.check("coverage_percent", coverage)?;
        match &mut self.recovery {
            Some(r) => r.tell_plan(coverage),
            None => {
                // Only a run without a given threshold plans the healthy robot (one with a
                // threshold starts recovering in `new`).
                self.healthy.push(coverage);
                if self.healthy.len() >= self.config.healthy_runs {
                    // At least one healthy plan (healthy_runs ≥ 1, validated): a threshold or
                    // the error that there is none.
                    if let Some(t) =
                        threshold_from_healthy(&self.healthy, self.config.margin_percent)
                    {
                        self.start(t?);
                    }
                }
                Ok(())
            }
        }
    }

    /// The gaits of the learning run asked for.
    pub fn tell_learned(&mut self, gaits: GaitFile) {
        if let Some(r) = &mut self.recovery {
            r.tell_relearn(gaits);
        }
    }

    /// The report, once done.
    pub fn finish(self) -> Result<RecoveryRunReport> {
        let recovery = self
            .recovery
            .ok_or(crate::RequestError::NotFinished("the recovery"))?
            .finish()?;
        Ok(RecoveryRunReport {
            healthy_coverage_percent: if self.config.threshold_percent.is_some() {
                Vec::new()
            } else {
                self.healthy
            },
            recovery,
        })
    }
}

/// Recover `robot` broken as `failures` from `gaits` (the healthy robot's, as A5 starts).
/// Plans run their primitives through `parallel`, learning its batches through
/// `evaluate_batch`; `memo` serves plans and learning runs already done with the same inputs
/// (one memo per `config`); `progress` hears each phase as it starts. Drives a [`RecoveryRun`].
#[allow(clippy::too_many_arguments)]
pub fn recover_robot(
    robot: &Robot,
    gaits: &GaitFile,
    failures: &FailureSet,
    config: &RecoveryRunConfig,
    parallel: &Parallel<'_>,
    evaluate_batch: &mut BatchEvaluator<'_>,
    memo: &RecoveryMemo,
    progress: &mut dyn FnMut(RecoveryPhase),
) -> Result<RecoveryRunReport> {
    let run = RecoveryRun::new(robot, gaits, failures, config)?;
    drive(run, parallel, evaluate_batch, memo, progress)
}

/// Drive `run` to its end: what [`recover_robot`] does once it has built the run (an
/// experiment's units come as runs, [`crate::study::ExperimentRun::recovery`]).
pub fn drive(
    mut run: RecoveryRun,
    parallel: &Parallel<'_>,
    evaluate_batch: &mut BatchEvaluator<'_>,
    memo: &RecoveryMemo,
    progress: &mut dyn FnMut(RecoveryPhase),
) -> Result<RecoveryRunReport> {
    let config = run.config.clone();
    let gaits = run.gaits.clone();
    loop {
        match run.need() {
            RecoveryRunNeed::Plan {
                phase,
                robot: r,
                failures: f,
                gaits: g,
                config: c,
            } => {
                progress(phase);
                let key = plan_key(r, f, g, &c, &config.plan);
                let coverage = memo.get_or(&memo.plans, key, || {
                    let p = plan_cosmo(r, g, f, &c, parallel, Termination::default(), &mut |_| {})?;
                    Ok(p.report.coverage_percent)
                })?;
                run.tell_plan(coverage)?;
            }
            RecoveryRunNeed::Learn {
                robot: r,
                failures: f,
                config: lc,
                ..
            } => {
                progress(RecoveryPhase::Relearn);
                let key = learn_key(r, f, &lc, &gaits, &config);
                let learned = memo.get_or(&memo.learned, key, || {
                    learn(r, f, &lc, evaluate_batch, &mut |_| {})
                })?;
                run.tell_learned(learned);
            }
            RecoveryRunNeed::Done => return run.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::Primitive;
    use crate::plan::RrtParams;
    use crate::recovery::{RecoveryOutcome, RecoveryStep};

    /// A tiny budget whose threshold is out of reach, so every phase runs.
    fn tiny(max_expansions: usize) -> RecoveryRunConfig {
        RecoveryRunConfig {
            plan: CosmoPlanConfig {
                rrt: RrtParams {
                    max_iterations: 2,
                    max_expansions,
                    ..RrtParams::default()
                },
                primitive_seconds: 1.0,
                ..CosmoPlanConfig::default()
            },
            learn_iterations: 1,
            particles: 2,
            max_rounds: 1,
            threshold_percent: Some(100.0),
            ..RecoveryRunConfig::default()
        }
    }

    #[test]
    fn a_tiny_recovery_runs_every_phase_with_the_real_planner_and_learner() {
        let robot = crate::robot::builtin("snake").unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits("snake").unwrap().unwrap();
        let failures = FailureSet::parse("2:fix", &robot).unwrap();
        let config = tiny(2);
        let mut phases = Vec::new();
        let r = recover_robot(
            &robot,
            &gaits,
            &failures,
            &config,
            &crate::cosmo_plan::sequential,
            &mut |p, b| p.evaluate_all(b),
            &RecoveryMemo::default(),
            &mut |p| phases.push(p),
        )
        .unwrap();
        let rec = &r.recovery;
        assert_eq!(rec.outcome, RecoveryOutcome::NotRecovered);
        assert!(rec
            .steps
            .iter()
            .any(|s| matches!(s, RecoveryStep::Detach { .. })));
        assert_eq!(rec.robot.len(), 5, "the middle module was substituted");
        assert!(phases.contains(&RecoveryPhase::Relearn));
        assert!(rec.initial_coverage_percent > 0.0);
        // The final gaits fit the detached robot.
        let g = rec.gaits.gait(Primitive::Forward, rec.robot.len()).unwrap();
        assert_eq!(g.params().len(), 20);
    }

    #[test]
    fn a_driver_that_asks_only_for_new_work_gets_the_same_recovery_and_a_memo_that_keeps() {
        let robot = crate::robot::builtin("snake").unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits("snake").unwrap().unwrap();
        let failures = FailureSet::parse("2:free", &robot).unwrap();
        let config = tiny(1);
        let reference = recover_robot(
            &robot,
            &gaits,
            &failures,
            &config,
            &crate::cosmo_plan::sequential,
            &mut |p, b| p.evaluate_all(b),
            &RecoveryMemo::default(),
            &mut |_| {},
        )
        .unwrap();
        // The browser's way: answer from the memo, then do (and remember) the new work.
        let run_with = |memo: &RecoveryMemo| {
            let mut run = RecoveryRun::new(&robot, &gaits, &failures, &config).unwrap();
            let mut work = 0;
            loop {
                run.answer_from(memo).unwrap();
                match run.need() {
                    RecoveryRunNeed::Plan {
                        robot: r,
                        failures: f,
                        gaits: g,
                        config: c,
                        ..
                    } => {
                        let p = plan_cosmo(
                            r,
                            g,
                            f,
                            &c,
                            &crate::cosmo_plan::sequential,
                            Termination::default(),
                            &mut |_| {},
                        )
                        .unwrap();
                        work += 1;
                        run.tell_plan_to(p.report.coverage_percent, memo).unwrap();
                    }
                    RecoveryRunNeed::Learn {
                        robot: r,
                        failures: f,
                        config: lc,
                        ..
                    } => {
                        let g =
                            learn(r, f, &lc, &mut |p, b| p.evaluate_all(b), &mut |_| {}).unwrap();
                        work += 1;
                        run.tell_learned_to(g, memo);
                    }
                    RecoveryRunNeed::Done => return (run.finish().unwrap(), work),
                }
            }
        };
        let json = |r: &RecoveryRunReport| serde_json::to_string(r).unwrap();
        let memo = RecoveryMemo::default();
        let (first, work) = run_with(&memo);
        assert_eq!(json(&first), json(&reference));
        assert!(work >= 3, "{work} plans and learning runs");
        // Kept as text and read back (a reload), the memo answers everything.
        let again = RecoveryMemo::default();
        again.restore(&memo.to_json(), "memo").unwrap();
        assert_eq!(again.to_json(), memo.to_json());
        let (second, work) = run_with(&again);
        assert_eq!((json(&second), work), (json(&reference), 0));
        assert!(again
            .restore("{\"plans\": {\"k\": null}, \"learned\": {}}", "m")
            .is_err());
    }
}
