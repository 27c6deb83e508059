//! Motion planning for a CoSMO robot (A4, method §6.3): the RRT of [`crate::plan::rrt`] over a problem
//! whose states are full simulation snapshots and whose controls are the robot's learned
//! primitives, each simulated for T_prim = 15 s from the vertex it expands. Also the replay of a
//! planned path, the coverage of a tree (method §6.4) and the plain-data plan the CLI and the
//! browser read.
//!
//! The primitives of one expansion are independent simulations from one snapshot, so the
//! caller hands in a [`Parallel`] map that runs them however it likes (a rayon pool natively,
//! Web Workers in the browser); the tree does not depend on how.
//!
//! (About 590 lines of code and 90 of tests: the problem, its state and its propagator share the
//! simulation's snapshots and the tree's types; the plan file, replay and the remote plan are in
//! their own files.)

use crate::cpg::{Gait, GaitFile, Primitive, SineCpg};
use crate::failure::FailureSet;
use crate::plan::{self, CoverageGrid, Problem, RrtParams, Space, Termination, Tree};
use crate::robot::Robot;
use crate::sim::{SimParams, Simulation, Snapshot, POSE_FLOATS};
use crate::Result;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::Mutex;

mod file;
mod replay;
mod report;
pub use replay::{replay, replay_frames, ReplayFrames, ReplayReport};
pub use report::{PlanEdge, PlanPath, PlanReport, PlanVertex};
#[cfg(feature = "snapshots")]
mod remote;
pub use file::{PlanFile, PlanFileError, PlanInputs, MAX_PLAN_VERTICES};
#[cfg(feature = "snapshots")]
pub use remote::{Propagator, RemotePlan};

/// A vertex's state: the simulation where a chain of primitives left it.
#[derive(Clone)]
pub struct CosmoState {
    /// Everything needed to continue the simulation exactly (E3.4, E3.5).
    pub snapshot: Snapshot,
    /// The robot's position (centre of mass on the floor), in units.
    pub position: [f64; 2],
    /// FNV-1a hash of the bits of every body pose: equal hashes, equal states.
    pub pose_hash: u64,
}

/// Runs `n` jobs (`job(i)` for i in 0..n) and returns their results in order. Natively a rayon
/// pool; [`sequential`] is the reference.
pub type Parallel<'a> = dyn Fn(usize, &(dyn Fn(usize) -> Option<CosmoState> + Sync)) -> Vec<Option<CosmoState>>
    + Sync
    + 'a;

/// Run the jobs one after the other.
pub fn sequential(
    n: usize,
    job: &(dyn Fn(usize) -> Option<CosmoState> + Sync),
) -> Vec<Option<CosmoState>> {
    (0..n).map(job).collect()
}

/// How to plan.
#[derive(Debug, Clone, PartialEq)]
pub struct CosmoPlanConfig {
    /// The RRT's budget and seed (default: 300 iterations, up to 10 chained expansions).
    pub rrt: RrtParams,
    /// Simulated seconds per primitive (T_prim). Default 15, as the gaits were learned.
    pub primitive_seconds: f64,
    /// Physics (default: the simulator's defaults, as the shipped gaits were learned).
    pub params: SimParams,
    /// A goal point (units): the path to the vertex nearest it is reported. The RRT does not
    /// stop there; coverage is the point of the thesis's planner.
    pub goal: Option<[f64; 2]>,
}

impl CosmoPlanConfig {
    /// Check every number against [`crate::limits`] (and the physics against its ranges), as
    /// every plan does before it starts.
    pub fn validate(&self) -> Result<()> {
        use crate::limits::{MAX_EXPANSIONS, PLAN_ITERATIONS, PRIMITIVE_SECONDS};
        PRIMITIVE_SECONDS.check("primitive_seconds", self.primitive_seconds)?;
        if let Some(g) = self.goal {
            if !(g[0].is_finite() && g[1].is_finite()) {
                return Err(crate::limits::OutOfRange {
                    name: "goal".into(),
                    value: if g[0].is_finite() { g[1] } else { g[0] },
                    expected: "a finite point (units)".into(),
                }
                .into());
            }
        }
        PLAN_ITERATIONS.check_count("iterations", self.rrt.max_iterations)?;
        MAX_EXPANSIONS.check_count("max_expansions", self.rrt.max_expansions)?;
        self.params.validate()?;
        Ok(())
    }
}

