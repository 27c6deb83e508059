//! Tunables of the simulation, each with its documented default (chosen by measurement: see
//! README.md, "Step size and solver iterations").

use super::BuildError;
use std::f64::consts::PI;

/// The hinge servo (method §2): a position servo tracking the desired angle within a speed and a
/// torque limit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoParams {
    /// Fastest the setpoint may move, in rad/s. Default 2π/3 rad/s, the module's maximal
    /// hinge speed (method §2).
    pub max_speed_rad_s: f64,
    /// Largest torque the motor gives, in N·m. Default 5 N·m: it lifts a two-module arm
    /// (2.5 kg at 0.16 m needs 3.9 N·m) with some margin, and it is the limit of the MuJoCo
    /// reference model.
    pub max_torque_nm: f64,
    /// Proportional gain, in N·m/rad. Default 40 N·m/rad: the motor reaches its torque limit at
    /// 0.125 rad of error. Measured tracking with the default gaits: 0.05–0.21 rad RMS over the
    /// shipped robots; on an early cross model, gains of 100, 300 and 1000 only lowered the RMS
    /// error from 0.14 to 0.12, 0.09 and 0.08 rad, as the torque limit dominates.
    pub stiffness_nm_per_rad: f64,
    /// Derivative gain, in N·m·s/rad. Default 1.0 N·m·s/rad: damps the hinge without slowing
    /// its tracking of the speed-limited setpoint.
    pub damping_nms_per_rad: f64,
}

impl Default for ServoParams {
    fn default() -> Self {
        ServoParams {
            max_speed_rad_s: 2.0 * PI / 3.0,
            max_torque_nm: 5.0,
            stiffness_nm_per_rad: 40.0,
            damping_nms_per_rad: 1.0,
        }
    }
}

/// When a simulation counts as diverged (method §5: NaN, a body far away, a torn joint).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DivergenceParams {
    /// A body farther than this from the origin horizontally, in metres. Default 100 m: ten
    /// times the planning area's half-width (50 units = 5.25 m), so no real gait reaches it.
    pub max_distance_m: f64,
    /// A body faster than this, in m/s. Default 20 m/s: a module's hinge tip moves at most
    /// 2π/3 rad/s × 0.16 m ≈ 0.35 m/s; twenty metres a second is an explosion.
    pub max_speed_m_s: f64,
    /// A hinge whose two anchors drift apart by more than this is torn, in metres. Default
    /// 10 mm, ten times the accuracy bar of 1 mm that a healthy run keeps.
    pub max_hinge_separation_m: f64,
}

impl Default for DivergenceParams {
    fn default() -> Self {
        DivergenceParams {
            max_distance_m: 100.0,
            max_speed_m_s: 20.0,
            max_hinge_separation_m: 0.010,
        }
    }
}

