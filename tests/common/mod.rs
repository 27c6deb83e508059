//! Shared by the native and the wasm determinism tests: the reference cases and how to run one.

use cosmo::assets;
use cosmo::cpg::Primitive;
use cosmo::failure::FailureSet;
use cosmo::learn::{self, SimulateRequest};
use serde::{Deserialize, Serialize};

/// The golden file: what the native build computed for each case, bit for bit.
pub const REFERENCE: &str = include_str!("../data/reference.json");

/// One reference case.
pub struct Case {
    pub name: &'static str,
    pub robot: &'static str,
    pub primitive: Primitive,
    pub seconds: f64,
    pub failures: &'static str,
    pub fail_at_s: f64,
}

pub const CASES: [Case; 3] = [
    Case {
        name: "cross-forward",
        robot: "cross",
        primitive: Primitive::Forward,
        seconds: 3.0,
        failures: "",
        fail_at_s: 0.0,
    },
    Case {
        name: "cross-failures-injected",
        robot: "cross",
        primitive: Primitive::Left,
        seconds: 3.0,
        failures: "2:fix,5:free",
        fail_at_s: 1.0,
    },
    Case {
        name: "snake-backward",
        robot: "snake",
        primitive: Primitive::Backward,
        seconds: 2.0,
        failures: "1:fix",
        fail_at_s: 0.0,
    },
];

/// What is compared, as exact bit patterns.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Outcome {
    pub name: String,
    pub trajectory_hash: String,
    pub position_bits: [String; 2],
    pub progress_bits: String,
    pub steps: u64,
}

pub fn run(case: &Case) -> Outcome {
    let robot = assets::shipped_robot(case.robot).unwrap().unwrap();
    let failures = FailureSet::parse(case.failures, &robot).unwrap();
    let mut req = SimulateRequest::new(robot);
    req.primitive = case.primitive;
    req.seconds = case.seconds;
    req.failures = failures;
    req.fail_at_s = case.fail_at_s;
    let r = learn::simulate(&req).unwrap();
    assert!(!r.diverged, "{}: {:?}", case.name, r.divergence);
    Outcome {
        name: case.name.to_string(),
        trajectory_hash: r.trajectory_hash,
        position_bits: [
            format!("{:016x}", r.position[0].to_bits()),
            format!("{:016x}", r.position[1].to_bits()),
        ],
        progress_bits: format!("{:016x}", r.progress.to_bits()),
        steps: r.steps,
    }
}

/// A seeded PSO run on a benchmark function: every random choice and every float of the
/// optimiser, reduced to the bits of its best candidate.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OptimizerOutcome {
    pub name: String,
    pub best_fitness_bits: String,
    pub best_params_bits: Vec<String>,
    pub iterations: usize,
}

pub fn run_pso() -> OptimizerOutcome {
    use cosmo::optimize::{functions::ackley, Optimizer, Pso, PsoParams};
    let mut pso = Pso::new(
        PsoParams::default(),
        vec![-32.768; 4],
        vec![32.768; 4],
        2016,
    )
    .unwrap();
    for _ in 0..50 {
        let fitness: Vec<f64> = pso.ask().unwrap().iter().map(|x| -ackley(x)).collect();
        pso.tell(&fitness).unwrap();
    }
    let best = pso.best().unwrap();
    OptimizerOutcome {
        name: "pso-ackley-4d".to_string(),
        best_fitness_bits: format!("{:016x}", best.fitness.to_bits()),
        best_params_bits: best
            .params
            .iter()
            .map(|p| format!("{:016x}", p.to_bits()))
            .collect(),
        iterations: pso.iteration(),
    }
}

/// A seeded plan: every vertex's pose hash (CoSMO) or pose bits (differential drive).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanOutcome {
    pub name: String,
    pub vertices: Vec<String>,
}

