//! The recovery procedure (A5, method §8), as control flow over two capabilities the caller
//! provides: *plan* (coverage of a robot with its gaits and failures, method §6.3–6.4) and
//! *re-learn* (new gaits by warm-started PSO, method §5). Kept apart from the simulator so the
//! procedure is tested step by step with scripted coverages; `recovery::run` wires in the
//! real planner and learner.
//!
//! 1. Plan the broken robot. Coverage ≥ threshold: healthy enough, nothing done.
//! 2. Re-learn (warm start from the current gaits) and plan again, while coverage rises and
//!    stays under the threshold (at most `max_rounds` rounds); reaching it: recovered by
//!    re-learning.
//! 3. When coverage stops rising: detach the broken modules (substituting where one holds the
//!    robot together, else keeping it; [`super::reconfigure`]), map the gaits onto the new robot,
//!    plan, and re-learn and plan again under the same rise/threshold rule; reaching it:
//!    recovered by detaching.
//! 4. Otherwise not recovered. Every step's coverage is recorded.
//!
//! (About 560 lines of code and 170 of tests: the state machine's steps follow A5 in order and
//! share its private state; detaching is in `reconfigure`, the real planner and learner in `run`.)

use super::reconfigure::{detach, ModuleFate, Reconfiguration};
use crate::cpg::{GaitFile, PrimitiveGait, PARAMS_PER_MODULE};
pub use crate::error::ThresholdError;
use crate::failure::FailureSet;
use crate::robot::Robot;
use crate::Result;
use serde::Serialize;

/// How recovery ended (method §8, point 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecoveryOutcome {
    /// The broken robot's coverage already met the threshold.
    HealthyEnough,
    /// Re-learning the gaits brought coverage to the threshold.
    RecoveredByRelearning,
    /// Detaching the broken modules (and re-learning) did.
    RecoveredByDetaching,
    /// Nothing did.
    NotRecovered,
}

/// One step of a recovery.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "step", rename_all = "snake_case", deny_unknown_fields)]
pub enum RecoveryStep {
    /// A plan, and the coverage it reached (percent).
    Plan {
        /// Whether the robot had its broken modules detached by then.
        detached: bool,
        /// Re-learning rounds before it (in this phase).
        round: usize,
        /// Coverage, percent of the area's cells.
        coverage_percent: f64,
    },
    /// A re-learning of every primitive.
    Relearn {
        /// Whether on the detached robot.
        detached: bool,
        /// Which round (from 1, per phase).
        round: usize,
    },
    /// The broken modules were detached.
    Detach {
        /// Modules before.
        modules_before: usize,
        /// Modules after.
        modules_after: usize,
        /// What happened to each original module.
        fates: Vec<ModuleFate>,
    },
}

/// Which re-learning a `relearn` call is: round `round` (from 1) of the phase before or after
/// detaching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct Round {
    /// Whether on the detached robot.
    pub detached: bool,
    /// From 1, per phase.
    pub round: usize,
}

/// Tunables of the procedure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecoveryParams {
    /// The coverage to reach, percent (see [`threshold_from_healthy`]).
    pub threshold_percent: f64,
    /// Re-learning rounds per phase at most, however coverage rises. Default 3: each round is a
    /// full learning run, and the thesis's curves flatten after two or three.
    pub max_rounds: usize,
    /// Run the detaching phase even when the robot recovered without it, for the record (the
    /// outcome stays A5's). Experiments do, so every run has a coverage before and after
    /// detaching. Default false.
    pub always_detach: bool,
}

impl Default for RecoveryParams {
    fn default() -> Self {
        RecoveryParams {
            threshold_percent: 0.0,
            max_rounds: 3,
            always_detach: false,
        }
    }
}

/// A recovery: its outcome, its steps, and where it left the robot.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecoveryReport {
    /// How it ended.
    pub outcome: RecoveryOutcome,
    /// The threshold it worked to, percent.
    pub threshold_percent: f64,
    /// Every step, in order.
    pub steps: Vec<RecoveryStep>,
    /// Coverage of the broken robot with its original gaits (step 1), percent.
    pub initial_coverage_percent: f64,
    /// The best coverage before detaching, percent.
    pub best_before_detaching_percent: f64,
    /// The best coverage after detaching, if it came to that, percent.
    pub best_after_detaching_percent: Option<f64>,
    /// The robot at the end (the detached one, if it came to that).
    pub robot: Robot,
    /// Its failures at the end.
    pub failures: String,
    /// Its gaits at the end.
    pub gaits: GaitFile,
}