/// Everything that sets how a robot is simulated.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Time step, in seconds. Default 1/200 s: with 11 solver iterations and 3 PGS passes, the
    /// cheapest setting of the convergence study (docs/physics.md) at which every shipped
    /// robot's default wave and at least 95 % of random gaits are within max(0.3 units, 10 %)
    /// of [`Self::reference`], hinges within 1 mm. At 1/60 s falling modules sink 15–30 mm
    /// into the ground and sideways waves keep an error no number of passes removes.
    pub dt_s: f64,
    /// Solver iterations (rapier's substeps) per step. Default 11: see [`Self::dt_s`] (10 left
    /// the s-shape's forward wave out of the band).
    pub solver_iterations: usize,
    /// Inner Gauss-Seidel passes per solver iteration. Default 3: see [`Self::dt_s`] (rapier's
    /// own default, 1, leaves the contact and friction solve unconverged; 2 left the s-shape's
    /// forward wave out of the band).
    pub pgs_iterations: usize,
    /// Stabilisation (position-correction) passes per solver iteration. Default 1 (rapier's;
    /// 0 left the s-shape's forward wave out of the band).
    pub stabilization_iterations: usize,
    /// Warm-start joint impulses from the previous step. Default false (rapier's): on the
    /// accuracy matrix warm starting changed no worst case (0.815 mm either way) and cost 6 %
    /// more instructions.
    pub warmstart_joints: bool,
    /// rapier's length unit, in metres: its slop, prediction distance and contact-recycling
    /// tolerances scale with it. Default 1 m (rapier's): one module (0.105 m) was measured to
    /// gain nothing (cross at the default step: hinges 0.69 vs 0.68 mm, penetration 0.93 vs
    /// 0.92 mm).
    pub length_unit_m: f64,
    /// How far ahead of touching rapier starts generating (speculative) contacts, in metres.
    /// Default 1 cm: 1 mm let falling arms sink up to 8 mm into the ground before their
    /// contacts appeared; rapier's 2 cm holds the same accuracy at 5 % more instructions than
    /// 1 cm (README.md).
    pub contact_prediction_m: f64,
    /// Whether rapier may keep a contact pair's old points while the pair has moved less than
    /// 5 cm (times the length unit) since its last full contact update ("contact recycling").
    /// Default true (rapier's).
    #[serde(default = "default_true")]
    pub contact_recycling: bool,
    /// Natural frequency of the contacts between modules, in Hz: the stiffness of rapier's soft
    /// contact constraint (damping ratio 10). Default 30 Hz (rapier's).
    #[serde(default = "default_contact_hz")]
    pub contact_natural_frequency_hz: f64,
    /// Natural frequency of the contacts with the ground, in Hz. Default 60 Hz (rapier's, twice
    /// the dynamic one: bodies held firmly against fixed ones).
    #[serde(default = "default_ground_contact_hz")]
    pub ground_contact_natural_frequency_hz: f64,
    /// Friction coefficient of module and ground surfaces (method §1: about 1). Default 1.0.
    pub friction: f64,
    /// Gravity along −z, in m/s². Default 9.81 (method §1).
    pub gravity_m_s2: f64,
    /// The hinge servo.
    pub servo: ServoParams,
    /// When a run counts as diverged.
    pub divergence: DivergenceParams,
    /// Measure the deepest ground penetration every step (costs a pass over the ground's
    /// contacts). Default false: fitness evaluations do not need it.
    pub track_penetration: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            dt_s: 1.0 / 200.0,
            solver_iterations: 11,
            pgs_iterations: 3,
            stabilization_iterations: 1,
            length_unit_m: 1.0,
            contact_prediction_m: 0.01,
            warmstart_joints: false,
            contact_recycling: true,
            contact_natural_frequency_hz: 30.0,
            ground_contact_natural_frequency_hz: 60.0,
            friction: 1.0,
            gravity_m_s2: 9.81,
            servo: ServoParams::default(),
            divergence: DivergenceParams::default(),
            track_penetration: false,
        }
    }
}

fn default_true() -> bool {
    true
}

fn default_contact_hz() -> f64 {
    30.0
}

fn default_ground_contact_hz() -> f64 {
    60.0
}

/// The finest step a simulation takes, in seconds (1/10 000 s): twelve times finer than the
/// finest step measured (1/800 s, docs/physics.md), and already 150 000 steps for one 15 s
/// evaluation; a smaller step only makes a run that never ends in practice.
pub const MIN_DT_S: f64 = 1e-4;

impl SimParams {
    /// The reference physics of the convergence study (docs/physics.md): dt = 1/240 s, 20
    /// solver iterations, 4 inner PGS passes, the rest as the default. Halving its step again
    /// changes progress by a median 0.02 units (99 of 100 runs within max(0.3 units, 10 %)); it
    /// costs about 2.8 evaluations at the default, so it checks results (the learning guard,
    /// the convergence study) rather than producing them.
    pub fn reference() -> SimParams {
        SimParams {
            dt_s: 1.0 / 240.0,
            solver_iterations: 20,
            pgs_iterations: 4,
            stabilization_iterations: 1,
            ..SimParams::default()
        }
    }

    /// The default from the convergence study to the speed study (1/200 s, 12 solver
    /// iterations, 4 PGS passes; docs/physics.md): the shipped gaits and results were made
    /// there, and their files record it. About 1.2 times the cost of today's default.
    pub fn converged_default_before_speed_study() -> SimParams {
        SimParams {
            dt_s: 1.0 / 200.0,
            solver_iterations: 12,
            pgs_iterations: 4,
            stabilization_iterations: 1,
            ..SimParams::default()
        }
    }

