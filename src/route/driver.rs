//! A route as a state machine (method §11): [`RouteDriver`] holds the walking world and the
//! report, and says what it needs next ([`Next`]): a plan from where the robot stands (the
//! caller grows the tree, natively with [`crate::cosmo_plan::CosmoProblem::from_state`] or in
//! a browser's worker pool with [`crate::cosmo_plan::RemotePlan::from_state`], and hands back
//! the [`PlanOutcome`]), gaits re-learned for a named failure, steps of the walk (as many at a
//! time as the caller likes: a page walks a frame's worth and draws), or nothing (done).
//! [`super::route`] drives it to the end in one call; the same inputs and seed give the same
//! route whichever way it is driven, bit for bit. A module may also be broken "now" while the
//! route walks ([`RouteDriver::break_now`]), as a user clicking a module does: the same as a
//! route asked to break it at that time.

use super::{
    Detection, Detector, GaitLibrary, GaitSource, Leg, Noise, NotReached, Perturbed, RouteConfig,
    RouteDetection, RoutePlan, RouteReport, Servos, Why,
};
use crate::cosmo_plan::{path_to_goal, CosmoPlanConfig, PlanPath};
use crate::cpg::{GaitFile, Primitive, SineCpg};
use crate::failure::{Failure, FailureSet};
use crate::plan::{Status, Tree};
use crate::robot::{ModuleId, Robot};
use crate::sim::{Simulation, Snapshot};
use crate::{RequestError, Result};

/// What a [`RouteDriver`] needs next.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// A plan: grow the tree [`RouteDriver::plan_request`] describes, then
    /// [`RouteDriver::planned`].
    Plan,
    /// Gaits for the robot with these failures, re-learned (warm-started from the healthy
    /// gaits): [`RouteDriver::relearned`]. Asked only of a driver made
    /// [`RouteDriver::relearning`].
    Relearn(FailureSet),
    /// Steps of the walk: [`RouteDriver::walk`].
    Walk,
    /// The route has ended: [`RouteDriver::report`].
    Done,
}

/// A plan the route needs: from `snapshot` (the walking world's state, to be adopted by the
/// model), of the robot with `model`'s failures, with `gaits`, stopping in the goal region.
#[derive(Clone)]
pub struct PlanRequest {
    /// The gaits to plan with, and where they came from.
    pub gaits: GaitFile,
    /// Where they came from.
    pub source: GaitSource,
    /// The failures the planner has been told of.
    pub model: FailureSet,
    /// The plan's configuration (plan k of the route draws from seed + k).
    pub config: CosmoPlanConfig,
    /// Where the robot stands, as the walking world has it.
    pub snapshot: Snapshot,
    /// The goal and its radius (units).
    pub goal: ([f64; 2], f64),
    /// Why the route plans.
    pub why: Why,
}

/// What a plan found, as the route needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// The plan was cancelled (the route ends "cancelled").
    pub cancelled: bool,
    /// Whether a vertex reached the goal region.
    pub reached_goal: bool,
    /// The path to that vertex, else to the vertex nearest the goal.
    pub path: PlanPath,
    /// The path's points, root first.
    pub points: Vec<[f64; 2]>,
    /// Iterations run.
    pub iterations: usize,
    /// Vertices grown.
    pub vertices: usize,
}

impl PlanOutcome {
    /// The outcome of a finished tree (native or remote) for a route to `goal`.
    pub fn of<S>(tree: &Tree<S, Primitive, 2>, goal: [f64; 2]) -> Result<PlanOutcome> {
        let (reached_goal, target) = match tree.status {
            Status::Reached { vertex } => (true, tree.vertices[vertex].point),
            _ => (false, goal),
        };
        let path = path_to_goal(tree, target)?;
        let points = path
            .vertices
            .iter()
            .map(|&v| tree.vertices[v].point)
            .collect();
        Ok(PlanOutcome {
            cancelled: tree.status == Status::Cancelled,
            reached_goal,
            path,
            points,
            iterations: tree.stats.iterations,
            vertices: tree.vertices.len(),
        })
    }
}

/// What one call of [`RouteDriver::walk`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Walked {
    /// Simulation steps taken.
    pub steps: u64,
    /// Alarms the detector raised in them.
    pub alarms: Vec<Detection>,
    /// Whether a primitive ended (the driver then says what comes next).
    pub leg_ended: bool,
}

/// Where the route is between calls.
#[derive(Debug, Clone, PartialEq)]
enum Phase {
    /// Next: choose gaits and ask for a plan.
    Plan(Why),
    /// A plan was asked for.
    Planning,
    /// Walking the latest plan's path.
    Walking,
    /// Ended; `None`: at the goal.
    Done(Option<NotReached>),
}

