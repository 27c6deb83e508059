//! One table of limits for every number a user can give CoSMO Lab: command-line flags, file
//! statements and fields, and the options of the browser and node bindings all check against
//! these, in the core, so the CLI, node and the browser accept exactly the same values. NaN and
//! infinities are outside every range. docs/limits.md is this table in words (tests/docs.rs
//! checks the two agree); the physics' own ranges are [`crate::sim::SimParams::validate`]'s,
//! listed in [`PHYSICS`].

use std::fmt;

/// A closed or half-open range of a number, with what it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// What the number is, in words ("RRT iterations per plan").
    pub what: &'static str,
    /// Lowest value.
    pub lo: f64,
    /// Whether `lo` itself is outside (a duration must be more than 0).
    pub lo_open: bool,
    /// Highest value (inclusive).
    pub hi: f64,
    /// Its unit, or "" for a count.
    pub unit: &'static str,
    /// Whether it is a whole number.
    pub whole: bool,
}

/// A number outside its [`Limit`], with the name the user gave it by.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value} is out of range: expected {expected}")]
pub struct OutOfRange {
    /// The flag, statement or field ("--iterations", "plan-iterations", "learnIterations").
    pub name: String,
    /// The value given.
    pub value: f64,
    /// The range, in words.
    pub expected: String,
}

impl Limit {
    const fn count(what: &'static str, lo: f64, hi: f64) -> Limit {
        Limit {
            what,
            lo,
            lo_open: false,
            hi,
            unit: "",
            whole: true,
        }
    }

    const fn real(
        what: &'static str,
        lo: f64,
        lo_open: bool,
        hi: f64,
        unit: &'static str,
    ) -> Limit {
        Limit {
            what,
            lo,
            lo_open,
            hi,
            unit,
            whole: false,
        }
    }

    /// Whether `v` is inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        v.is_finite() && above && v <= self.hi && (!self.whole || v.fract() == 0.0)
    }

    /// `v`, named `name` in the error if it is outside.
    pub fn check(&self, name: &str, v: f64) -> Result<f64, OutOfRange> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(OutOfRange {
                name: name.to_string(),
                value: v,
                expected: self.to_string(),
            })
        }
    }

    /// A whole number `v`, named `name` in the error if it is outside.
    pub fn check_count(&self, name: &str, v: usize) -> Result<usize, OutOfRange> {
        self.check(name, v as f64).map(|_| v)
    }
}

fn number(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        // Whole numbers with thin spaces between thousands, as the docs write them.
        let digits = format!("{}", x.abs() as u64);
        let mut out = String::new();
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i) % 3 == 0 && digits.len() > 4 {
                out.push(' ');
            }
            out.push(c);
        }
        if x < 0.0 {
            format!("−{out}")
        } else {
            out
        }
    } else {
        format!("{x}")
    }
}

impl fmt::Display for Limit {
    /// "1 to 100 000", "more than 0 and at most 600 s", "0 to 100 %".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        if self.lo_open {
            write!(
                f,
                "more than {} and at most {}{unit}",
                number(self.lo),
                number(self.hi)
            )
        } else {
            write!(f, "{} to {}{unit}", number(self.lo), number(self.hi))
        }
    }
}

/// PSO iterations per primitive in one learning run.
pub const LEARN_ITERATIONS: Limit =
    Limit::count("learning iterations per primitive", 1.0, 100_000.0);
/// PSO swarm size (CMA-ES: its population, where 0 means its default 4 + ⌊3 ln n⌋).
pub const PARTICLES: Limit = Limit::count("PSO particles", 1.0, 10_000.0);
/// T_sim and T_prim: seconds simulated per fitness evaluation and per primitive of a plan.
pub const PRIMITIVE_SECONDS: Limit = Limit::real(
    "seconds per evaluation (T_sim) and per primitive (T_prim)",
    0.0,
    true,
    600.0,
    "s",
);
/// The fitness's accuracy bar: the hinge separation past which a run scores the worst value
/// (above the divergence bar's 10 mm it would never bind).
pub const MAX_HINGE_SEPARATION_MM: Limit =
    Limit::real("hinge separation bar of the fitness", 0.0, true, 10.0, "mm");
/// RRT iterations of one plan (the CoSMO RRT and the teaching planners).
pub const PLAN_ITERATIONS: Limit = Limit::count("RRT iterations per plan", 1.0, 100_000.0);
/// Chained expansions per RRT iteration.
pub const MAX_EXPANSIONS: Limit = Limit::count("chained expansions per RRT iteration", 1.0, 100.0);
/// Probability of sampling the goal (the differential-drive planner).
pub const GOAL_BIAS: Limit = Limit::real("goal bias", 0.0, false, 1.0, "");
/// A coverage threshold or margin, in percent (points).
pub const PERCENT: Limit = Limit::real("recovery threshold and margin", 0.0, false, 100.0, "%");
/// Re-learning rounds per recovery phase.
pub const ROUNDS: Limit = Limit::count("re-learning rounds per recovery phase", 0.0, 100.0);
/// Healthy plans a recovery's threshold comes from.
pub const HEALTHY_RUNS: Limit = Limit::count("healthy plans for a threshold", 1.0, 10_000.0);
/// Runs per case of an experiment (and its healthy runs).
pub const RUNS: Limit = Limit::count("experiment runs per case", 1.0, 10_000.0);
/// Shards an experiment may be split into (a cluster's job array is far smaller).
pub const SHARDS: Limit = Limit::count("experiment shards", 1.0, 100_000.0);
/// Seconds of one `simulate` run, and the time a failure starts.
pub const SIMULATE_SECONDS: Limit = Limit::real("seconds of a simulation", 0.0, false, 3600.0, "s");
/// Worker threads, per core of the machine.
pub const THREADS_PER_CORE: usize = 4;
/// The largest file cosmo reads (robots, maps, experiments, gait, plan and results files).
pub const INPUT_BYTES: usize = 256 << 20;
/// Dimensions of the optimiser benchmark.
pub const BENCH_DIM: Limit = Limit::count("optimiser benchmark dimensions", 1.0, 1000.0);
/// Seconds of simulated time between two replay frames.
pub const FRAME_SECONDS: Limit = Limit::real("seconds between replay frames", 0.0, true, 10.0, "s");
/// Ground friction of a route's walking world (the model's is 1).
pub const WORLD_FRICTION: Limit = Limit::real("friction of a route's world", 0.3, false, 2.0, "");
/// Factor on the servo gains of a route's walking world (the model's is 1).
pub const WORLD_SERVO_GAIN: Limit =
    Limit::real("servo gain factor of a route's world", 0.5, false, 1.5, "");