    /// The reference at half its step (1/480 s, 20 solver iterations, 4 PGS passes): the
    /// guard's second check. A gait whose outcome hangs on the timing of one contact (a tip-over,
    /// a slip) can agree with the reference by chance and still flip at another step; the
    /// shipped s-shape's forward of the first re-learning made 4.74 units at the reference and
    /// 1.93 here. About twice the reference's cost.
    pub fn reference_half_step() -> SimParams {
        SimParams {
            dt_s: 1.0 / 480.0,
            ..SimParams::reference()
        }
    }

    /// The physics of a file that records only its step and solver iterations (gait files,
    /// plans and results written before the whole physics was recorded): the other values are
    /// the defaults of that time, 1 PGS pass and 1 stabilisation pass (pgs_iterations was not
    /// settable then outside `simulate` and `bench`).
    pub fn recorded_before_physics(dt_s: f64, solver_iterations: usize) -> SimParams {
        SimParams {
            dt_s,
            solver_iterations,
            pgs_iterations: 1,
            stabilization_iterations: 1,
            ..SimParams::default()
        }
    }

    /// Check every value is in its range, once, so the step loop cannot fail on them.
    pub fn validate(&self) -> Result<(), BuildError> {
        let check = |name: &'static str, value: f64, ok: bool, expected: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(BuildError::InvalidParam {
                    name,
                    value,
                    expected,
                })
            }
        };
        check(
            "dt_s",
            self.dt_s,
            (MIN_DT_S..=0.05).contains(&self.dt_s),
            "a step in [0.0001, 0.05] s",
        )?;
        check(
            "solver_iterations",
            self.solver_iterations as f64,
            (1..=100).contains(&self.solver_iterations),
            "1 to 100 iterations",
        )?;
        check(
            "pgs_iterations",
            self.pgs_iterations as f64,
            (1..=100).contains(&self.pgs_iterations),
            "1 to 100 iterations",
        )?;
        check(
            "stabilization_iterations",
            self.stabilization_iterations as f64,
            self.stabilization_iterations <= 100,
            "0 to 100 iterations",
        )?;
        check(
            "length_unit_m",
            self.length_unit_m,
            (1e-3..=1e3).contains(&self.length_unit_m),
            "a length in [0.001, 1000] m",
        )?;
        check(
            "contact_prediction_m",
            self.contact_prediction_m,
            (0.0..=1.0).contains(&self.contact_prediction_m),
            "a distance in [0, 1] m",
        )?;
        check(
            "contact_natural_frequency_hz",
            self.contact_natural_frequency_hz,
            self.contact_natural_frequency_hz > 0.0,
            "a frequency > 0 Hz",
        )?;
        check(
            "ground_contact_natural_frequency_hz",
            self.ground_contact_natural_frequency_hz,
            self.ground_contact_natural_frequency_hz > 0.0,
            "a frequency > 0 Hz",
        )?;
        check(
            "friction",
            self.friction,
            self.friction >= 0.0,
            "a coefficient ≥ 0",
        )?;
        check(
            "gravity_m_s2",
            self.gravity_m_s2,
            self.gravity_m_s2 > 0.0,
            "an acceleration > 0 m/s² (along −z)",
        )?;
        let s = &self.servo;
        check(
            "servo.max_speed_rad_s",
            s.max_speed_rad_s,
            s.max_speed_rad_s > 0.0,
            "a speed > 0",
        )?;
        check(
            "servo.max_torque_nm",
            s.max_torque_nm,
            s.max_torque_nm > 0.0,
            "a torque > 0 (a hinge without a motor is a free-joint failure)",
        )?;
        check(
            "servo.stiffness_nm_per_rad",
            s.stiffness_nm_per_rad,
            s.stiffness_nm_per_rad >= 0.0,
            "a gain ≥ 0",
        )?;
        check(
            "servo.damping_nms_per_rad",
            s.damping_nms_per_rad,
            s.damping_nms_per_rad >= 0.0,
            "a gain ≥ 0",
        )?;
        let d = &self.divergence;
        check(
            "divergence.max_distance_m",
            d.max_distance_m,
            d.max_distance_m > 0.0,
            "a distance > 0",
        )?;
        check(
            "divergence.max_speed_m_s",
            d.max_speed_m_s,
            d.max_speed_m_s > 0.0,
            "a speed > 0",
        )?;
        check(
            "divergence.max_hinge_separation_m",
            d.max_hinge_separation_m,
            d.max_hinge_separation_m > 0.0,
            "a distance > 0",
        )?;
        Ok(())
    }
}
