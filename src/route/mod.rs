//! Routes (method §11): plan to a goal with the CoSMO RRT (A4 with a goal bias, stopping once a
//! vertex is within the goal's radius), then walk the planned primitives in one continuous
//! simulation of a world that need not be the planner's model ([`World`]: other friction, other
//! servo gains, noisy setpoints), where a module may break on the way without the planner being
//! told. After each primitive the walk compares where the robot is with the planned vertex and,
//! past a tolerance, plans again from where it stands (the walking simulation's snapshot, as the
//! model sees it). A [`Detector`] watches what the servos report and, once it names a failure,
//! the planner is told: it plans again with the broken robot as its model, and with gaits for
//! it where a library has them.
//!
//! Everything is deterministic given the seed: the plans' samples (plan k draws from seed + k),
//! the world's noise (its own stream of the same seed) and the physics.

mod detect;
mod detection;
mod driver;
mod report;
mod study;
mod world;

pub use detect::{Detection, Detector, DetectorParams, ServoReading, Servos};
pub use detection::{
    detect_on_walk, run_walk, summarise, DetectionStudy, DetectionSummary, DetectionWalk,
    StudyWalk, WalkOutcome,
};
pub use driver::{Next, PlanOutcome, PlanRequest, RouteDriver, Walked};
pub use report::{GaitSource, Leg, NotReached, RouteDetection, RoutePlan, RouteReport, Why};
pub use study::{summarise_routes, ModeSummary, RouteCase, RouteCaseResult, RouteMode, RouteStudy};
pub use world::{Noise, Perturbed, World, WorldError, NOISE_HOLD_S};

use crate::cosmo_plan::{CosmoPlanConfig, CosmoProblem, Parallel};
use crate::cpg::GaitFile;
use crate::failure::{Failure, FailureKind, FailureSet};
use crate::limits::{REPLANS, ROUTE_DISTANCE, ROUTE_PRIMITIVES};
use crate::plan::{self, RrtParams, Termination};
use crate::robot::{ModuleId, Robot};
use crate::sim::SimParams;
use crate::Result;
use std::sync::atomic::{AtomicBool, Ordering};

/// How to plan and walk a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteConfig {
    /// The goal point (units).
    pub goal: [f64; 2],
    /// The goal's radius (units): the route is there once the robot is this close. Default 3.
    pub radius: f64,
    /// Each plan's RRT: default 300 iterations, 10 chained expansions, goal bias 0.2 (the
    /// thesis's planner samples uniformly; a route samples the goal one time in five). Its seed
    /// is the route's: plan k draws from seed + k, the world's noise from another stream.
    pub rrt: RrtParams,
    /// T_prim, seconds. Default 15.
    pub primitive_seconds: f64,
    /// The model's physics (the planner's). Default: the simulator's.
    pub params: SimParams,
    /// How the walking world differs from the model.
    pub world: World,
    /// Modules that break in the walking world, and when (s from the start).
    pub failures: FailureSet,
    /// When they break, seconds of the walk.
    pub fail_at_s: f64,
    /// How far (units) the robot may end a primitive from its planned vertex before the route
    /// plans again. Default 3.
    pub tolerance: f64,
    /// Re-plans before the route gives up. Default 10.
    pub max_replans: usize,
    /// Primitives walked before the route gives up. Default 40.
    pub max_primitives: usize,
    /// The failure detector, or `None` for a robot that never notices.
    pub detector: Option<DetectorParams>,
    /// Seconds between the points of the walked path in the report. Default 0.5.
    pub trace_s: f64,
}

impl Default for RouteConfig {
    fn default() -> Self {
        RouteConfig {
            goal: [30.0, 0.0],
            radius: 3.0,
            rrt: RrtParams {
                goal_bias: 0.2,
                ..RrtParams::default()
            },
            primitive_seconds: 15.0,
            params: SimParams::default(),
            world: World::default(),
            failures: FailureSet::healthy(),
            fail_at_s: 0.0,
            tolerance: 3.0,
            max_replans: 10,
            max_primitives: 40,
            detector: Some(DetectorParams::default()),
            trace_s: 0.5,
        }
    }
}

impl RouteConfig {
    /// Check every number against [`crate::limits`].
    pub fn validate(&self) -> Result<()> {
        crate::cosmo_plan::check_goal(self.goal)?;
        ROUTE_DISTANCE.check("radius", self.radius)?;
        ROUTE_DISTANCE.check("tolerance", self.tolerance)?;
        REPLANS.check_count("max_replans", self.max_replans)?;
        ROUTE_PRIMITIVES.check_count("max_primitives", self.max_primitives)?;
        crate::limits::GOAL_BIAS.check("goal_bias", self.rrt.goal_bias)?;
        crate::limits::SIMULATE_SECONDS.check("fail_at", self.fail_at_s)?;
        crate::limits::FRAME_SECONDS.check("trace_s", self.trace_s)?;
        self.world.validate()?;
        self.plan_config(0).validate()
    }

    fn plan_config(&self, k: u64) -> CosmoPlanConfig {
        CosmoPlanConfig {
            rrt: RrtParams {
                seed: self.rrt.seed.wrapping_add(k),
                ..self.rrt.clone()
            },
            primitive_seconds: self.primitive_seconds,
            params: self.params.clone(),
            goal: Some(self.goal),
        }
    }
}

/// Gaits for a broken robot, learned offline per failure (method §11.4). A route whose
/// detector names a failure with gaits here walks on with them.
#[derive(Debug, Clone, Default)]
pub struct GaitLibrary {
    /// Each failure set and its gaits.
    pub entries: Vec<(FailureSet, GaitFile)>,
}

