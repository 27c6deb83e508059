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

use crate::cosmo_plan::{plan_cosmo, CosmoPlanConfig, Parallel};
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::learn::{Fitness, FitnessProblem};
use crate::limits::{self, Limit};
use crate::plan::{RrtParams, Termination};
use crate::recovery::run::{RecoveryPhase, RecoveryRun, RecoveryRunConfig};
use crate::recovery::RecoveryMemo;
use crate::recovery::{
    threshold_from_healthy, RecoveryOutcome, RecoveryReport, RecoveryStep, ThresholdError,
};
use crate::robot::Robot;
use crate::sim::SimParams;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

mod checkpoint;
mod file;
mod results;
mod run;

pub use checkpoint::*;
pub use file::*;
pub use results::*;
pub use run::*;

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
        use crate::recovery::run::RecoveryRunNeed;
        let text = include_str!("../../robots/experiments/tiny.experiment");
        let mut exp = parse_experiment(text, "tiny.experiment").unwrap();
        // No threshold: it comes from the healthy runs (which cover little at this budget: a
        // margin under their lowest coverage).
        exp.threshold_percent = None;
        exp.margin_percent = 0.1;
        let robot = crate::assets::shipped_robot(&exp.robot).unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits(&exp.robot).unwrap().unwrap();
        // One driver of run_experiment for every run below; `computed` counts its plans.
        let drive = |resume: Resume<'_>, computed: &AtomicUsize, memo: &RecoveryMemo| {
            run_experiment(
                &exp,
                &robot,
                &gaits,
                Shard::ALL,
                &crate::cosmo_plan::sequential,
                &|p, b| p.evaluate_all(b),
                &units_in_order,
                memo,
                resume,
                &|p| {
                    if matches!(p.phase, RecoveryPhase::HealthyPlan | RecoveryPhase::Plan) {
                        computed.fetch_add(1, Ordering::Relaxed);
                    }
                },
            )
            .unwrap()
        };
        let whole = drive(
            Resume::none(),
            &AtomicUsize::new(0),
            &RecoveryMemo::default(),
        );
        let plan = |r: &Robot, f: &FailureSet, g: &GaitFile, c: &CosmoPlanConfig| {
            plan_cosmo(
                r,
                g,
                f,
                c,
                &crate::cosmo_plan::sequential,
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
            let c = plan(
                &robot,
                &FailureSet::healthy(),
                &gaits,
                &run.healthy_plan(h).unwrap(),
            );
            run.tell_healthy(h, c).unwrap();
        }
        assert_eq!(run.threshold(), Some(Ok(whole.threshold_percent)));
        // Units in another order, and one of them "stored" and restored in a fresh run.
        let mut stored = None;
        for u in [5, 2, 4, 3] {
            let mut rec = run.recovery(u).unwrap();
            loop {
                match rec.need() {
                    RecoveryRunNeed::Plan {
                        robot: r,
                        failures: f,
                        gaits: g,
                        config: c,
                        ..
                    } => {
                        let c = plan(r, f, g, &c);
                        rec.tell_plan(c).unwrap();
                    }
                    RecoveryRunNeed::Learn {
                        robot: r,
                        failures: f,
                        config: lc,
                        ..
                    } => {
                        let g = crate::learn::learn(
                            r,
                            f,
                            &lc,
                            &mut |p, b| p.evaluate_all(b),
                            &mut |_| {},
                        )
                        .unwrap();
                        rec.tell_learned(g);
                    }
                    RecoveryRunNeed::Done => break,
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
        // Stored results are found again by the run's key, which is the experiment's own.
        assert_eq!(resumed.key(), run.key());
        let mut more = exp.clone();
        more.runs += 1;
        let other = ExperimentRun::new(&more, &robot, &gaits, "tiny.experiment").unwrap();
        assert_ne!(other.key(), run.key(), "another experiment, another key");
        let mut others = gaits.clone();
        others.primitives.values_mut().next().unwrap().params[0] += 0.01;
        let other = ExperimentRun::new(&exp, &robot, &others, "tiny.experiment").unwrap();
        assert_ne!(other.key(), run.key(), "other gaits, another key");
        assert_eq!(whole.gaits, Some(gaits.fingerprint()));
        assert_ne!(other.results().gaits, whole.gaits);

        // The healthy runs of one set of results fill another run's checkpoint (the shards of
        // a split share them), only where their plans are the same.
        let mut c = Checkpoint::new(&run, Shard::ALL);
        assert_eq!(c.take_healthy(&run, &whole), Ok(2));
        let healthy: Vec<f64> = whole.healthy.iter().map(|h| h.coverage_percent).collect();
        assert_eq!(
            c.healthy,
            healthy.iter().map(|&h| Some(h)).collect::<Vec<_>>()
        );
        assert_eq!(
            c.take_healthy(&run, &whole),
            Ok(0),
            "already there, and equal"
        );
        let mut relearn = exp.clone();
        relearn.budget.rounds += 1;
        relearn.cases.pop();
        let relearn = ExperimentRun::new(&relearn, &robot, &gaits, "tiny.experiment").unwrap();
        let mut c = Checkpoint::new(&relearn, Shard { index: 1, count: 2 });
        assert_eq!(
            c.take_healthy(&relearn, &whole),
            Ok(2),
            "cases and rounds do not plan"
        );
        let refused = |from: ExperimentResults, target: &ExperimentRun| {
            Checkpoint::new(target, Shard::ALL)
                .take_healthy(target, &from)
                .unwrap_err()
        };
        assert!(refused(whole.clone(), &other).contains("other healthy gaits"));
        assert!(refused(
            whole.clone(),
            &ExperimentRun::new(&more, &robot, &gaits, "t").unwrap()
        )
        .contains("needs 3"));
        let mut deeper = exp.clone();
        deeper.budget.max_expansions += 1;
        let deeper = ExperimentRun::new(&deeper, &robot, &gaits, "t").unwrap();
        assert!(refused(whole.clone(), &deeper).contains("healthy plans are not"));
        let old = ExperimentResults {
            gaits: None,
            ..whole.clone()
        };
        assert!(refused(old, &run).contains("does not record"));
        let mut c = Checkpoint::new(&run, Shard::ALL);
        c.healthy[1] = Some(healthy[1] + 1.0);
        assert!(c
            .take_healthy(&run, &whole)
            .unwrap_err()
            .contains("healthy run 1"));
        let back: RunResult = serde_json::from_str(&stored.unwrap()).unwrap();
        assert!(
            resumed.restore_recovery(5, back.clone()).is_err(),
            "another unit's result"
        );
        resumed.restore_recovery(4, back).unwrap();
        assert!(resumed.is_done(4) && !resumed.is_done(5));

        // run_experiment killed after four units and resumed from its checkpoint (read back
        // from its JSON) computes only the rest and ends with the same results.
        let kept = std::sync::Mutex::new(Vec::new());
        let store = |c: &Checkpoint| kept.lock().unwrap().push(c.to_json());
        let all = AtomicUsize::new(0);
        let kept_run = drive(
            Resume {
                from: None,
                store: Some(&store),
            },
            &all,
            &RecoveryMemo::default(),
        );
        assert_eq!(kept_run, whole);
        let history: Vec<Checkpoint> = kept
            .lock()
            .unwrap()
            .iter()
            .map(|t| Checkpoint::from_json(t, "cp.json").unwrap())
            .collect();
        let finished = |c: &Checkpoint| c.healthy.iter().flatten().count() + c.runs.len();
        // One checkpoint per finished unit, and within a recovery one per finished step.
        let after_four = history.iter().find(|c| finished(c) == 4).unwrap();
        let mid_fifth = history.iter().rev().find(|c| finished(c) == 4).unwrap();
        assert!(history.len() > 6, "{}", history.len());
        assert_ne!(
            after_four.memo, mid_fifth.memo,
            "the fifth unit's steps kept"
        );
        let rest = AtomicUsize::new(0);
        let (memo_four, memo_mid) = (RecoveryMemo::default(), RecoveryMemo::default());
        let resumed = drive(
            Resume {
                from: Some(after_four.clone()),
                store: Some(&store),
            },
            &rest,
            &memo_four,
        );
        assert_eq!(resumed, whole);
        assert!(rest.load(Ordering::Relaxed) < all.load(Ordering::Relaxed));
        // Killed part way through the fifth unit: its finished steps are not done again.
        let resumed = drive(
            Resume {
                from: Some(mid_fifth.clone()),
                store: None,
            },
            &AtomicUsize::new(0),
            &memo_mid,
        );
        assert_eq!(resumed, whole);
        assert!(
            memo_mid.misses() < memo_four.misses(),
            "{} {}",
            memo_mid.misses(),
            memo_four.misses()
        );
        // Another experiment's checkpoint, or another shard's, is refused.
        let mut wrong = after_four.clone();
        wrong.key = "0000000000000000".into();
        let e = wrong.check_for(&run, Shard::ALL, "cp.json").unwrap_err();
        assert!(e.to_string().contains("cp.json: key:"), "{e}");
        let e = after_four
            .check_for(&run, Shard { index: 0, count: 2 }, "cp.json")
            .unwrap_err();
        assert!(e.to_string().contains("shard"), "{e}");
    }

    #[test]
    fn five_numbers_span_the_data() {
        assert_eq!(five_numbers(&[]), None);
        assert_eq!(five_numbers(&[3.0]), Some([3.0; 5]));
        assert_eq!(
            five_numbers(&[20.5, 23.5, 20.25]),
            Some([20.25, 20.375, 20.5, 22.0, 23.5])
        );
        assert_eq!(
            five_numbers(&[4.0, 1.0, 3.0, 2.0, 5.0]),
            Some([1.0, 2.0, 3.0, 4.0, 5.0])
        );
    }
}