/// The path being walked.
struct Path {
    plan: usize,
    gaits: GaitFile,
    points: Vec<[f64; 2]>,
    primitives: Vec<Primitive>,
    /// The leg under way or next.
    next: usize,
}

/// The leg under way.
struct LegState {
    cpg: SineCpg,
    steps_left: u64,
    start_s: f64,
}

/// How a leg ended.
enum LegEnd {
    Done,
    AtGoal,
    Alarm,
    Diverged(String),
}

/// A route, driven step by step (see the module's documentation).
pub struct RouteDriver {
    robot: Robot,
    gaits: GaitFile,
    library: GaitLibrary,
    relearned: GaitLibrary,
    relearn: bool,
    config: RouteConfig,
    sim: Simulation,
    noise: Noise,
    servos: Servos,
    detector: Option<Detector>,
    trace_steps: u64,
    report: RouteReport,
    /// The failures the planner has been told of.
    model: FailureSet,
    phase: Phase,
    request: Option<PlanRequest>,
    path: Option<Path>,
    leg: Option<LegState>,
}

impl RouteDriver {
    /// A route of `robot` with its healthy `gaits` and a `library` of gaits for broken selves
    /// under `config` (checked), at its start.
    pub fn new(
        robot: &Robot,
        gaits: &GaitFile,
        library: &GaitLibrary,
        config: &RouteConfig,
    ) -> Result<RouteDriver> {
        config.validate()?;
        let world_params = config.world.params(&config.params);
        let mut sim = Simulation::new(robot, &FailureSet::healthy(), &world_params)?;
        sim.schedule_failures(&config.failures, config.fail_at_s)?;
        let noise = config
            .world
            .noise(robot.len(), config.params.dt_s, config.rrt.seed);
        let servos = Servos::new(&sim);
        let detector = config.detector.clone().map(|p| Detector::new(&sim, p));
        let report = RouteReport {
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
            walked: vec![sim.position()],
            detections: Vec::new(),
        };
        let mut d = RouteDriver {
            robot: robot.clone(),
            gaits: gaits.clone(),
            library: library.clone(),
            relearned: GaitLibrary::default(),
            relearn: false,
            trace_steps: (libm::round(config.trace_s / config.params.dt_s) as u64).max(1),
            config: config.clone(),
            sim,
            noise,
            servos,
            detector,
            report,
            model: FailureSet::healthy(),
            phase: Phase::Plan(Why::Start),
            request: None,
            path: None,
            leg: None,
        };
        d.finish_report();
        Ok(d)
    }

    /// Ask for gaits re-learned for a named failure the library lacks ([`Next::Relearn`]);
    /// without it the robot walks on with its healthy gaits.
    pub fn relearning(mut self, yes: bool) -> RouteDriver {
        self.relearn = yes;
        self
    }

    /// What the route needs next.
    pub fn ask(&mut self) -> Result<Next> {
        let why = match &self.phase {
            Phase::Done(_) => return Ok(Next::Done),
            Phase::Walking => return Ok(Next::Walk),
            Phase::Planning => return Ok(Next::Plan),
            Phase::Plan(why) => *why,
        };
        if let Some(end) = self.ended_before_plan() {
            self.end(end);
            return Ok(Next::Done);
        }
        // Plan from where the robot stands, in the model (with what it has been told), with
        // gaits for the robot it thinks it is.
        let (gaits, source) = if self.model.is_empty() {
            (self.gaits.clone(), GaitSource::Healthy)
        } else if let Some(g) = self.library.get(&self.model) {
            (g.clone(), GaitSource::Library)
        } else if let Some(g) = self.relearned.get(&self.model) {
            (g.clone(), GaitSource::Relearned)
        } else if self.relearn {
            return Ok(Next::Relearn(self.model.clone()));
        } else {
            (self.gaits.clone(), GaitSource::Healthy)
        };
        self.request = Some(PlanRequest {
            gaits,
            source,
            model: self.model.clone(),
            config: self.config.plan_config(self.report.plans.len() as u64),
            snapshot: self.sim.snapshot(),
            goal: (self.config.goal, self.config.radius),
            why,
        });
        self.phase = Phase::Planning;
        Ok(Next::Plan)
    }