impl Default for CosmoPlanConfig {
    fn default() -> Self {
        CosmoPlanConfig {
            rrt: RrtParams::default(),
            primitive_seconds: 15.0,
            params: SimParams::default(),
            goal: None,
        }
    }
}

/// Where a vertex's state puts the robot, whatever carries the simulation (a snapshot here, its
/// bytes in the browser's coordinator).
pub trait Placed {
    /// The robot's position (centre of mass on the floor), in units.
    fn position(&self) -> [f64; 2];
    /// FNV-1a hash of the bits of every body pose.
    fn pose_hash(&self) -> u64;
}

impl Placed for CosmoState {
    fn position(&self) -> [f64; 2] {
        self.position
    }
    fn pose_hash(&self) -> u64 {
        self.pose_hash
    }
}

/// A vertex's state in bytes ([`Snapshot::to_bytes`]), as it travels between Web Workers.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "snapshots", derive(Serialize, serde::Deserialize))]
pub struct WireState {
    /// The snapshot.
    #[cfg_attr(feature = "snapshots", serde(with = "serde_bytes"))]
    pub snapshot: Vec<u8>,
    /// The robot's position, units.
    pub position: [f64; 2],
    /// Its pose hash.
    pub pose_hash: u64,
}

impl Placed for WireState {
    fn position(&self) -> [f64; 2] {
        self.position
    }
    fn pose_hash(&self) -> u64 {
        self.pose_hash
    }
}

/// The CoSMO planner's space (A4): the area and the primitives, without the simulator. The
/// native problem and the browser's coordinator both plan in it, so they grow the same tree.
#[derive(Debug, Clone)]
pub struct CosmoSpace<S> {
    /// The planning area: 100 × 100 units centred on the start (method §6.4).
    pub area: CoverageGrid,
    /// The primitives tried, in order.
    pub primitives: Vec<Primitive>,
    /// A goal region (centre, radius in units): the RRT may sample its centre (its goal bias)
    /// and stop once a vertex is inside (a route, method §11). `None`: plan for coverage.
    pub goal: Option<([f64; 2], f64)>,
    state: std::marker::PhantomData<fn() -> S>,
}

impl<S: Placed> Space<2> for CosmoSpace<S> {
    type State = S;
    type Control = Primitive;

    fn project(&self, s: &S) -> [f64; 2] {
        s.position()
    }

    // A4 line 3: q_rand uniform over the area.
    fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; 2] {
        let o = self.area.origin;
        [
            o[0] + rng.random::<f64>() * self.area.size,
            o[1] + rng.random::<f64>() * self.area.size,
        ]
    }

    fn controls(&self) -> &[Primitive] {
        &self.primitives
    }

    // Collision free: the simulation did not diverge (the propagator returns no state then) and
    // the robot stays in the planning area.
    fn is_valid(&self, s: &S) -> bool {
        self.area.cell_of(s.position()).is_some()
    }

    fn deterministic(&self) -> bool {
        true
    }

    fn in_goal(&self, p: &[f64; 2]) -> bool {
        self.goal
            .is_some_and(|(g, r)| libm::hypot(p[0] - g[0], p[1] - g[1]) <= r)
    }

    fn goal_point(&self) -> Option<[f64; 2]> {
        self.goal.map(|(g, _)| g)
    }
}

/// What a propagator needs to simulate primitives of a plan, as plain data (JSON) for the
/// browser's workers.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PlanSpec {
    /// The robot, in the robot format.
    pub robot: String,
    /// Its failures, "3:fix,5:free".
    pub failures: String,
    /// Physics.
    pub params: SimParams,
    /// T_prim, seconds.
    pub primitive_seconds: f64,
    /// The primitives, in the planner's order.
    pub primitives: Vec<Primitive>,
    /// The gait of each primitive.
    pub gaits: Vec<Gait>,
}

/// A plan's primitives and gaits, checked, and the simulation at its root.
struct Setup {
    primitives: Vec<Primitive>,
    gaits: Vec<Gait>,
    sim: Simulation,
}