impl RecoveryReport {
    /// The coverage of every plan, in order (percent).
    pub fn plan_coverages(&self) -> Vec<f64> {
        self.steps
            .iter()
            .filter_map(|s| match s {
                RecoveryStep::Plan {
                    coverage_percent, ..
                } => Some(*coverage_percent),
                _ => None,
            })
            .collect()
    }
}

/// method §8: "a little under the lowest coverage its healthy version reaches over repeated
/// plans": the lowest of `healthy` minus `margin` percentage points. `None` without runs.
///
/// A margin of more than half the lowest healthy coverage is not "a little under" it: at a
/// budget too small for the healthy robot to cover much (3 % for the cross at a handful of plan
/// iterations), 2 points under leaves 1 %, which nearly any broken robot reaches, so it would be
/// called healthy enough. That is an error, not a result, as a threshold at or under 0 % is. The
/// shipped experiments at their budget are far from it (the cross's lowest 13.5 % against a 2
/// point margin; the dog's 6.5 %, the s-shape's 9.75 %).
pub fn threshold_from_healthy(healthy: &[f64], margin: f64) -> Option<Result<f64, ThresholdError>> {
    let low = healthy.iter().copied().reduce(f64::min)?;
    let t = low - margin;
    Some(if t > 0.0 && margin <= low / 2.0 {
        Ok(t)
    } else {
        Err(ThresholdError {
            lowest_percent: low,
            margin_percent: margin,
        })
    })
}

/// The gaits of a robot carried onto its reconfigured self: each remaining module keeps its
/// own CPG parameters, and a module that moved into a broken one's place takes the parameters
/// of the place (it now plays that module's part in the gait).
pub fn map_gaits(gaits: &GaitFile, r: &Reconfiguration) -> GaitFile {
    let n_new = r.robot.len();
    let mut source = vec![0usize; n_new];
    for (old, new) in r.new_id.iter().enumerate() {
        if let Some(new) = new {
            source[new.0] = match r.fates[old] {
                ModuleFate::Moved { replaces, .. } => replaces.0,
                _ => old,
            };
        }
    }
    let mut out = gaits.clone();
    out.robot = r.robot.name.clone();
    out.failures = r.failures.to_string();
    for g in out.primitives.values_mut() {
        let params: Vec<f64> = source
            .iter()
            .flat_map(|&s| {
                g.params[s * PARAMS_PER_MODULE..(s + 1) * PARAMS_PER_MODULE]
                    .iter()
                    .copied()
            })
            .collect();
        *g = PrimitiveGait::unlearned(params);
    }
    out.learning = None;
    out
}

/// Run A5 for `robot` broken as `failures`, starting from `gaits`. `plan` returns a coverage
/// (percent); `relearn` returns gaits learned warm-started from the ones it is given. Both get
/// the robot, its failures and the current gaits; `relearn` also hears which round of which
/// phase it is (so each round can draw its own seed). Drives a [`Recovery`].
pub fn recover(
    robot: &Robot,
    failures: &FailureSet,
    gaits: &GaitFile,
    params: &RecoveryParams,
    plan: &mut dyn FnMut(&Robot, &FailureSet, &GaitFile) -> Result<f64>,
    relearn: &mut dyn FnMut(&Robot, &FailureSet, &GaitFile, Round) -> Result<GaitFile>,
) -> Result<RecoveryReport> {
    let mut r = Recovery::new(robot, failures, gaits, params);
    loop {
        match r.need() {
            Need::Plan {
                robot,
                failures,
                gaits,
            } => {
                let c = plan(robot, failures, gaits)?;
                r.tell_plan(c)?;
            }
            Need::Relearn {
                robot,
                failures,
                gaits,
                round,
            } => {
                let g = relearn(robot, failures, gaits, round)?;
                r.tell_relearn(g);
            }
            Need::Done => return r.finish(),
        }
    }
}

