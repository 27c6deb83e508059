//! The fitness of a gait (A3): signed progress along the primitive in a trial, scored as worst
//! when the simulation diverges, when a hinge separates past the bar, or when the guard finds the
//! candidate's progress unconverged (the reference physics disagrees).

use super::trial::{evaluate, SimulateRequest};
use crate::cpg::{Gait, Primitive};
use crate::failure::FailureSet;
use crate::robot::Robot;
use crate::sim::{SimParams, ACCURACY_BAR_M};
use crate::Result;

/// The fitness of a diverged simulation, in units: far below anything a gait can do (the
/// fastest shipped gaits cover about 20 units in 15 s), so a diverging gait never wins.
pub const DIVERGED_FITNESS: f64 = -1000.0;

/// One gait's score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fitness {
    /// Signed displacement along the primitive (units), or [`DIVERGED_FITNESS`].
    pub value: f64,
    /// Whether the simulation diverged.
    pub diverged: bool,
    /// Whether it ran to the end but a hinge separated past the problem's accuracy bar, so the
    /// run is not trusted and scored [`DIVERGED_FITNESS`].
    pub inaccurate: bool,
    /// Whether the learning's convergence guard re-simulated it at the reference physics and
    /// found another progress, so it is scored [`DIVERGED_FITNESS`] (set by [`super::Learning`] only).
    pub unconverged: bool,
}

impl Fitness {
    fn worst(diverged: bool) -> Fitness {
        Fitness {
            value: DIVERGED_FITNESS,
            diverged,
            inaccurate: !diverged,
            unconverged: false,
        }
    }

    /// A run that stands on its own (neither diverged, inaccurate nor unconverged).
    pub(super) fn stands(&self) -> bool {
        !(self.diverged || self.inaccurate || self.unconverged)
    }
}

/// The guard's tolerance, absolute part, in units: a fitness stands if the reference physics
/// gives it within max(0.5 units, 15 %).
pub const GUARD_TOLERANCE_UNITS: f64 = 0.5;
/// The guard's tolerance, relative part (of the reference's progress).
pub const GUARD_TOLERANCE_RELATIVE: f64 = 0.15;

/// Whether a progress measured at the learning physics (`value`) is the progress the reference
/// physics gives (`reference`) within max([`GUARD_TOLERANCE_UNITS`],
/// [`GUARD_TOLERANCE_RELATIVE`] × |reference|).
pub fn converged(value: f64, reference: f64) -> bool {
    (value - reference).abs()
        <= (GUARD_TOLERANCE_RELATIVE * reference.abs()).max(GUARD_TOLERANCE_UNITS)
}

/// The convergence guard of learning (docs/physics.md): an optimiser finds whatever solver
/// error is left at the learning physics, so before a candidate becomes a primitive's new best
/// it is re-simulated at each of `params` in turn (the reference, then the reference at half its
/// step), and scored as the worst, counted `unconverged`, as soon as one of them gives a
/// progress that differs from the learning physics' by more than the tolerance of
/// [`converged`]. A candidate that fails one check is not asked at the next.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guard {
    /// The physics a new best is checked at, in order. Default [`SimParams::reference`] and
    /// [`SimParams::reference_half_step`]: one check alone let through a gait whose progress
    /// flips with small changes of the step (docs/physics.md).
    pub params: Vec<SimParams>,
    /// Candidates checked per round, best first. Default 2: a batch's leader is usually
    /// checked in the first round, and two checks keep two cores busy; a fixed number (not
    /// the thread count) keeps the result independent of the machine.
    pub per_round: usize,
}

impl Default for Guard {
    fn default() -> Self {
        Guard {
            params: vec![SimParams::reference(), SimParams::reference_half_step()],
            per_round: 2,
        }
    }
}

/// The fitness problem of one primitive (A3): robot, failures, physics, duration, and the
/// accuracy bar a run must keep to count.
///
/// Why a bar: rapier's iterative joint solver lets a hinge give a little; a gait that presses
/// the hinges hard (an arm levering the body at the torque limit) opens them further, and an
/// optimiser that maximises distance finds exactly such gaits, whose distance the model does not
/// support. A run past the bar scores the worst value, like a torn (diverged) hinge, and is
/// counted as inaccurate.
#[derive(Debug, Clone)]
pub struct FitnessProblem {
    request: SimulateRequest,
    max_hinge_separation_m: f64,
}