fn setup(
    robot: &Robot,
    gaits: &GaitFile,
    failures: &FailureSet,
    config: &CosmoPlanConfig,
) -> Result<Setup> {
    config.validate()?;
    let mut primitives = Vec::new();
    let mut gait_list = Vec::new();
    for &p in Primitive::for_robot(robot) {
        if gaits.primitives.contains_key(&p) {
            gait_list.push(gaits.gait(p, robot.len())?);
            primitives.push(p);
        }
    }
    if primitives.is_empty() {
        // The gait file has none of the robot's primitives: say which one is missing.
        gaits.gait(Primitive::for_robot(robot)[0], robot.len())?;
    }
    let sim = Simulation::new(robot, failures, &config.params)?;
    Ok(Setup {
        primitives,
        gaits: gait_list,
        sim,
    })
}

/// Simulate `gait` from `from` for `seconds`: restore, restart the CPG clock, run. `None` when
/// the simulation diverged.
fn simulate(
    sim: &mut Simulation,
    from: &Snapshot,
    gait: &Gait,
    seconds: f64,
) -> Option<CosmoState> {
    sim.restore(from);
    sim.restart_clock();
    let mut cpg = SineCpg::new(gait.clone());
    let diverged = sim.run(&mut cpg, seconds).is_some();
    (!diverged).then(|| state_of(sim))
}

/// The CoSMO planning problem: a robot, its primitives, the area.
pub struct CosmoProblem<'a> {
    robot: Robot,
    failures: FailureSet,
    params: SimParams,
    seconds: f64,
    gaits: Vec<Gait>,
    /// The area and the primitives.
    pub space: CosmoSpace<CosmoState>,
    parallel: &'a Parallel<'a>,
    /// Simulations to restore snapshots into, one per job under way.
    pool: Mutex<Vec<Simulation>>,
}

impl<'a> CosmoProblem<'a> {
    /// The problem for `robot` with `failures` present from the start, the primitives of `gaits`
    /// that the robot has (line-shaped robots: forward and backward), and the root state.
    pub fn new(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &CosmoPlanConfig,
        parallel: &'a Parallel<'a>,
    ) -> Result<(CosmoProblem<'a>, CosmoState)> {
        let Setup {
            primitives,
            gaits,
            sim,
        } = setup(robot, gaits, failures, config)?;
        let root = state_of(&sim);
        let problem = CosmoProblem {
            robot: robot.clone(),
            failures: failures.clone(),
            params: config.params.clone(),
            seconds: config.primitive_seconds,
            gaits,
            space: CosmoSpace {
                area: CoverageGrid::centred(root.position),
                primitives,
                goal: None,
                state: std::marker::PhantomData,
            },
            parallel,
            pool: Mutex::new(vec![sim]),
        };
        Ok((problem, root))
    }

    /// The problem from a state of another world of the same robot (a route's walking
    /// simulation): the root is `from` as this problem models it ([`Simulation::adopt`]: its
    /// physics, `failures` as the hinges' states), the area centred on where it stands, and a
    /// goal region to reach.
    pub fn from_state(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &CosmoPlanConfig,
        from: &Snapshot,
        goal: Option<([f64; 2], f64)>,
        parallel: &'a Parallel<'a>,
    ) -> Result<(CosmoProblem<'a>, CosmoState)> {
        let (mut problem, _) = CosmoProblem::new(robot, gaits, failures, config, parallel)?;
        // The pool holds the one simulation `new` built; no job has run to poison it.
        let pool = problem.pool.get_mut().unwrap_or_else(|e| e.into_inner());
        let sim = &mut pool[0];
        sim.adopt(from, failures);
        let root = state_of(sim);
        problem.space.area = CoverageGrid::centred(root.position);
        problem.space.goal = goal;
        Ok((problem, root))
    }

    /// The primitives the planner tries, in order.
    pub fn primitives(&self) -> &[Primitive] {
        &self.space.primitives
    }

    /// The problem as plain data, for propagators elsewhere.
    pub fn spec(&self) -> PlanSpec {
        PlanSpec {
            robot: self.robot.to_text(),
            failures: self.failures.to_string(),
            params: self.params.clone(),
            primitive_seconds: self.seconds,
            primitives: self.space.primitives.clone(),
            gaits: self.gaits.clone(),
        }
    }

    /// Simulate primitive number `primitive` from `from` for T_prim.
    fn run(&self, from: &Snapshot, primitive: usize) -> Option<CosmoState> {
        let taken = self.pool.lock().ok().and_then(|mut p| p.pop());
        let mut sim = match taken {
            Some(s) => s,
            None => Simulation::new(&self.robot, &self.failures, &self.params).ok()?,
        };
        let out = simulate(&mut sim, from, &self.gaits[primitive], self.seconds);
        if let Ok(mut p) = self.pool.lock() {
            p.push(sim);
        }
        out
    }
}