/// What a [`Recovery`] needs next.
#[derive(Debug)]
pub enum Need<'a> {
    /// The coverage of this robot with these failures and gaits: answer with
    /// [`Recovery::tell_plan`].
    Plan {
        /// The robot (the detached one after step 3).
        robot: &'a Robot,
        /// Its failures.
        failures: &'a FailureSet,
        /// The gaits to plan with.
        gaits: &'a GaitFile,
    },
    /// Gaits re-learned warm-started from `gaits`: answer with [`Recovery::tell_relearn`].
    Relearn {
        /// The robot.
        robot: &'a Robot,
        /// Its failures.
        failures: &'a FailureSet,
        /// The gaits to start from.
        gaits: &'a GaitFile,
        /// Which round of which phase.
        round: Round,
    },
    /// Finished: [`Recovery::finish`] gives the report.
    Done,
}

/// Where a recovery is.
// One per recovery: the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Stage {
    /// Step 1: the broken robot's plan.
    Initial,
    /// A re-learning round (steps 2 and 3): waiting for the gaits (`learned` None) or for the
    /// plan with them.
    Round {
        detached: bool,
        round: usize,
        best: f64,
        best_gaits: GaitFile,
        learned: Option<GaitFile>,
    },
    /// Step 3: the detached robot's first plan with the carried-over gaits.
    Detached {
        mapped: GaitFile,
    },
    Done,
}

/// A5 as a state machine, for planners and learners that answer asynchronously (the browser's
/// worker pool); [`recover`] drives it synchronously.
#[derive(Debug, Clone)]
pub struct Recovery {
    params: RecoveryParams,
    robot: Robot,
    failures: FailureSet,
    gaits: GaitFile,
    stage: Stage,
    steps: Vec<RecoveryStep>,
    initial: f64,
    /// The phase before detaching, once over: best coverage, its gaits, its outcome if it
    /// reached one.
    before: Option<(f64, GaitFile, Option<RecoveryOutcome>)>,
    /// The detached robot and its failures, after step 3.
    detached: Option<(Robot, FailureSet)>,
    /// The phase after detaching, once over: best coverage, its gaits, whether it reached the
    /// threshold.
    after: Option<(f64, GaitFile, bool)>,
}

impl Recovery {
    /// A recovery of `robot` broken as `failures`, starting from `gaits`.
    pub fn new(
        robot: &Robot,
        failures: &FailureSet,
        gaits: &GaitFile,
        params: &RecoveryParams,
    ) -> Recovery {
        Recovery {
            params: params.clone(),
            robot: robot.clone(),
            failures: failures.clone(),
            gaits: gaits.clone(),
            stage: Stage::Initial,
            steps: Vec::new(),
            initial: 0.0,
            before: None,
            detached: None,
            after: None,
        }
    }

    /// The steps so far.
    pub fn steps(&self) -> &[RecoveryStep] {
        &self.steps
    }

    /// The robot and failures being worked on now (the detached robot after step 3).
    pub fn current(&self) -> (&Robot, &FailureSet) {
        match &self.detached {
            Some((r, f)) => (r, f),
            None => (&self.robot, &self.failures),
        }
    }

