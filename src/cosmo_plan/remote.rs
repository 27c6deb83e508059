//! Planning with propagations done elsewhere (feature `planning`): the browser's coordinator
//! ([`RemotePlan`]) holds the tree with every snapshot as bytes, and pool workers
//! ([`Propagator`]) simulate primitives from those bytes (method §6.3, A4 lines 6–8 in parallel
//! without shared memory).

use super::*;
use crate::plan::{Ask, Search};

impl CosmoState {
    /// The state in bytes.
    pub fn to_wire(&self) -> WireState {
        WireState {
            snapshot: self.snapshot.to_bytes(),
            position: self.position,
            pose_hash: self.pose_hash,
        }
    }
}

/// Simulates primitives from snapshot bytes: a browser worker's half of planning in a pool.
pub struct Propagator {
    spec: PlanSpec,
    sim: Simulation,
}

impl Propagator {
    /// A propagator for `spec`; a bad robot, failure or gait is an error.
    pub fn new(spec: &PlanSpec) -> Result<Propagator> {
        let robot = crate::robot::parse_robot(&spec.robot, "plan")?;
        let failures = FailureSet::parse(&spec.failures, &robot)?;
        if spec.gaits.len() != spec.primitives.len() || spec.primitives.is_empty() {
            return Err(crate::RequestError::NoSuch {
                what: "gaits for primitives",
                index: spec.gaits.len(),
                expected: "one gait per primitive, at least one",
            }
            .into());
        }
        for g in &spec.gaits {
            Gait::new(g.params().to_vec(), robot.len())?;
        }
        crate::limits::PRIMITIVE_SECONDS.check("primitive_seconds", spec.primitive_seconds)?;
        let sim = Simulation::new(&robot, &failures, &spec.params)?;
        Ok(Propagator {
            spec: spec.clone(),
            sim,
        })
    }

    /// Simulate primitive number `primitive` (of the spec's list) from the snapshot in
    /// `snapshot` for T_prim; `None` when it diverged.
    pub fn propagate(&mut self, snapshot: &[u8], primitive: usize) -> Result<Option<WireState>> {
        let from = Snapshot::from_bytes(snapshot)?;
        let gait = self
            .spec
            .gaits
            .get(primitive)
            .ok_or(crate::RequestError::NoSuch {
                what: "primitive",
                index: primitive,
                expected: "an index into the plan's primitives",
            })?;
        let seconds = self.spec.primitive_seconds;
        Ok(simulate(&mut self.sim, &from, gait, seconds).map(|s| s.to_wire()))
    }
}

/// The CoSMO RRT with its propagations done elsewhere (the browser's worker pool): the
/// coordinator holds the tree of snapshot bytes and the [`Search`], hands out requests with the
/// snapshot to start from, and takes the workers' results in order. It grows the same tree as
/// [`plan_cosmo`], bit for bit.
pub struct RemotePlan {
    robot: String,
    spec: PlanSpec,
    config: CosmoPlanConfig,
    space: CosmoSpace<WireState>,
    search: Search<WireState, Primitive, 2>,
    cancelled: bool,
    /// A route's plan ends once a vertex is in the goal region.
    stop_at_goal: bool,
}

impl RemotePlan {
    /// A plan for `robot` with `gaits` and `failures` under `config`, at its root.
    pub fn new(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &CosmoPlanConfig,
    ) -> Result<RemotePlan> {
        RemotePlan::build(robot, gaits, failures, config, None, None)
    }

    /// A plan from another world's state `from` (a route's walking robot, adopted by the model
    /// as [`CosmoProblem::from_state`] does), stopping once a vertex is within the goal's
    /// radius: the same tree as [`CosmoProblem::from_state`] grows with `stop_at_goal`.
    pub fn from_state(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &CosmoPlanConfig,
        from: &Snapshot,
        goal: ([f64; 2], f64),
    ) -> Result<RemotePlan> {
        RemotePlan::build(robot, gaits, failures, config, Some(from), Some(goal))
    }

    fn build(
        robot: &Robot,
        gaits: &GaitFile,
        failures: &FailureSet,
        config: &CosmoPlanConfig,
        from: Option<&Snapshot>,
        goal: Option<([f64; 2], f64)>,
    ) -> Result<RemotePlan> {
        let Setup {
            primitives,
            gaits,
            mut sim,
        } = setup(robot, gaits, failures, config)?;
        if let Some(from) = from {
            sim.adopt(from, failures);
        }
        let root = state_of(&sim).to_wire();
        let space = CosmoSpace {
            area: CoverageGrid::centred(root.position),
            primitives,
            goal,
            state: std::marker::PhantomData,
        };
        let search = Search::new(&space, root, &config.rrt);
        Ok(RemotePlan {
            robot: robot.name.clone(),
            spec: PlanSpec {
                robot: robot.to_text(),
                failures: failures.to_string(),
                params: config.params.clone(),
                primitive_seconds: config.primitive_seconds,
                primitives: space.primitives.clone(),
                gaits,
            },
            config: config.clone(),
            space,
            search,
            cancelled: false,
            stop_at_goal: goal.is_some(),
        })
    }

    /// What the workers need to propagate.
    pub fn spec(&self) -> &PlanSpec {
        &self.spec
    }

    /// The next request ([`Search::ask`]).
    pub fn ask(&mut self) -> Ask<2> {
        self.search
            .ask(&self.space, self.stop_at_goal, self.cancelled)
    }

    /// The snapshot bytes of a vertex.
    pub fn snapshot(&self, vertex: usize) -> Option<&[u8]> {
        self.search
            .tree()
            .vertices
            .get(vertex)
            .map(|v| v.state.snapshot.as_slice())
    }