fn state_of(sim: &Simulation) -> CosmoState {
    let mut poses = vec![0f32; sim.body_count() * POSE_FLOATS];
    sim.body_poses(&mut poses);
    let mut h = crate::fnv::Fnv::new();
    h.write_f32s(&poses);
    CosmoState {
        snapshot: sim.snapshot(),
        position: sim.position(),
        pose_hash: h.value(),
    }
}

impl Space<2> for CosmoProblem<'_> {
    type State = CosmoState;
    type Control = Primitive;

    fn project(&self, s: &CosmoState) -> [f64; 2] {
        self.space.project(s)
    }
    fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; 2] {
        self.space.sample(rng)
    }
    fn controls(&self) -> &[Primitive] {
        self.space.controls()
    }
    fn is_valid(&self, s: &CosmoState) -> bool {
        self.space.is_valid(s)
    }
    fn deterministic(&self) -> bool {
        self.space.deterministic()
    }
    // A route's goal region (method §11.1): its bias and where the plan stops.
    fn in_goal(&self, p: &[f64; 2]) -> bool {
        self.space.in_goal(p)
    }
    fn goal_point(&self) -> Option<[f64; 2]> {
        self.space.goal_point()
    }
}

impl Problem<2> for CosmoProblem<'_> {
    // A4 lines 6–8: every primitive from q_near, T_prim each, in parallel.
    fn propagate(
        &self,
        from: &CosmoState,
        _: &[f64; 2],
        cs: &[Primitive],
    ) -> Vec<Option<CosmoState>> {
        let index: Vec<usize> = cs
            .iter()
            .map(|c| {
                self.space
                    .primitives
                    .iter()
                    .position(|p| p == c)
                    .unwrap_or(0)
            })
            .collect();
        (self.parallel)(cs.len(), &|i| self.run(&from.snapshot, index[i]))
    }
}

/// A planned tree and its report.
pub struct CosmoPlan {
    /// The tree, snapshots included (to continue planning, or to replay from).
    pub tree: Tree<CosmoState, Primitive, 2>,
    /// Its plain-data report.
    pub report: PlanReport,
}

/// Plan (A4) for `robot` with `gaits` and `failures`, expansions run through `parallel`,
/// `progress` told the tree after every iteration.
pub fn plan_cosmo(
    robot: &Robot,
    gaits: &GaitFile,
    failures: &FailureSet,
    config: &CosmoPlanConfig,
    parallel: &Parallel<'_>,
    termination: Termination<'_>,
    progress: &mut dyn FnMut(&Tree<CosmoState, Primitive, 2>),
) -> Result<CosmoPlan> {
    let (problem, root) = CosmoProblem::new(robot, gaits, failures, config, parallel)?;
    let tree = plan::plan(&problem, root, &config.rrt, termination, progress);
    let report = report(
        &robot.name,
        &problem.failures.to_string(),
        &problem.space,
        &tree,
        config,
    );
    Ok(CosmoPlan { tree, report })
}

/// The path from the root to the vertex nearest `goal`, a finite point.
pub fn path_to_goal<S>(tree: &Tree<S, Primitive, 2>, goal: [f64; 2]) -> Result<PlanPath> {
    check_goal(goal)?;
    Ok(path_of(tree, goal))
}

/// A goal is a finite point (units).
pub(crate) fn check_goal(goal: [f64; 2]) -> Result<()> {
    for (name, v) in [("goal x", goal[0]), ("goal y", goal[1])] {
        if !v.is_finite() {
            return Err(crate::limits::OutOfRange {
                name: name.into(),
                value: v,
                expected: "a finite point (units)".into(),
            }
            .into());
        }
    }
    Ok(())
}

fn path_of<S>(tree: &Tree<S, Primitive, 2>, goal: [f64; 2]) -> PlanPath {
    let vertex = tree.nearest(&goal);
    let end = tree.vertices[vertex].point;
    PlanPath {
        goal,
        vertex,
        end,
        distance: libm::hypot(end[0] - goal[0], end[1] - goal[1]),
        primitives: tree.controls_to(vertex),
        vertices: tree.path_to(vertex),
    }
}