    /// What the recovery needs next.
    pub fn need(&self) -> Need<'_> {
        let (robot, failures) = self.current();
        match &self.stage {
            Stage::Initial => Need::Plan {
                robot,
                failures,
                gaits: &self.gaits,
            },
            Stage::Round {
                detached,
                round,
                best_gaits,
                learned,
                ..
            } => match learned {
                None => Need::Relearn {
                    robot,
                    failures,
                    gaits: best_gaits,
                    round: Round {
                        detached: *detached,
                        round: *round,
                    },
                },
                Some(g) => Need::Plan {
                    robot,
                    failures,
                    gaits: g,
                },
            },
            Stage::Detached { mapped } => Need::Plan {
                robot,
                failures,
                gaits: mapped,
            },
            Stage::Done => Need::Done,
        }
    }

    /// The gaits a [`Need::Relearn`] asked for. Ignored at any other time.
    pub fn tell_relearn(&mut self, gaits: GaitFile) {
        if let Stage::Round {
            detached,
            round,
            learned: learned @ None,
            ..
        } = &mut self.stage
        {
            self.steps.push(RecoveryStep::Relearn {
                detached: *detached,
                round: *round,
            });
            *learned = Some(gaits);
        }
    }

    /// The coverage a [`Need::Plan`] asked for (percent). Detaching happens here, and its error
    /// (a robot that cannot be reconfigured) comes back. Ignored when no plan was asked for.
    pub fn tell_plan(&mut self, coverage: f64) -> Result<()> {
        let t = self.params.threshold_percent;
        match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Initial => {
                self.initial = coverage;
                self.steps.push(RecoveryStep::Plan {
                    detached: false,
                    round: 0,
                    coverage_percent: coverage,
                });
                if coverage >= t {
                    let g = self.gaits.clone();
                    self.end_phase(false, coverage, g, Some(RecoveryOutcome::HealthyEnough))?;
                } else {
                    self.start_round(false, coverage, self.gaits.clone())?;
                }
            }
            Stage::Round {
                detached,
                round,
                best,
                best_gaits,
                learned: Some(learned),
            } => {
                self.steps.push(RecoveryStep::Plan {
                    detached,
                    round,
                    coverage_percent: coverage,
                });
                let reached = |ok: bool| match (detached, ok) {
                    (false, true) => Some(RecoveryOutcome::RecoveredByRelearning),
                    _ => None,
                };
                if coverage <= best {
                    // Coverage stopped rising: keep the better gaits.
                    self.end_phase(detached, best, best_gaits, reached(false))?;
                } else if coverage >= t {
                    if detached {
                        self.after = Some((coverage, learned, true));
                    } else {
                        self.end_phase(false, coverage, learned, reached(true))?;
                    }
                } else if round >= self.params.max_rounds {
                    self.end_phase(detached, coverage, learned, None)?;
                } else {
                    self.stage = Stage::Round {
                        detached,
                        round: round + 1,
                        best: coverage,
                        best_gaits: learned,
                        learned: None,
                    };
                }
            }
            Stage::Detached { mapped } => {
                self.steps.push(RecoveryStep::Plan {
                    detached: true,
                    round: 0,
                    coverage_percent: coverage,
                });
                if coverage >= t {
                    self.after = Some((coverage, mapped, true));
                } else {
                    self.start_round(true, coverage, mapped)?;
                }
            }
            other => self.stage = other,
        }
        Ok(())
    }

    fn start_round(&mut self, detached: bool, best: f64, gaits: GaitFile) -> Result<()> {
        if self.params.max_rounds == 0 {
            // No rounds: the phase ends where it started.
            return self.end_phase(detached, best, gaits, None);
        }
        self.stage = Stage::Round {
            detached,
            round: 1,
            best,
            best_gaits: gaits,
            learned: None,
        };
        Ok(())
    }

    /// A phase is over with `best` coverage and its gaits.
    fn end_phase(
        &mut self,
        detached: bool,
        best: f64,
        gaits: GaitFile,
        outcome: Option<RecoveryOutcome>,
    ) -> Result<()> {
        if detached {
            self.after = Some((best, gaits, false));
            self.stage = Stage::Done;
            return Ok(());
        }
        self.before = Some((best, gaits, outcome));
        if outcome.is_some() && !self.params.always_detach {
            self.stage = Stage::Done;
            return Ok(());
        }
        self.detach()
    }

    /// Step 3: detach, carry the best gaits over, and ask for the detached robot's plan.
    fn detach(&mut self) -> Result<()> {
        let r = detach(&self.robot, &self.failures)?;
        self.steps.push(RecoveryStep::Detach {
            modules_before: self.robot.len(),
            modules_after: r.robot.len(),
            fates: r.fates.clone(),
        });
        let gaits = self.before.as_ref().map_or(&self.gaits, |b| &b.1);
        let mapped = map_gaits(gaits, &r);
        self.detached = Some((r.robot, r.failures));
        self.stage = Stage::Detached { mapped };
        Ok(())
    }

    /// The report, once [`Need::Done`]; before that, an error.
    pub fn finish(self) -> Result<RecoveryReport> {
        let Recovery {
            params,
            robot,
            failures,
            stage,
            steps,
            initial,
            before,
            detached,
            after,
            ..
        } = self;
        let (Stage::Done, Some((before, before_gaits, before_outcome))) = (stage, before) else {
            return Err(crate::RequestError::NotFinished("the recovery").into());
        };
        let mut report = RecoveryReport {
            outcome: RecoveryOutcome::NotRecovered,
            threshold_percent: params.threshold_percent,
            steps,
            initial_coverage_percent: initial,
            best_before_detaching_percent: before,
            best_after_detaching_percent: after.as_ref().map(|a| a.0),
            robot,
            failures: failures.to_string(),
            gaits: before_gaits,
        };
        if let Some(o) = before_outcome {
            // Recovered without detaching; a detached branch ran for the record only.
            report.outcome = o;
        } else if let (Some((_, after_gaits, reached)), Some((r, f))) = (after, detached) {
            report.outcome = if reached {
                RecoveryOutcome::RecoveredByDetaching
            } else {
                RecoveryOutcome::NotRecovered
            };
            report.robot = r;
            report.failures = f.to_string();
            report.gaits = after_gaits;
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::Gait;
    use crate::robot::builtin;
    use std::collections::BTreeMap;

    fn gaits(robot: &Robot) -> GaitFile {
        let mut primitives = BTreeMap::new();
        for &p in crate::cpg::Primitive::for_robot(robot) {
            primitives.insert(
                p,
                PrimitiveGait::unlearned(Gait::travelling_wave(robot, p).params().to_vec()),
            );
        }
        GaitFile {
            robot: robot.name.clone(),
            failures: String::new(),
            learning: None,
            primitives,
        }
    }

    /// Coverages handed out in order, and the robots and gaits the procedure planned with.
    fn scripted(
        coverages: &[f64],
        threshold: f64,
        fail: &str,
    ) -> (RecoveryReport, Vec<(usize, String)>) {
        let params = RecoveryParams {
            threshold_percent: threshold,
            max_rounds: 3,
            always_detach: false,
        };
        scripted_with(coverages, &params, fail)
    }

    fn scripted_with(
        coverages: &[f64],
        params: &RecoveryParams,
        fail: &str,
    ) -> (RecoveryReport, Vec<(usize, String)>) {
        let robot = builtin("cross").unwrap().unwrap();
        let failures = FailureSet::parse(fail, &robot).unwrap();
        let mut queue = coverages.iter().copied();
        let mut planned = Vec::new();
        let report = recover(
            &robot,
            &failures,
            &gaits(&robot),
            params,
            &mut |r, f, g| {
                assert_eq!(
                    g.primitives[&crate::cpg::Primitive::Forward].params.len(),
                    4 * r.len()
                );
                planned.push((r.len(), f.to_string()));
                Ok(queue.next().expect("more plans than scripted"))
            },
            &mut |_, _, g, _| Ok(g.clone()),
        )
        .unwrap();
        (report, planned)
    }

    #[test]
    fn each_outcome_follows_a5() {
        let (r, _) = scripted(&[40.0], 30.0, "1:fix");
        assert_eq!(r.outcome, RecoveryOutcome::HealthyEnough);
        assert_eq!(r.steps.len(), 1);

        let (r, _) = scripted(&[10.0, 20.0, 35.0], 30.0, "1:fix");
        assert_eq!(r.outcome, RecoveryOutcome::RecoveredByRelearning);
        assert_eq!(r.plan_coverages(), [10.0, 20.0, 35.0]);
        assert!(matches!(
            r.steps[1],
            RecoveryStep::Relearn {
                round: 1,
                detached: false
            }
        ));

        // Re-learning stalls (20 → 18): detach (the centre is substituted, the tip detached),
        // plan, re-learn up to the threshold.
        let (r, planned) = scripted(&[10.0, 20.0, 18.0, 22.0, 31.0], 30.0, "0:fix,2:free");
        assert_eq!(r.outcome, RecoveryOutcome::RecoveredByDetaching);
        assert_eq!(r.best_before_detaching_percent, 20.0);
        assert_eq!(r.best_after_detaching_percent, Some(31.0));
        assert_eq!(
            planned[3],
            (7, String::new()),
            "the detached robot, nothing broken left"
        );
        assert_eq!(r.robot.len(), 7);
        let detach = r
            .steps
            .iter()
            .find(|s| matches!(s, RecoveryStep::Detach { .. }))
            .unwrap();
        let RecoveryStep::Detach { modules_after, .. } = detach else {
            unreachable!()
        };
        assert_eq!(*modules_after, 7);

        // Nothing helps; re-learning rounds stop at max_rounds while coverage keeps rising.
        let (r, _) = scripted(&[5.0, 6.0, 5.0, 7.0, 8.0, 9.0, 10.0], 30.0, "0:fix");
        assert_eq!(r.outcome, RecoveryOutcome::NotRecovered);
        assert_eq!(r.plan_coverages(), [5.0, 6.0, 5.0, 7.0, 8.0, 9.0, 10.0]);
        assert_eq!(r.best_after_detaching_percent, Some(10.0));
    }

    #[test]
    fn always_detach_records_the_detached_branch_and_keeps_the_outcome() {
        let params = RecoveryParams {
            threshold_percent: 30.0,
            max_rounds: 1,
            always_detach: true,
        };
        let (r, planned) = scripted_with(&[40.0, 25.0, 24.0], &params, "8:free");
        assert_eq!(r.outcome, RecoveryOutcome::HealthyEnough);
        assert_eq!(r.best_before_detaching_percent, 40.0);
        assert_eq!(r.best_after_detaching_percent, Some(25.0));
        assert_eq!(r.robot.len(), 9, "the outcome's robot: nothing detached");
        assert_eq!(planned[1].0, 8);
        let (r, _) = scripted_with(&[10.0, 35.0, 20.0, 33.0], &params, "8:free");
        assert_eq!(r.outcome, RecoveryOutcome::RecoveredByRelearning);
        assert_eq!(r.best_after_detaching_percent, Some(33.0));
    }

    #[test]
    fn gaits_follow_modules_onto_the_detached_robot() {
        let robot = builtin("cross").unwrap().unwrap();
        let failures = FailureSet::parse("0:fix,8:free", &robot).unwrap();
        let mut g = gaits(&robot);
        // Mark each module's amplitude with its id.
        for pg in g.primitives.values_mut() {
            for m in 0..robot.len() {
                pg.params[m * PARAMS_PER_MODULE] = m as f64 / 100.0;
            }
        }
        let r = detach(&robot, &failures).unwrap();
        let mapped = map_gaits(&g, &r);
        let f = &mapped.primitives[&crate::cpg::Primitive::Forward].params;
        assert_eq!(f.len(), 4 * 7);
        for (old, new) in r.new_id.iter().enumerate() {
            let Some(new) = new else { continue };
            let expect = match r.fates[old] {
                ModuleFate::Moved { replaces, .. } => replaces.0,
                _ => old,
            };
            assert_eq!(f[new.0 * PARAMS_PER_MODULE], expect as f64 / 100.0);
        }
        assert!(Gait::new(f.clone(), r.robot.len()).is_ok());
    }

    #[test]
    fn the_threshold_sits_under_the_healthy_minimum() {
        assert_eq!(
            threshold_from_healthy(&[40.0, 35.5, 38.0], 2.0),
            Some(Ok(33.5))
        );
        assert_eq!(threshold_from_healthy(&[], 2.0), None);
        // A healthy robot that covers no more than the margin gives no threshold.
        let e = threshold_from_healthy(&[1.0, 5.0], 2.0)
            .unwrap()
            .unwrap_err();
        assert_eq!((e.lowest_percent, e.margin_percent), (1.0, 2.0));
        assert!(e.to_string().contains("1.00 %"), "{e}");
        assert!(threshold_from_healthy(&[2.0], 2.0).unwrap().is_err());
        // A margin of more than half the lowest is not "a little under" it: 3 % − 2 points
        // would call a robot that covers 1 % healthy enough.
        let e = threshold_from_healthy(&[3.0, 6.0], 2.0)
            .unwrap()
            .unwrap_err();
        assert!(e.to_string().contains("3.00 %"), "{e}");
        assert_eq!(threshold_from_healthy(&[4.0], 2.0), Some(Ok(2.0)));
        assert_eq!(threshold_from_healthy(&[6.5, 9.5], 2.0), Some(Ok(4.5)));
    }
}