/// A [`FitnessProblem`] as plain data, to send to another worker (a Web Worker, a process):
/// the robot as its file text, everything else as is. [`FitnessProblem::from_spec`] rebuilds
/// the same problem, whose evaluations are the same bits.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProblemSpec {
    /// The robot, in the robot format.
    pub robot: String,
    /// Its failures, "3:fix,5:free".
    pub failures: String,
    /// Physics.
    pub params: SimParams,
    /// The primitive.
    pub primitive: Primitive,
    /// T_sim, seconds.
    pub seconds: f64,
    /// The accuracy bar, metres.
    pub max_hinge_separation_m: f64,
}

impl FitnessProblem {
    /// The problem as plain data.
    pub fn spec(&self) -> ProblemSpec {
        let r = &self.request;
        ProblemSpec {
            robot: r.robot.to_text(),
            failures: r.failures.to_string(),
            params: r.params.clone(),
            primitive: r.primitive,
            seconds: r.seconds,
            max_hinge_separation_m: self.max_hinge_separation_m,
        }
    }

    /// Rebuild a problem from its spec; a bad robot text or failure is an error.
    pub fn from_spec(spec: &ProblemSpec) -> Result<FitnessProblem> {
        let robot = crate::robot::parse_robot(&spec.robot, "problem")?;
        let failures = FailureSet::parse(&spec.failures, &robot)?;
        Ok(FitnessProblem::new(
            &robot,
            &failures,
            &spec.params,
            spec.primitive,
            spec.seconds,
        )
        .with_max_hinge_separation(spec.max_hinge_separation_m))
    }

    /// The problem of learning `primitive` for `robot` with `failures` present from the start,
    /// over `seconds` (T_sim, 15 s in A3).
    pub fn new(
        robot: &Robot,
        failures: &FailureSet,
        params: &SimParams,
        primitive: Primitive,
        seconds: f64,
    ) -> FitnessProblem {
        let mut request = SimulateRequest::new(robot.clone());
        request.failures = failures.clone();
        request.params = params.clone();
        request.primitive = primitive;
        request.seconds = seconds;
        FitnessProblem {
            request,
            max_hinge_separation_m: ACCURACY_BAR_M,
        }
    }

    /// The same problem with another accuracy bar (metres; default [`ACCURACY_BAR_M`]).
    pub fn with_max_hinge_separation(mut self, metres: f64) -> FitnessProblem {
        self.max_hinge_separation_m = metres;
        self
    }

    /// The accuracy bar (metres).
    pub fn max_hinge_separation_m(&self) -> f64 {
        self.max_hinge_separation_m
    }

    /// Score one gait vector (E3.2): reset, run, signed displacement (A3). An invalid vector, a
    /// diverged run or one past the accuracy bar scores [`DIVERGED_FITNESS`].
    pub fn evaluate(&self, params: &[f64]) -> Fitness {
        let Ok(gait) = Gait::new(params.to_vec(), self.request.robot.len()) else {
            return Fitness::worst(true);
        };
        let mut req = self.request.clone();
        req.gait = Some(gait);
        match evaluate(&req) {
            Ok(e) if e.diverged || !e.progress.is_finite() => Fitness::worst(true),
            Ok(e) if e.accuracy.max_hinge_separation_m > self.max_hinge_separation_m => {
                Fitness::worst(false)
            }
            Ok(e) => Fitness {
                value: e.progress,
                diverged: false,
                inaccurate: false,
                unconverged: false,
            },
            Err(_) => Fitness::worst(true),
        }
    }

    /// Score a batch one after the other (the reference evaluator; the CLI runs batches in
    /// parallel with the same results).
    pub fn evaluate_all(&self, batch: &[Vec<f64>]) -> Vec<Fitness> {
        batch.iter().map(|x| self.evaluate(x)).collect()
    }
}