    /// The results of the last request, in order.
    pub fn tell(&mut self, results: Vec<Option<WireState>>) {
        self.search.tell(&self.space, results);
    }

    /// Iterations finished so far.
    pub fn completed(&self) -> usize {
        self.search.completed()
    }

    /// The iteration budget.
    pub fn budget(&self) -> usize {
        self.config.rrt.max_iterations
    }

    /// Stop at the next iteration (or move) boundary.
    pub fn cancel(&mut self) {
        self.cancelled = true;
    }

    /// The tree so far.
    pub fn tree(&self) -> &Tree<WireState, Primitive, 2> {
        self.search.tree()
    }

    /// The planning area.
    pub fn area(&self) -> &CoverageGrid {
        &self.space.area
    }

    /// The report of the tree so far, with the path to `goal` if given (else the config's).
    pub fn report(&self, goal: Option<[f64; 2]>) -> Result<PlanReport> {
        if let Some(g) = goal {
            check_goal(g)?;
        }
        let mut config = self.config.clone();
        config.goal = goal.or(config.goal);
        Ok(report(
            &self.robot,
            &self.spec.failures,
            &self.space,
            self.search.tree(),
            &config,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshot_bytes_continue_bit_for_bit_and_bad_bytes_are_an_error() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let params = SimParams::default();
        let gait = Gait::travelling_wave(&robot, Primitive::Forward);
        let mut a = Simulation::new(
            &robot,
            &FailureSet::parse("2:free", &robot).unwrap(),
            &params,
        )
        .unwrap();
        a.run(&mut SineCpg::new(gait.clone()), 1.0);
        let bytes = a.snapshot().to_bytes();
        a.run(&mut SineCpg::new(gait.clone()), 1.0);
        let mut b = Simulation::new(
            &robot,
            &FailureSet::parse("2:free", &robot).unwrap(),
            &params,
        )
        .unwrap();
        b.restore(&Snapshot::from_bytes(&bytes).unwrap());
        b.run(&mut SineCpg::new(gait), 1.0);
        assert_eq!(state_of(&a).pose_hash, state_of(&b).pose_hash);
        assert_eq!(a.hinge_angle(2).to_bits(), b.hinge_angle(2).to_bits());
        // The bytes again give the same bytes.
        let again = Snapshot::from_bytes(&bytes).unwrap().to_bytes();
        assert_eq!(again, bytes);
        for bad in [&bytes[..bytes.len() / 2], &[][..], &[7, 1, 2][..]] {
            assert!(Snapshot::from_bytes(bad).is_err());
        }
    }

    fn shipped(name: &str) -> (Robot, GaitFile) {
        let robot = crate::robot::builtin(name).unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits(name).unwrap().unwrap();
        (robot, gaits)
    }

    #[test]
    fn a_remote_plan_with_propagators_grows_the_native_tree() {
        let (robot, gaits) = shipped("cross");
        let failures = FailureSet::parse("4:free", &robot).unwrap();
        let config = CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: 4,
                max_expansions: 3,
                seed: 5,
                ..RrtParams::default()
            },
            primitive_seconds: 2.0,
            goal: Some([3.0, -1.0]),
            ..CosmoPlanConfig::default()
        };
        let native = plan_cosmo(
            &robot,
            &gaits,
            &failures,
            &config,
            &sequential,
            Termination::default(),
            &mut |_| {},
        )
        .unwrap();
        let mut remote = RemotePlan::new(&robot, &gaits, &failures, &config).unwrap();
        // Each propagation on a fresh "worker", from the snapshot's bytes alone.
        let spec: PlanSpec =
            serde_json::from_str(&serde_json::to_string(remote.spec()).unwrap()).unwrap();
        let (mut iterated, mut requests) = (0, 0);
        loop {
            match remote.ask() {
                Ask::Done => break,
                Ask::Iterated => iterated += 1,
                Ask::Propagate(r) => {
                    requests += 1;
                    // Asking again without telling gives the same request (a lost answer is
                    // asked for again).
                    assert_eq!(remote.ask(), Ask::Propagate(r.clone()));
                    let from = remote.snapshot(r.vertex).unwrap().to_vec();
                    let results = r
                        .controls
                        .map(|c| Propagator::new(&spec).unwrap().propagate(&from, c).unwrap())
                        .collect();
                    remote.tell(results);
                }
            }
        }
        assert_eq!(iterated, 4);
        assert!(requests >= 4);
        let report = remote.report(None).unwrap();
        assert_eq!(report.vertices, native.report.vertices);
        assert_eq!(report.path, native.report.path);
        assert_eq!(report.stats, native.report.stats);
        assert_eq!(report.coverage_percent, native.report.coverage_percent);
    }

    #[test]
    fn a_propagator_refuses_a_bad_spec_and_bad_bytes() {
        let (robot, gaits) = shipped("cross");
        let remote = RemotePlan::new(
            &robot,
            &gaits,
            &FailureSet::healthy(),
            &CosmoPlanConfig::default(),
        )
        .unwrap();
        let mut spec = remote.spec().clone();
        let mut p = Propagator::new(&spec).unwrap();
        let err = p.propagate(&[1, 2, 3], 0).unwrap_err().to_string();
        assert!(err.contains("not a simulation snapshot"), "{err}");
        let root = remote.snapshot(0).unwrap();
        let err = p.propagate(root, 9).unwrap_err().to_string();
        assert!(err.contains("primitive"), "{err}");
        spec.gaits.pop();
        assert!(Propagator::new(&spec).is_err());
    }
}