/// Standard deviation of the setpoint noise of a route's walking world.
pub const WORLD_NOISE: Limit =
    Limit::real("setpoint noise of a route's world", 0.0, false, 0.2, "rad");
/// Distances of a route: the goal's radius and the walk's tolerance off its planned path.
pub const ROUTE_DISTANCE: Limit = Limit::real(
    "goal radius and off-path tolerance of a route",
    0.0,
    true,
    50.0,
    "units",
);
/// Re-plans of one route.
pub const REPLANS: Limit = Limit::count("re-plans per route", 0.0, 1000.0);
/// Primitives one route may walk.
pub const ROUTE_PRIMITIVES: Limit = Limit::count("primitives walked per route", 1.0, 10_000.0);

/// Every limit above, as docs/limits.md lists them (name in the code, the limit).
pub const ALL: &[(&str, Limit)] = &[
    ("LEARN_ITERATIONS", LEARN_ITERATIONS),
    ("PARTICLES", PARTICLES),
    ("PRIMITIVE_SECONDS", PRIMITIVE_SECONDS),
    ("MAX_HINGE_SEPARATION_MM", MAX_HINGE_SEPARATION_MM),
    ("PLAN_ITERATIONS", PLAN_ITERATIONS),
    ("MAX_EXPANSIONS", MAX_EXPANSIONS),
    ("GOAL_BIAS", GOAL_BIAS),
    ("PERCENT", PERCENT),
    ("ROUNDS", ROUNDS),
    ("HEALTHY_RUNS", HEALTHY_RUNS),
    ("RUNS", RUNS),
    ("SHARDS", SHARDS),
    ("SIMULATE_SECONDS", SIMULATE_SECONDS),
    ("BENCH_DIM", BENCH_DIM),
    ("FRAME_SECONDS", FRAME_SECONDS),
    ("WORLD_FRICTION", WORLD_FRICTION),
    ("WORLD_SERVO_GAIN", WORLD_SERVO_GAIN),
    ("WORLD_NOISE", WORLD_NOISE),
    ("ROUTE_DISTANCE", ROUTE_DISTANCE),
    ("REPLANS", REPLANS),
    ("ROUTE_PRIMITIVES", ROUTE_PRIMITIVES),
];

/// The physics' ranges ([`crate::sim::SimParams::validate`]): field, range in words.
pub const PHYSICS: &[(&str, &str)] = &[
    ("dt_s", "0.0001 to 0.05 s"),
    ("solver_iterations", "1 to 100"),
    ("pgs_iterations", "1 to 100"),
    ("stabilization_iterations", "0 to 100"),
    ("length_unit_m", "0.001 to 1000 m"),
    ("contact_prediction_m", "0 to 1 m"),
    ("contact_natural_frequency_hz", "more than 0 Hz"),
    ("ground_contact_natural_frequency_hz", "more than 0 Hz"),
    ("friction", "0 or more"),
    ("gravity_m_s2", "more than 0 m/s²"),
    ("servo.max_speed_rad_s", "more than 0 rad/s"),
    ("servo.max_torque_nm", "more than 0 N·m"),
    ("servo.stiffness_nm_per_rad", "0 or more N·m/rad"),
    ("servo.damping_nms_per_rad", "0 or more N·m·s/rad"),
    ("divergence.max_distance_m", "more than 0 m"),
    ("divergence.max_speed_m_s", "more than 0 m/s"),
    ("divergence.max_hinge_separation_m", "more than 0 m"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_check_and_say_their_range() {
        assert_eq!(PLAN_ITERATIONS.to_string(), "1 to 100 000");
        assert_eq!(
            PRIMITIVE_SECONDS.to_string(),
            "more than 0 and at most 600 s"
        );
        assert_eq!(PERCENT.to_string(), "0 to 100 %");
        assert!(PLAN_ITERATIONS.contains(1.0) && PLAN_ITERATIONS.contains(100_000.0));
        assert!(!PLAN_ITERATIONS.contains(0.0) && !PLAN_ITERATIONS.contains(2.5));
        assert!(!PRIMITIVE_SECONDS.contains(0.0) && PRIMITIVE_SECONDS.contains(600.0));
        for bad in [f64::NAN, f64::INFINITY, -1.0] {
            assert!(!PERCENT.contains(bad), "{bad}");
        }
        let e = RUNS.check_count("--runs", 0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--runs = 0 is out of range: expected 1 to 10 000"
        );
    }
}
