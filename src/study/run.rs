//! Running an experiment: its runs as independent units (the healthy runs first, then every
//! case's runs), shards of them, the state machine [`ExperimentRun`] that a driver (this
//! module's [`run_experiment`], the browser's workers) feeds plans and learning to, and the
//! memo that lets equal plans and re-learnings be done once.

use super::*;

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
    pub phase: RecoveryPhase,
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
/// [`RecoveryMemo`] shared by the runs); the results do not depend on the order the units run in.
/// `resume` skips the units an interrupted run finished and hears every unit as it finishes,
/// and every plan and re-learning within a unit ([`Checkpoint`]'s memo); a resumed run's
/// results are those of one uninterrupted run.
#[allow(clippy::too_many_arguments)]
pub fn run_experiment(
    exp: &Experiment,
    robot: &Robot,
    gaits: &GaitFile,
    shard: Shard,
    parallel: &Parallel<'_>,
    evaluate: &SharedEvaluator<'_>,
    units: &UnitMap<'_>,
    memo: &RecoveryMemo,
    resume: Resume<'_>,
    progress: &(dyn Fn(ExperimentProgress) + Sync),
) -> Result<ExperimentResults> {
    // The state machine the browser drives, driven here with the units in parallel: its
    // configs are read shared by the jobs, their results told to it in unit order.
    let mut state = ExperimentRun::new(exp, robot, gaits, &exp.name)?;
    let mine: Vec<usize> = (0..state.cases.len() * exp.runs)
        .filter(|&u| shard.owns(u))
        .collect();
    let total = exp.runs + mine.len();
    // The checkpoint: what an interrupted run finished is not run again, and every unit that
    // finishes is added to it and handed to the store (as is the memo after every step).
    let checkpoint = match resume.from {
        Some(c) => {
            c.check_for(&state, shard, "checkpoint")?;
            memo.restore(&c.memo, "checkpoint: memo")?;
            c
        }
        None => Checkpoint::new(&state, shard),
    };
    let restored =
        checkpoint.healthy.iter().filter(|h| h.is_some()).count() + checkpoint.runs.len();
    let checkpoint = std::sync::Mutex::new(checkpoint);
    let keep = |add: &dyn Fn(&mut Checkpoint)| {
        let Some(store) = resume.store else {
            return;
        };
        let mut c = checkpoint.lock().unwrap_or_else(|e| e.into_inner());
        add(&mut c);
        c.memo = memo.to_json();
        store(&c);
    };
    let stored = |f: &dyn Fn(&Checkpoint) -> Option<UnitResult>| {
        f(&checkpoint.lock().unwrap_or_else(|e| e.into_inner()))
    };
    let done = AtomicUsize::new(restored);
    let report = |unit: usize, phase: RecoveryPhase| {
        progress(ExperimentProgress {
            done: done.load(Ordering::Relaxed),
            total,
            unit,
            phase,
        })
    };
    let healthy = {
        let state = &state;
        let healthy_job = |run: usize| -> Result<UnitResult> {
            let seed = exp.seed.wrapping_add(run as u64);
            let before = stored(&|c| {
                c.healthy[run].map(|coverage_percent| {
                    UnitResult::Healthy(HealthyRun {
                        run,
                        seed,
                        coverage_percent,
                        digest: String::new(),
                    })
                })
            });
            if let Some(r) = before {
                return Ok(r);
            }
            let config = state.healthy_plan(run)?;
            report(run, RecoveryPhase::HealthyPlan);
            let p = plan_cosmo(
                robot,
                gaits,
                &FailureSet::healthy(),
                &config,
                parallel,
                Termination::default(),
                &mut |_| {},
            )?;
            done.fetch_add(1, Ordering::Relaxed);
            let coverage_percent = p.report.coverage_percent;
            keep(&|c| c.healthy[run] = Some(coverage_percent));
            Ok(UnitResult::Healthy(HealthyRun {
                run,
                seed,
                coverage_percent,
                digest: String::new(),
            }))
        };
        units(exp.runs, &healthy_job)
    };
    for r in healthy {
        if let UnitResult::Healthy(h) = r? {
            state.tell_healthy(h.run, h.coverage_percent)?;
        }
    }
    if let Some(Err(e)) = state.threshold() {
        return Err(e.into());
    }
    let recoveries = {
        let state = &state;
        let recovery_job = |i: usize| -> Result<UnitResult> {
            let u = mine[i];
            let (c, run) = (u / exp.runs, u % exp.runs);
            let unit = exp.runs + u;
            let before = stored(&|k| {
                k.runs.get(&unit).map(|r| UnitResult::Recovery {
                    case: c,
                    run: r.clone(),
                })
            });
            if let Some(r) = before {
                return Ok(r);
            }
            let rec = state.recovery(unit)?;
            let mut eval = |p: &FitnessProblem, batch: &[Vec<f64>]| evaluate(p, batch);
            // Every step that finishes is kept too (in the checkpoint's memo), so a unit killed
            // part way resumes from its last finished plan or re-learning: a recovery at the
            // thesis's budget runs for hours.
            let mut steps = 0;
            let r = crate::recovery::run::drive(rec, parallel, &mut eval, memo, &mut |phase| {
                if steps > 0 {
                    keep(&|_| {});
                }
                steps += 1;
                report(exp.runs + i, phase)
            })?
            .recovery;
            done.fetch_add(1, Ordering::Relaxed);
            let result = run_result(&r, run, exp.seed.wrapping_add(run as u64));
            keep(&|k| {
                k.runs.insert(unit, result.clone());
            });
            Ok(UnitResult::Recovery {
                case: c,
                run: result,
            })
        };
        units(mine.len(), &recovery_job)
    };
    for r in recoveries {
        if let UnitResult::Recovery { case, run } = r? {
            state.restore_recovery(exp.runs + case * exp.runs + run.run, run)?;
        }
    }
    let mut r = state.results();
    r.shard = (shard.count > 1).then_some(shard);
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
        None => crate::learn::recorded_physics(gaits, "the experiment's gait file"),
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
pub(super) fn threshold_of(
    exp: &Experiment,
    healthy: &[HealthyRun],
) -> Result<f64, ThresholdError> {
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
) -> RecoveryRunConfig {
    let b = &exp.budget;
    RecoveryRunConfig {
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
/// [`RecoveryRun`]) and gathers their results into the [`ExperimentResults`] that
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

    /// A key for the experiment as it runs (its file with the overrides applied, the robot and
    /// its healthy gaits' fingerprint): stored results belong to the run with the same key (16
    /// hex digits of FNV-1a), so a checkpoint never resumes with other gaits.
    pub fn key(&self) -> String {
        let text =
            serde_json::to_string(&(&self.exp, self.robot.to_text(), self.gaits.fingerprint()))
                .expect("an experiment and a robot's text serialise (plain data, string keys)");
        let mut h = crate::fnv::Fnv::new();
        h.write(text.as_bytes());
        h.hex()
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
    pub fn healthy_plan(&self, run: usize) -> Result<CosmoPlanConfig> {
        self.healthy_run(run)?;
        Ok(plan_config(
            &self.exp,
            &self.params,
            self.exp.seed.wrapping_add(run as u64),
        ))
    }

    /// Healthy run `run`'s coverage, a percentage.
    pub fn tell_healthy(&mut self, run: usize, coverage_percent: f64) -> Result<()> {
        self.healthy_run(run)?;
        limits::PERCENT.check("coverage_percent", coverage_percent)?;
        self.healthy[run] = Some(HealthyRun {
            run,
            seed: self.exp.seed.wrapping_add(run as u64),
            coverage_percent,
            digest: String::new(),
        });
        Ok(())
    }

    fn healthy_run(&self, run: usize) -> Result<(), crate::RequestError> {
        if run < self.healthy.len() {
            Ok(())
        } else {
            Err(crate::RequestError::NoSuch {
                what: "healthy run",
                index: run,
                expected: "one of the experiment's runs",
            })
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
    pub fn recovery(&self, u: usize) -> Result<RecoveryRun> {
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
        RecoveryRun::new(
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
            gaits: Some(self.gaits.fingerprint()),
        };
        seal(&mut r);
        r
    }
}
