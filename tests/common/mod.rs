//! Shared by the native and the wasm determinism tests: the reference cases and how to run one.

use cosmo::cpg::Primitive;
use cosmo::experiment::{self, SimulateRequest};
use cosmo::failure::FailureSet;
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
    let robot = experiment::shipped_robot(case.robot).unwrap().unwrap();
    let failures = FailureSet::parse(case.failures, &robot).unwrap();
    let mut req = SimulateRequest::new(robot);
    req.primitive = case.primitive;
    req.seconds = case.seconds;
    req.failures = failures;
    req.fail_at_s = case.fail_at_s;
    let r = experiment::simulate(&req).unwrap();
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

/// The whole golden file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reference {
    pub simulations: Vec<Outcome>,
    pub optimizers: Vec<OptimizerOutcome>,
}

pub fn reference() -> Reference {
    serde_json::from_str(REFERENCE)
        .expect("tests/data/reference.json holds simulations and optimizers")
}
