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
mod report;
mod study;
mod world;

pub use detect::{Detection, Detector, DetectorParams, ServoReading, Servos};
pub use detection::{
    detect_on_walk, run_walk, summarise, DetectionStudy, DetectionSummary, DetectionWalk,
    StudyWalk, WalkOutcome,
};
pub use report::{GaitSource, Leg, NotReached, RouteDetection, RoutePlan, RouteReport, Why};
pub use study::{summarise_routes, ModeSummary, RouteCase, RouteCaseResult, RouteMode, RouteStudy};
pub use world::{Noise, Perturbed, World, WorldError, NOISE_HOLD_S};

use crate::cosmo_plan::{path_to_goal, CosmoPlanConfig, CosmoProblem, Parallel};
use crate::cpg::{Gait, GaitFile, SineCpg};
use crate::failure::{Failure, FailureKind, FailureSet};
use crate::limits::{REPLANS, ROUTE_DISTANCE, ROUTE_PRIMITIVES};
use crate::plan::{self, RrtParams, Status, Termination};
use crate::robot::{ModuleId, Robot};
use crate::sim::{SimParams, Simulation};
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
    fn get(&self, failures: &FailureSet) -> Option<&GaitFile> {
        self.entries
            .iter()
            .find(|(f, _)| f == failures)
            .map(|(_, g)| g)
    }
}

/// The state of a walk between its plans.
struct Walk<'a> {
    robot: &'a Robot,
    config: &'a RouteConfig,
    sim: Simulation,
    noise: Noise,
    servos: Servos,
    detector: Option<Detector>,
    trace_steps: u64,
    report: RouteReport,
    /// The failures the planner has been told of.
    model: FailureSet,
}

/// How a leg ended.
enum LegEnd {
    Done,
    AtGoal,
    Alarm,
    Diverged(String),
}