/// A tiny CoSMO plan (the snake, one module limp) and a differential-drive plan of the forest map.
pub fn run_plans() -> Vec<PlanOutcome> {
    use cosmo::cosmo_plan::{plan_cosmo, sequential, CosmoPlanConfig};
    use cosmo::plan::{
        diff::DiffDriveParams, diff::DiffDriveProblem, plan, RrtParams, Termination,
    };
    let robot = assets::shipped_robot("snake").unwrap().unwrap();
    // The default waves, not the shipped gaits: re-learning those must not move the reference.
    let mut gaits = cosmo::cpg::GaitFile {
        robot: robot.name.clone(),
        failures: String::new(),
        learning: None,
        primitives: Default::default(),
    };
    for &p in Primitive::for_robot(&robot) {
        gaits.primitives.insert(
            p,
            cosmo::cpg::PrimitiveGait::unlearned(
                cosmo::cpg::Gait::travelling_wave(&robot, p)
                    .params()
                    .to_vec(),
            ),
        );
    }
    let config = CosmoPlanConfig {
        rrt: RrtParams {
            max_iterations: 2,
            max_expansions: 2,
            goal_bias: 0.0,
            seed: 3,
        },
        primitive_seconds: 1.0,
        ..CosmoPlanConfig::default()
    };
    let failures = FailureSet::parse("3:free", &robot).unwrap();
    let p = plan_cosmo(
        &robot,
        &gaits,
        &failures,
        &config,
        &sequential,
        Termination::default(),
        &mut |_| {},
    )
    .unwrap();
    let cosmo_plan = PlanOutcome {
        name: "snake-plan".into(),
        vertices: p
            .report
            .vertices
            .iter()
            .map(|v| v.pose_hash.clone())
            .collect(),
    };
    let problem = DiffDriveProblem {
        map: assets::shipped_map("forest").unwrap().unwrap(),
        robot: DiffDriveParams::default(),
    };
    let params = RrtParams {
        max_iterations: 300,
        max_expansions: 1,
        goal_bias: 0.05,
        seed: 11,
    };
    let tree = plan(
        &problem,
        problem.map.start,
        &params,
        Termination::default(),
        &mut |_| {},
    );
    let diff_plan = PlanOutcome {
        name: "forest-plan-diff".into(),
        vertices: tree
            .vertices
            .iter()
            .map(|v| {
                v.state
                    .iter()
                    .map(|x| format!("{:016x}", x.to_bits()))
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect(),
    };
    vec![cosmo_plan, diff_plan]
}

/// The whole golden file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reference {
    pub simulations: Vec<Outcome>,
    pub optimizers: Vec<OptimizerOutcome>,
    pub plans: Vec<PlanOutcome>,
    pub routes: Vec<RouteOutcome>,
}

/// A route's bits: where it walked (every point of its walked path, hashed), its alarms and
/// how it ended.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RouteOutcome {
    pub name: String,
    pub walked_hash: String,
    pub walked_points: usize,
    pub end_bits: [String; 2],
    pub legs: usize,
    pub plans: usize,
    pub reached: bool,
    pub detections: Vec<String>,
}

/// A small route of the cross with its default waves (re-learning the shipped gaits must not
/// move the reference) in a perturbed world, a module going limp on the way.
pub fn run_routes() -> Vec<RouteOutcome> {
    use cosmo::route::{route, GaitLibrary, RouteConfig, World};
    let robot = assets::shipped_robot("cross").unwrap().unwrap();
    let mut gaits = cosmo::cpg::GaitFile {
        robot: robot.name.clone(),
        failures: String::new(),
        learning: None,
        primitives: Default::default(),
    };
    for &p in Primitive::for_robot(&robot) {
        gaits.primitives.insert(
            p,
            cosmo::cpg::PrimitiveGait::unlearned(
                cosmo::cpg::Gait::travelling_wave(&robot, p)
                    .params()
                    .to_vec(),
            ),
        );
    }
    let mut config = RouteConfig {
        goal: [1.0, 0.0],
        radius: 0.5,
        primitive_seconds: 2.0,
        world: World::parse("friction=0.9,servo-gain=1.1,noise=0.02").unwrap(),
        failures: FailureSet::parse("4:free", &robot).unwrap(),
        fail_at_s: 0.5,
        max_replans: 3,
        max_primitives: 6,
        ..RouteConfig::default()
    };
    config.rrt.max_iterations = 2;
    config.rrt.max_expansions = 2;
    config.rrt.seed = 5;
    let r = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &config,
        &cosmo::cosmo_plan::sequential,
        None,
        None,
    )
    .unwrap();
    let mut h = cosmo::fnv::Fnv::new();
    for p in &r.walked {
        h.write_f64s(p);
    }
    vec![RouteOutcome {
        name: "cross-route-limp".into(),
        walked_hash: format!("{:016x}", h.value()),
        walked_points: r.walked.len(),
        end_bits: [
            format!("{:016x}", r.end[0].to_bits()),
            format!("{:016x}", r.end[1].to_bits()),
        ],
        legs: r.legs.len(),
        plans: r.plans.len(),
        reached: r.reached,
        detections: r
            .detections
            .iter()
            .map(|d| {
                format!(
                    "{}:{} at {:016x}",
                    d.detection.module,
                    d.detection.kind.name(),
                    d.detection.time_s.to_bits()
                )
            })
            .collect(),
    }]
}

pub fn reference() -> Reference {
    serde_json::from_str(REFERENCE)
        .expect("tests/data/reference.json holds simulations, optimizers, plans and routes")
}