    /// Why the route ends at the top of its loop, if it does: at the goal (`Some(None)`), out
    /// of re-plans, or the goal outside the area a plan from here covers.
    fn ended_before_plan(&self) -> Option<Option<NotReached>> {
        if self.distance() <= self.config.radius {
            return Some(None);
        }
        if self.report.plans.len() > self.config.max_replans {
            return Some(Some(NotReached::Replans {
                max: self.config.max_replans,
            }));
        }
        let here = self.sim.position();
        if crate::plan::CoverageGrid::centred(here)
            .cell_of(self.config.goal)
            .is_none()
        {
            return Some(Some(NotReached::OutOfArea));
        }
        None
    }

    /// The plan asked for ([`Next::Plan`]).
    pub fn plan_request(&self) -> Option<&PlanRequest> {
        self.request
            .as_ref()
            .filter(|_| self.phase == Phase::Planning)
    }

    /// Gaits re-learned for the failures of [`Next::Relearn`].
    pub fn relearned(&mut self, failures: FailureSet, gaits: GaitFile) {
        self.relearned.entries.push((failures, gaits));
    }

    /// The plan asked for, done.
    pub fn planned(&mut self, plan: PlanOutcome) -> Result<()> {
        let Some(request) = self
            .request
            .take()
            .filter(|_| self.phase == Phase::Planning)
        else {
            return Err(RequestError::OutOfOrder {
                call: "planned",
                why: "the route has asked for no plan",
            }
            .into());
        };
        if plan.cancelled {
            self.end(Some(NotReached::Cancelled));
            return Ok(());
        }
        let here = self.sim.position();
        let index = self.report.plans.len();
        self.report.plans.push(RoutePlan {
            why: request.why,
            time_s: self.sim.time_s(),
            from: here,
            model_failures: request.model.to_string(),
            gaits: request.source,
            iterations: plan.iterations,
            vertices: plan.vertices,
            reached_goal: plan.reached_goal,
            path: plan.points.clone(),
            primitives: plan.path.primitives.clone(),
        });
        let here_distance = self.distance();
        if plan.path.primitives.is_empty() || plan.path.distance >= here_distance {
            self.end(Some(NotReached::NoProgress {
                distance: here_distance,
            }));
            return Ok(());
        }
        self.path = Some(Path {
            plan: index,
            gaits: request.gaits,
            points: plan.points,
            primitives: plan.path.primitives,
            next: 0,
        });
        self.phase = Phase::Walking;
        Ok(())
    }

    /// Walk up to `max_steps` steps of the path (fewer when a primitive ends: one primitive
    /// at most per call); nothing unless the route is walking.
    pub fn walk(&mut self, max_steps: u64) -> Result<Walked> {
        let mut out = Walked::default();
        if self.phase != Phase::Walking {
            return Ok(out);
        }
        let Some(path) = &self.path else {
            return Ok(out);
        };
        if self.leg.is_none() {
            if self.report.legs.len() >= self.config.max_primitives {
                self.end(Some(NotReached::Primitives {
                    max: self.config.max_primitives,
                }));
                return Ok(out);
            }
            let gait = path
                .gaits
                .gait(path.primitives[path.next], self.robot.len())?;
            self.sim.restart_clock();
            self.leg = Some(LegState {
                cpg: SineCpg::new(gait),
                steps_left: libm::round(self.config.primitive_seconds / self.config.params.dt_s)
                    as u64,
                start_s: self.sim.time_s(),
            });
        }
        let Some(leg) = &mut self.leg else {
            return Ok(out);
        };
        let mut end = None;
        while out.steps < max_steps && leg.steps_left > 0 {
            let mut c = Perturbed {
                inner: &mut leg.cpg,
                noise: &mut self.noise,
            };
            let stepped = self.sim.step(&mut c);
            out.steps += 1;
            leg.steps_left -= 1;
            if let Err(d) = stepped {
                end = Some(LegEnd::Diverged(d.to_string()));
                break;
            }
            if self.sim.steps().is_multiple_of(self.trace_steps) {
                self.report.walked.push(self.sim.position());
            }
            if let Some(detector) = &mut self.detector {
                let readings = self.servos.read(&self.sim);
                let alarms = detector.observe(self.sim.time_s(), readings);
                if !alarms.is_empty() {
                    out.alarms = alarms;
                    end = Some(LegEnd::Alarm);
                    break;
                }
            }
            let p = self.sim.position();
            let g = self.config.goal;
            if libm::hypot(p[0] - g[0], p[1] - g[1]) <= self.config.radius {
                end = Some(LegEnd::AtGoal);
                break;
            }
        }
        let end = match end {
            Some(e) => e,
            None if leg.steps_left == 0 => LegEnd::Done,
            None => return Ok(out),
        };
        for a in out.alarms.clone() {
            self.alarm(a);
        }
        out.leg_ended = true;
        self.end_leg(end);
        Ok(out)
    }