impl GaitLibrary {
    /// The fingerprint of a route's gaits: the healthy gaits' and each entry's
    /// ([`GaitFile::fingerprint`]), in order, hashed together as 16 hex digits.
    pub fn fingerprint_with(&self, healthy: &GaitFile) -> String {
        let mut h = crate::fnv::Fnv::new();
        h.write(healthy.fingerprint().as_bytes());
        for (_, g) in &self.entries {
            h.write(g.fingerprint().as_bytes());
        }
        format!("{:016x}", h.value())
    }

    fn get(&self, failures: &FailureSet) -> Option<&GaitFile> {
        self.entries
            .iter()
            .find(|(f, _)| f == failures)
            .map(|(_, g)| g)
    }
}

/// Re-learns gaits on the move (method §11.4): given the robot, the failures its detector named
/// and its healthy gaits, gaits for its broken self (warm-started from the healthy ones).
pub type Relearner<'a> = dyn FnMut(&Robot, &FailureSet, &GaitFile) -> Result<GaitFile> + 'a;

/// Plan and walk a route for `robot` with its healthy `gaits` (and a `library` of gaits for
/// broken selves, and `relearn` for a named failure the library lacks: without it the robot
/// walks on with its healthy gaits), the primitives of each expansion run through `parallel`;
/// `cancel` stops it between steps of a plan and between legs.
pub fn route(
    robot: &Robot,
    gaits: &GaitFile,
    library: &GaitLibrary,
    config: &RouteConfig,
    parallel: &Parallel<'_>,
    cancel: Option<&AtomicBool>,
    mut relearn: Option<&mut Relearner<'_>>,
) -> Result<RouteReport> {
    let mut driver = RouteDriver::new(robot, gaits, library, config)?.relearning(relearn.is_some());
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    loop {
        match driver.ask()? {
            Next::Done => break,
            Next::Relearn(model) => {
                let learn = relearn.as_mut().ok_or(crate::RequestError::OutOfOrder {
                    call: "route",
                    why: "the route asked to re-learn without a re-learner",
                })?;
                let g = learn(robot, &model, gaits)?;
                driver.relearned(model, g);
            }
            Next::Plan => {
                let Some(r) = driver.plan_request() else {
                    return Err(crate::RequestError::OutOfOrder {
                        call: "route",
                        why: "the route asked for a plan it does not describe",
                    }
                    .into());
                };
                let (problem, root) = CosmoProblem::from_state(
                    robot,
                    &r.gaits,
                    &r.model,
                    &r.config,
                    &r.snapshot,
                    Some(r.goal),
                    parallel,
                )?;
                let tree = plan::plan(
                    &problem,
                    root,
                    &r.config.rrt,
                    Termination {
                        stop_at_goal: true,
                        cancel,
                    },
                    &mut |_| {},
                );
                let outcome = PlanOutcome::of(&tree, config.goal)?;
                driver.planned(outcome)?;
            }
            // Between primitives (a call walks one to its end).
            Next::Walk if cancelled() => driver.cancel(),
            Next::Walk => {
                driver.walk(u64::MAX)?;
            }
        }
    }
    Ok(driver.into_report())
}

/// Every single-module failure of `robot` of `kind` (modules whose hinge can move).
pub fn single_failures(robot: &Robot, kind: FailureKind) -> Result<Vec<FailureSet>> {
    let mut out = Vec::new();
    for m in 0..robot.len() {
        out.push(FailureSet::new(
            vec![Failure {
                module: ModuleId(m),
                kind,
            }],
            robot,
        )?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::{Gait, Primitive};

    fn cross() -> (Robot, GaitFile) {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits("cross").unwrap().unwrap();
        (robot, gaits)
    }

    fn walk(failures: &str, robot: &Robot) -> DetectionWalk {
        DetectionWalk {
            params: SimParams::default(),
            world: World::parse("friction=0.8,servo-gain=0.9,noise=0.02").unwrap(),
            failures: FailureSet::parse(failures, robot).unwrap(),
            fail_at_s: 1.0,
            seconds: 3.0,
            seed: 1,
            detector: DetectorParams::default(),
        }
    }

    #[test]
    fn the_detector_names_a_stuck_and_a_limp_hinge_and_not_a_healthy_one() {
        let (robot, gaits) = cross();
        let gait = gaits.gait(Primitive::Forward, robot.len()).unwrap();
        for (failure, kind) in [("0:fix", FailureKind::Fix), ("0:free", FailureKind::Free)] {
            let alarms = detect_on_walk(&robot, &gait, &walk(failure, &robot)).unwrap();
            assert_eq!(alarms.len(), 1, "{failure}: {alarms:?}");
            let a = alarms[0];
            assert_eq!((a.module, a.kind), (0, kind), "{failure}");
            // After the failure, within two seconds of it.
            assert!(a.time_s > 1.0 && a.time_s < 3.0, "{failure}: {a:?}");
        }
        assert_eq!(
            detect_on_walk(&robot, &gait, &walk("", &robot)).unwrap(),
            vec![]
        );
    }

    #[test]
    fn the_detector_sees_the_servos_not_the_failure_flag() {
        // A stuck hinge whose setpoint stays where it stuck looks healthy to its servo: no
        // alarm. (A gait of amplitude 0: every target 0, the hinge stuck at 0 from the start.)
        let (robot, _) = cross();
        let still = Gait::new([0.0, 0.5, 0.0, 0.0].repeat(robot.len()), robot.len()).unwrap();
        let alarms = detect_on_walk(
            &robot,
            &still,
            &DetectionWalk {
                world: World::default(),
                ..walk("0:fix", &robot)
            },
        )
        .unwrap();
        assert_eq!(alarms, vec![]);
    }
}