impl Walk<'_> {
    fn distance(&self) -> f64 {
        let p = self.sim.position();
        let g = self.config.goal;
        libm::hypot(p[0] - g[0], p[1] - g[1])
    }

    fn trace(&mut self) {
        self.report.walked.push(self.sim.position());
    }

    /// Walk `gait` for T_prim (less at the goal or an alarm).
    fn leg(&mut self, gait: &Gait) -> LegEnd {
        self.sim.restart_clock();
        let mut cpg = SineCpg::new(gait.clone());
        let steps = libm::round(self.config.primitive_seconds / self.config.params.dt_s) as u64;
        for _ in 0..steps {
            let mut c = Perturbed {
                inner: &mut cpg,
                noise: &mut self.noise,
            };
            if let Err(d) = self.sim.step(&mut c) {
                return LegEnd::Diverged(d.to_string());
            }
            if self.sim.steps().is_multiple_of(self.trace_steps) {
                self.trace();
            }
            if let Some(detector) = &mut self.detector {
                let readings = self.servos.read(&self.sim);
                let alarms = detector.observe(self.sim.time_s(), readings);
                if !alarms.is_empty() {
                    for a in alarms {
                        self.alarm(a);
                    }
                    return LegEnd::Alarm;
                }
            }
            if self.distance() <= self.config.radius {
                return LegEnd::AtGoal;
            }
        }
        LegEnd::Done
    }

    fn alarm(&mut self, a: Detection) {
        let broke = self
            .config
            .failures
            .iter()
            .find(|f| f.module.0 == a.module)
            .map(|f| f.kind);
        let correct = broke == Some(a.kind) && a.time_s >= self.config.fail_at_s;
        self.report.detections.push(RouteDetection {
            detection: a,
            correct,
            delay_s: correct.then_some(a.time_s - self.config.fail_at_s),
        });
        let mut told: Vec<Failure> = self.model.iter().copied().collect();
        told.push(Failure {
            module: ModuleId(a.module),
            kind: a.kind,
        });
        // A module named twice (it cannot be: an alarm is raised once per module) keeps its
        // first kind; `FailureSet::new` refuses duplicates.
        if let Ok(set) = FailureSet::new(told, self.robot) {
            self.model = set;
        }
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
    config.validate()?;
    let mut relearned = GaitLibrary::default();
    let world_params = config.world.params(&config.params);
    let mut sim = Simulation::new(robot, &FailureSet::healthy(), &world_params)?;
    sim.schedule_failures(&config.failures, config.fail_at_s)?;
    let noise = config
        .world
        .noise(robot.len(), config.params.dt_s, config.rrt.seed);
    let servos = Servos::new(&sim);
    let detector = config.detector.clone().map(|p| Detector::new(&sim, p));
    let mut walk = Walk {
        robot,
        config,
        trace_steps: (libm::round(config.trace_s / config.params.dt_s) as u64).max(1),
        noise,
        servos,
        detector,
        report: RouteReport {
            robot: robot.name.clone(),
            goal: config.goal,
            radius: config.radius,
            world: config.world,
            failures: config.failures.to_string(),
            fail_at_s: config.fail_at_s,
            seed: config.rrt.seed,
            reached: false,
            not_reached: None,
            time_s: 0.0,
            end: sim.position(),
            distance: 0.0,
            plans: Vec::new(),
            legs: Vec::new(),
            walked: Vec::new(),
            detections: Vec::new(),
        },
        sim,
        model: FailureSet::healthy(),
    };
    walk.trace();
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let mut why = Why::Start;
    let outcome: Option<NotReached> = 'route: loop {
        if walk.distance() <= config.radius {
            break None;
        }
        if walk.report.plans.len() > config.max_replans {
            break Some(NotReached::Replans {
                max: config.max_replans,
            });
        }
        let here = walk.sim.position();
        if crate::plan::CoverageGrid::centred(here)
            .cell_of(config.goal)
            .is_none()
        {
            break Some(NotReached::OutOfArea);
        }
        // Plan from where the robot stands, in the model (with what it has been told), with
        // gaits for the robot it thinks it is.
        let (plan_gaits, source) = if walk.model.is_empty() {
            (gaits.clone(), GaitSource::Healthy)
        } else if let Some(g) = library.get(&walk.model) {
            (g.clone(), GaitSource::Library)
        } else if let Some(g) = relearned.get(&walk.model) {
            (g.clone(), GaitSource::Relearned)
        } else if let Some(learn) = relearn.as_mut() {
            let g = learn(robot, &walk.model, gaits)?;
            relearned.entries.push((walk.model.clone(), g.clone()));
            (g, GaitSource::Relearned)
        } else {
            (gaits.clone(), GaitSource::Healthy)
        };
        let plan_gaits = &plan_gaits;
        let k = walk.report.plans.len() as u64;
        let plan_config = config.plan_config(k);
        let snapshot = walk.sim.snapshot();
        let (problem, root) = CosmoProblem::from_state(
            robot,
            plan_gaits,
            &walk.model,
            &plan_config,
            &snapshot,
            Some((config.goal, config.radius)),
            parallel,
        )?;
        let tree = plan::plan(
            &problem,
            root,
            &plan_config.rrt,
            Termination {
                stop_at_goal: true,
                cancel,
            },
            &mut |_| {},
        );
        if tree.status == Status::Cancelled {
            break Some(NotReached::Cancelled);
        }
        let path = match tree.status {
            Status::Reached { vertex } => path_to_goal(&tree, tree.vertices[vertex].point)?,
            _ => path_to_goal(&tree, config.goal)?,
        };
        let planned: Vec<[f64; 2]> = path
            .vertices
            .iter()
            .map(|&v| tree.vertices[v].point)
            .collect();
        let plan_index = walk.report.plans.len();
        walk.report.plans.push(RoutePlan {
            why,
            time_s: walk.sim.time_s(),
            from: here,
            model_failures: walk.model.to_string(),
            gaits: source,
            iterations: tree.stats.iterations,
            vertices: tree.vertices.len(),
            reached_goal: matches!(tree.status, Status::Reached { .. }),
            path: planned.clone(),
            primitives: path.primitives.clone(),
        });
        let here_distance = walk.distance();
        if path.primitives.is_empty() || path.distance >= here_distance {
            break Some(NotReached::NoProgress {
                distance: here_distance,
            });
        }
        // Walk it, primitive by primitive.
        why = Why::PathEnded;
        for (i, &primitive) in path.primitives.iter().enumerate() {
            if cancelled() {
                break 'route Some(NotReached::Cancelled);
            }
            if walk.report.legs.len() >= config.max_primitives {
                break 'route Some(NotReached::Primitives {
                    max: config.max_primitives,
                });
            }
            let gait = plan_gaits.gait(primitive, robot.len())?;
            let start_s = walk.sim.time_s();
            let end = walk.leg(&gait);
            let at = walk.sim.position();
            let target = planned[i + 1];
            let deviation = libm::hypot(at[0] - target[0], at[1] - target[1]);
            walk.trace();
            walk.report.legs.push(Leg {
                primitive,
                plan: plan_index,
                start_s,
                end_s: walk.sim.time_s(),
                end: at,
                planned: target,
                deviation,
            });
            match end {
                LegEnd::AtGoal => break 'route None,
                LegEnd::Diverged(what) => break 'route Some(NotReached::Diverged { what }),
                LegEnd::Alarm => {
                    why = Why::Detection;
                    continue 'route;
                }
                LegEnd::Done if deviation > config.tolerance => {
                    why = Why::Drift;
                    continue 'route;
                }
                LegEnd::Done => {}
            }
        }
    };
    let mut report = walk.report;
    report.end = walk.sim.position();
    report.distance = libm::hypot(
        report.end[0] - config.goal[0],
        report.end[1] - config.goal[1],
    );
    report.time_s = walk.sim.time_s();
    report.reached = outcome.is_none();
    report.not_reached = outcome;
    Ok(report)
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
    use crate::cpg::Primitive;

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