    /// A primitive has ended: record it and decide what comes next.
    fn end_leg(&mut self, end: LegEnd) {
        let (Some(leg), Some(path)) = (self.leg.take(), &mut self.path) else {
            return;
        };
        let at = self.sim.position();
        let target = path.points[path.next + 1];
        let deviation = libm::hypot(at[0] - target[0], at[1] - target[1]);
        self.report.walked.push(at);
        self.report.legs.push(Leg {
            primitive: path.primitives[path.next],
            plan: path.plan,
            start_s: leg.start_s,
            end_s: self.sim.time_s(),
            end: at,
            planned: target,
            deviation,
        });
        path.next += 1;
        let finished = path.next == path.primitives.len();
        match end {
            LegEnd::AtGoal => self.end(None),
            LegEnd::Diverged(what) => self.end(Some(NotReached::Diverged { what })),
            LegEnd::Alarm => self.phase = Phase::Plan(Why::Detection),
            LegEnd::Done if deviation > self.config.tolerance => {
                self.phase = Phase::Plan(Why::Drift)
            }
            LegEnd::Done if finished => self.phase = Phase::Plan(Why::PathEnded),
            LegEnd::Done => {}
        }
        if self.phase != Phase::Walking {
            self.path = None;
        }
        self.finish_report();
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
        if let Ok(set) = FailureSet::new(told, &self.robot) {
            self.model = set;
        }
    }

    /// Break `failure`'s module in the walking world now (the planner is not told), as a
    /// route asked to break it at this time would: the report records it as the route's
    /// failure. A route breaks modules once: a second call is an error, as is a module that
    /// is not the robot's.
    pub fn break_now(&mut self, failure: Failure) -> Result<()> {
        if !self.config.failures.is_empty() {
            return Err(RequestError::OutOfOrder {
                call: "break_now",
                why: "this route's modules have broken already (a route breaks once)",
            }
            .into());
        }
        let set = FailureSet::new(vec![failure], &self.robot)?;
        let now = self.sim.time_s();
        self.sim.schedule_failures(&set, now)?;
        self.config.failures = set;
        self.config.fail_at_s = now;
        self.report.failures = self.config.failures.to_string();
        self.report.fail_at_s = now;
        Ok(())
    }

    /// Stop: the route ends "cancelled" (unless it has ended).
    pub fn cancel(&mut self) {
        if !matches!(self.phase, Phase::Done(_)) {
            self.end(Some(NotReached::Cancelled));
        }
    }

    fn end(&mut self, outcome: Option<NotReached>) {
        self.phase = Phase::Done(outcome);
        self.request = None;
        self.path = None;
        self.leg = None;
        self.finish_report();
    }

    /// The report's summary fields, from where the walk is now.
    fn finish_report(&mut self) {
        let r = &mut self.report;
        r.end = self.sim.position();
        r.distance = libm::hypot(
            r.end[0] - self.config.goal[0],
            r.end[1] - self.config.goal[1],
        );
        r.time_s = self.sim.time_s();
        let outcome = match &self.phase {
            Phase::Done(o) => o.clone(),
            _ => None,
        };
        r.reached = matches!(self.phase, Phase::Done(None));
        r.not_reached = outcome;
    }

    fn distance(&self) -> f64 {
        let p = self.sim.position();
        let g = self.config.goal;
        libm::hypot(p[0] - g[0], p[1] - g[1])
    }

    /// The report so far (final once [`Next::Done`]; its summary is as of the last primitive's
    /// end while walking).
    pub fn report(&self) -> &RouteReport {
        &self.report
    }

    /// The report, once done.
    pub fn into_report(self) -> RouteReport {
        self.report
    }

    /// The walking world's simulation (poses and hinges to draw).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The failures the planner has been told of.
    pub fn model(&self) -> &FailureSet {
        &self.model
    }

    /// The route's configuration (with a module broken by [`RouteDriver::break_now`]).
    pub fn config(&self) -> &RouteConfig {
        &self.config
    }

    /// The primitive being walked: its plan, its index in that plan's path, and the seconds
    /// it has walked; `None` between primitives.
    pub fn leg(&self) -> Option<(usize, usize, f64)> {
        let (leg, path) = (self.leg.as_ref()?, self.path.as_ref()?);
        Some((path.plan, path.next, self.sim.time_s() - leg.start_s))
    }
}