fn report<S: Placed>(
    robot: &str,
    failures: &str,
    space: &CosmoSpace<S>,
    tree: &Tree<S, Primitive, 2>,
    config: &CosmoPlanConfig,
) -> PlanReport {
    let points = tree.vertices.iter().map(|v| v.point);
    PlanReport {
        robot: robot.to_string(),
        failures: failures.to_string(),
        primitives: space.primitives.clone(),
        rrt: config.rrt.clone(),
        primitive_seconds: config.primitive_seconds,
        dt_s: config.params.dt_s,
        solver_iterations: config.params.solver_iterations,
        physics: config.params.clone(),
        status: tree.status,
        stats: tree.stats,
        area: space.area.clone(),
        coverage_percent: space.area.percent(points.clone()),
        cells: space.area.visited(points),
        vertices: tree
            .vertices
            .iter()
            .map(|v| PlanVertex {
                x: v.point[0],
                y: v.point[1],
                parent: v.parent.map(|(p, _)| p),
                primitive: v.parent.map(|(_, c)| c),
                iteration: v.iteration,
                pose_hash: format!("{:016x}", v.state.pose_hash()),
            })
            .collect(),
        edges: tree
            .edges()
            .map(|(from, to, primitive)| PlanEdge {
                from,
                to,
                primitive,
            })
            .collect(),
        path: config.goal.map(|goal| path_of(tree, goal)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> (Robot, GaitFile) {
        let robot = crate::robot::builtin(name).unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits(name).unwrap().unwrap();
        (robot, gaits)
    }

    #[test]
    fn a_restored_snapshot_continues_bit_for_bit_in_another_simulation() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let params = SimParams::default();
        let gait = Gait::travelling_wave(&robot, Primitive::Left);
        let mut a = Simulation::new(&robot, &FailureSet::healthy(), &params).unwrap();
        a.run(&mut SineCpg::new(gait.clone()), 1.0);
        let snap = a.snapshot();
        a.run(&mut SineCpg::new(gait.clone()), 1.0);
        // A simulation that has lived another life restores the snapshot and goes on.
        let mut b = Simulation::new(&robot, &FailureSet::healthy(), &params).unwrap();
        b.run(
            &mut SineCpg::new(Gait::travelling_wave(&robot, Primitive::Right)),
            0.5,
        );
        b.restore(&snap);
        b.run(&mut SineCpg::new(gait), 1.0);
        assert_eq!(state_of(&a).pose_hash, state_of(&b).pose_hash);
        assert_eq!(a.position(), b.position());
    }

    #[test]
    fn replayed_frames_end_where_the_plan_put_the_vertex() {
        let (robot, gaits) = shipped("dog");
        let config = CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: 2,
                max_expansions: 2,
                seed: 3,
                ..RrtParams::default()
            },
            primitive_seconds: 1.5,
            goal: Some([1.0, 0.0]),
            ..CosmoPlanConfig::default()
        };
        let failures = FailureSet::healthy();
        let plan = plan_cosmo(
            &robot,
            &gaits,
            &failures,
            &config,
            &sequential,
            Termination::default(),
            &mut |_| {},
        )
        .unwrap();
        // The path to the last vertex added (the goal given was only to check it is reported).
        assert!(plan.report.path.is_some());
        let last = plan.tree.vertices.last().unwrap().point;
        let path = path_to_goal(&plan.tree, last).unwrap();
        assert!(path.primitives.len() >= 2, "{path:?}");
        let r = replay_frames(
            &robot,
            &gaits,
            &failures,
            &config,
            &path.primitives,
            4.0 * config.params.dt_s,
        )
        .unwrap();
        assert_eq!(r.end.pose_hash, plan.report.vertices[path.vertex].pose_hash);
        assert_eq!(
            r.end,
            replay(&robot, &gaits, &failures, &config, &path.primitives).unwrap()
        );
        let frames = r.times.len();
        assert_eq!(r.poses.len(), frames * r.pose_floats);
        // A frame every 4 steps of each primitive (and its last), plus the start.
        let steps = (config.primitive_seconds / config.params.dt_s).round() as usize;
        assert_eq!(frames, 1 + path.primitives.len() * steps.div_ceil(4));
        assert_eq!(r.primitive_starts.len(), path.primitives.len());
        assert!(r.times.windows(2).all(|w| w[0] < w[1]));
        // The robot moves.
        assert_ne!(
            r.poses[..r.pose_floats],
            r.poses[r.poses.len() - r.pose_floats..]
        );
    }
}
