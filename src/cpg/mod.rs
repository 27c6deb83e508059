//! Controllers that turn time into desired hinge angles: the sine CPG of E2.1, gait vectors
//! (E3.2), motion primitives and gait files (method §4).
//!
//! A controller knows nothing of the physics engine: [`crate::sim`] asks it for targets each
//! step through the [`Controller`] trait, so a second CPG (the coupled Hopf oscillators of
//! E2.6) can sit beside [`SineCpg`] later.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::fmt;

/// Bounds of the amplitude A_i and offset B_i, in radians (method §4).
pub const AMPLITUDE_BOUNDS: (f64, f64) = (-FRAC_PI_4, FRAC_PI_4);
/// Bounds of the frequency ω_i, in hertz (method §4).
pub const FREQUENCY_BOUNDS_HZ: (f64, f64) = (0.3, 0.7);
/// Bounds of the phase φ_i, in radians (method §4).
pub const PHASE_BOUNDS: (f64, f64) = (-PI, PI);
/// The hinge's mechanical range, in radians; desired angles are clamped to it (method §2).
pub const HINGE_RANGE: (f64, f64) = (-FRAC_PI_2, FRAC_PI_2);
/// Parameters per module in a gait vector: (A, ω, φ, B) (E3.2).
pub const PARAMS_PER_MODULE: usize = 4;

/// The lower and upper bound of every entry of a gait vector for `modules` modules, in the
/// layout of E3.2. Optimisers clamp to these.
pub fn gait_bounds(modules: usize) -> (Vec<f64>, Vec<f64>) {
    let lo = [
        AMPLITUDE_BOUNDS.0,
        FREQUENCY_BOUNDS_HZ.0,
        PHASE_BOUNDS.0,
        AMPLITUDE_BOUNDS.0,
    ];
    let hi = [
        AMPLITUDE_BOUNDS.1,
        FREQUENCY_BOUNDS_HZ.1,
        PHASE_BOUNDS.1,
        AMPLITUDE_BOUNDS.1,
    ];
    (lo.repeat(modules), hi.repeat(modules))
}

/// A controller: a stateful source of desired hinge angles (Revolve2's "brain instance").
pub trait Controller {
    /// Write the desired angle of every hinge (radians, clamped to [`HINGE_RANGE`]) at time
    /// `t_s` (seconds since the controller started) into `out`, one entry per module.
    fn targets(&mut self, t_s: f64, out: &mut [f64]);
}

/// What is wrong with a gait.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The vector does not have 4 entries per module.
    #[error("gait has {found} parameters but the robot's {modules} modules need {expected} (4 per module: A, ω, φ, B)")]
    WrongLength {
        /// Entries found.
        found: usize,
        /// Modules of the robot.
        modules: usize,
        /// Entries expected.
        expected: usize,
    },
    /// An entry is outside its bound or not finite.
    #[error("gait parameter {index} ({name} of module {module}) is {value}, outside [{lo}, {hi}]")]
    OutOfBounds {
        /// Index in the vector.
        index: usize,
        /// Module it belongs to.
        module: usize,
        /// "A", "ω", "φ" or "B".
        name: &'static str,
        /// The value.
        value: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A gait file has no gait for the primitive asked for.
    #[error("gait file has no '{0}' primitive")]
    MissingPrimitive(Primitive),
}

/// A gait: the 4n-vector (A_1, ω_1, φ_1, B_1, …) of E3.2, validated against the bounds of
/// method §4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Gait(Vec<f64>);

impl Gait {
    /// Validate a gait vector for a robot of `modules` modules.
    pub fn new(params: Vec<f64>, modules: usize) -> Result<Gait, GaitError> {
        let expected = modules * PARAMS_PER_MODULE;
        if params.len() != expected {
            return Err(GaitError::WrongLength {
                found: params.len(),
                modules,
                expected,
            });
        }
        let (lo, hi) = gait_bounds(modules);
        const NAMES: [&str; 4] = ["A", "ω", "φ", "B"];
        for (i, &v) in params.iter().enumerate() {
            // A tiny tolerance so a gait written out and read back in decimal is accepted.
            let tol = 1e-9;
            if !v.is_finite() || v < lo[i] - tol || v > hi[i] + tol {
                return Err(GaitError::OutOfBounds {
                    index: i,
                    module: i / PARAMS_PER_MODULE,
                    name: NAMES[i % PARAMS_PER_MODULE],
                    value: v,
                    lo: lo[i],
                    hi: hi[i],
                });
            }
        }
        Ok(Gait(params))
    }

    /// The default travelling-wave gait: every hinge swings with amplitude 0.5 rad at 0.5 Hz,
    /// no offset, with a phase lag of π/2 per unit of distance against the walking direction
    /// (x for forward, y for left; mirrored for backward and right): φ_i = −π/2 · d_i, d_i the
    /// module's coordinate along the direction. The wave of bending this makes carries the
    /// cross 3 units forward in 15 s (method §4 leaves the default open).
    pub fn travelling_wave(robot: &crate::robot::Robot, primitive: Primitive) -> Gait {
        let mut p = Vec::with_capacity(robot.len() * PARAMS_PER_MODULE);
        for m in &robot.modules {
            let along = match primitive {
                Primitive::Forward => f64::from(m.cell.x),
                Primitive::Backward => -f64::from(m.cell.x),
                Primitive::Left => f64::from(m.cell.y),
                Primitive::Right => -f64::from(m.cell.y),
            };
            // Wrap into [−π, π] so the gait stays within the phase bounds.
            let phase = libm::remainder(-along * FRAC_PI_2, 2.0 * PI);
            p.extend_from_slice(&[0.5, 0.5, phase, 0.0]);
        }
        Gait(p)
    }

    /// The parameter vector.
    pub fn params(&self) -> &[f64] {
        &self.0
    }

    /// Number of modules the gait drives.
    pub fn modules(&self) -> usize {
        self.0.len() / PARAMS_PER_MODULE
    }
}

/// The sine CPG of E2.1: u_i(t) = A_i · sin(2π·ω_i·t + φ_i) + B_i, clamped to the hinge range.
#[derive(Debug, Clone, PartialEq)]
pub struct SineCpg {
    gait: Gait,
}

impl SineCpg {
    /// A CPG running `gait`.
    pub fn new(gait: Gait) -> SineCpg {
        SineCpg { gait }
    }

    /// The gait it runs.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }
}

impl Controller for SineCpg {
    fn targets(&mut self, t_s: f64, out: &mut [f64]) {
        for (o, p) in out
            .iter_mut()
            .zip(self.gait.0.chunks_exact(PARAMS_PER_MODULE))
        {
            let (a, w, phi, b) = (p[0], p[1], p[2], p[3]);
            // libm, not std: std's sin is the platform's and may differ in the last bit
            // between native and wasm (method §10).
            let u = a * libm::sin(2.0 * PI * w * t_s + phi) + b;
            *o = u.clamp(HINGE_RANGE.0, HINGE_RANGE.1);
        }
    }
}

/// A motion primitive: a gait learned for one direction (method §1, §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Primitive {
    /// +x.
    Forward,
    /// −x.
    Backward,
    /// +y.
    Left,
    /// −y.
    Right,
}

impl Primitive {
    /// All four, in the thesis's order.
    pub const ALL: [Primitive; 4] = [
        Primitive::Forward,
        Primitive::Backward,
        Primitive::Left,
        Primitive::Right,
    ];

    /// The primitives of a robot: line-shaped robots have forward and backward only.
    pub fn for_robot(robot: &crate::robot::Robot) -> &'static [Primitive] {
        if robot.is_line() {
            &Self::ALL[..2]
        } else {
            &Self::ALL
        }
    }

    /// The signed displacement along this primitive's direction (A3: a·(x_k(end) − x_k(start))),
    /// from a displacement (dx, dy).
    pub fn progress(self, displacement: [f64; 2]) -> f64 {
        match self {
            Primitive::Forward => displacement[0],
            Primitive::Backward => -displacement[0],
            Primitive::Left => displacement[1],
            Primitive::Right => -displacement[1],
        }
    }

    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::Forward => "forward",
            Primitive::Backward => "backward",
            Primitive::Left => "left",
            Primitive::Right => "right",
        }
    }
}

impl fmt::Display for Primitive {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Read from its name as a string (not as a serde enum), so errors in a gait file's
/// `primitives` map name the key (`primitives.forward.params[0]`, not `primitives.?...`).
impl<'de> Deserialize<'de> for Primitive {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

impl std::str::FromStr for Primitive {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Primitive::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!("unknown primitive '{s}' (expected forward, backward, left or right)")
            })
    }
}

/// The best and mean fitness of one optimiser iteration (units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryPoint {
    /// Best fitness found so far.
    pub best: f64,
    /// Mean fitness of the iteration's batch (diverged runs at their worst score).
    pub mean: f64,
}

/// One primitive's entry in a gait file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrimitiveGait {
    /// The gait vector (E3.2).
    pub params: Vec<f64>,
    /// Its fitness (A3, units), when it was learned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitness: Option<f64>,
    /// Fitness evaluations spent learning it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub evaluations: u64,
    /// How many of those diverged (and scored the worst value).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub diverged: u64,
    /// How many ran without diverging but let a hinge separate past the accuracy bar (and
    /// scored the worst value too).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub inaccurate: u64,
    /// Evaluations the convergence guard rejected: their progress did not hold at one of its
    /// physics (the reference, then half its step; scored the worst value too).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unconverged: u64,
    /// Re-simulations the guard ran at its physics, all of them (beside `evaluations`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub checks: u64,
    /// The convergence history, one point per iteration.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub history: Vec<HistoryPoint>,
}

impl PrimitiveGait {
    /// A gait that was not learned (no fitness, no record): a default wave, a carried-over one.
    pub fn unlearned(params: Vec<f64>) -> PrimitiveGait {
        PrimitiveGait {
            params,
            fitness: None,
            evaluations: 0,
            diverged: 0,
            inaccurate: 0,
            unconverged: 0,
            checks: 0,
            history: Vec::new(),
        }
    }
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// How a gait file was learned: everything needed to learn it again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningRecord {
    /// The optimiser ("pso").
    pub optimizer: String,
    /// Its parameters, as the optimiser serialises them.
    pub settings: serde_json::Value,
    /// Iterations per primitive.
    pub iterations: usize,
    /// The seed; primitive k (in the order forward, backward, left, right) uses seed + k.
    pub seed: u64,
    /// Simulated seconds per evaluation (T_sim of A3).
    pub seconds: f64,
    /// Simulation step, in seconds, and solver iterations: gaits are learned for one physics.
    pub dt_s: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// The whole physics the gaits were learned with, as `sim::SimParams` serialises (absent
    /// in files learned before it was recorded: then `dt_s` and `solver_iterations` over the
    /// defaults of the time). Kept as JSON here so gait files know nothing of the simulator;
    /// `learn::recorded_physics` reads it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<serde_json::Value>,
    /// The convergence guard the learning ran with (`learn::Guard`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard: Option<serde_json::Value>,
    /// The accuracy bar of the fitness: a run whose hinges separate further (metres) scores
    /// the worst value. Absent in files learned before the bar was part of the fitness.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_hinge_separation_m: Option<f64>,
    /// The gait file it was warm-started from, if any (its robot name and primitives).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<String>,
}

/// A gait file: per primitive, a gait for one robot; learned files also say how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitFile {
    /// The robot's name.
    pub robot: String,
    /// The broken modules the gaits were learned for, as "3:fix,5:free" (empty: healthy).
    #[serde(default)]
    pub failures: String,
    /// How the gaits were learned, when they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning: Option<LearningRecord>,
    /// The gait of each primitive.
    pub primitives: BTreeMap<Primitive, PrimitiveGait>,
}

impl GaitFile {
    /// Read a gait file strictly (`file` names it in errors): no unknown field, every number
    /// finite and in range, at least one primitive, each gait 4 numbers per module. Errors name
    /// the file and the JSON path. Whether it fits a robot is [`GaitFile::check_for`]'s.
    pub fn from_json(text: &str, file: &str) -> Result<GaitFile, crate::json::JsonError> {
        let g: GaitFile = crate::json::read(text, file)?;
        g.validate(file)?;
        Ok(g)
    }

    /// Read a gait file for `robot`: [`GaitFile::from_json`], then [`GaitFile::check_for`].
    pub fn read_for(
        text: &str,
        file: &str,
        robot: &crate::robot::Robot,
    ) -> Result<GaitFile, crate::json::JsonError> {
        let g = GaitFile::from_json(text, file)?;
        g.check_for(robot, file)?;
        Ok(g)
    }

    /// What the gaits play, as 16 hex digits: FNV-1a ([`crate::fnv`]) over the robot's name,
    /// the failures and each primitive with its gait vector, bit for bit. Results files carry
    /// it to say which gaits they ran with, so that a shard resumed or merged with other gaits
    /// is refused; how the gaits were learned and what they scored do not enter it.
    pub fn fingerprint(&self) -> String {
        let mut h = crate::fnv::Fnv::new();
        for text in [&self.robot, &self.failures] {
            h.write(text.as_bytes());
            h.write(&[0]);
        }
        for (p, g) in &self.primitives {
            h.write(p.to_string().as_bytes());
            h.write(&[0]);
            h.write_f64s(&g.params);
        }
        format!("{:016x}", h.value())
    }

    /// Check the numbers of a gait file read from JSON (see [`GaitFile::from_json`]).
    pub fn validate(&self, file: &str) -> Result<(), crate::json::JsonError> {
        use crate::json::{finite, JsonError};
        if self.robot.trim().is_empty() {
            return Err(JsonError::at(
                file,
                "robot",
                "empty, expected the robot's name",
            ));
        }
        if self.primitives.is_empty() {
            return Err(JsonError::at(
                file,
                "primitives",
                "no primitive, expected at least one of forward, backward, left, right",
            ));
        }
        for (p, g) in &self.primitives {
            let at = |what: &str| format!("primitives.{p}.{what}");
            if g.params.is_empty() || g.params.len() % 4 != 0 {
                return Err(JsonError::at(
                    file,
                    at("params"),
                    format!(
                        "{} numbers, expected 4 per module (A, ω, φ, B)",
                        g.params.len()
                    ),
                ));
            }
            for (i, &x) in g.params.iter().enumerate() {
                finite(x, file, &at(&format!("params[{i}]")))?;
            }
            if let Some(f) = g.fitness {
                finite(f, file, &at("fitness"))?;
            }
            for (i, h) in g.history.iter().enumerate() {
                finite(h.best, file, &at(&format!("history[{i}].best")))?;
                finite(h.mean, file, &at(&format!("history[{i}].mean")))?;
            }
        }
        if let Some(l) = &self.learning {
            if !(l.seconds > 0.0 && l.seconds <= 600.0) {
                return Err(JsonError::at(
                    file,
                    "learning.seconds",
                    format!("{}, expected more than 0 and at most 600 s", l.seconds),
                ));
            }
            if let Some(m) = l.max_hinge_separation_m {
                if !(m.is_finite() && m >= 0.0) {
                    return Err(JsonError::at(
                        file,
                        "learning.max_hinge_separation_m",
                        format!("{m}, expected a distance of at least 0 m"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Check that the gaits drive `robot`: the file's robot is its name, its failures name
    /// its modules, and every gait has the robot's length within the CPG's bounds. Errors name
    /// the file and the JSON path.
    pub fn check_for(
        &self,
        robot: &crate::robot::Robot,
        file: &str,
    ) -> Result<(), crate::json::JsonError> {
        use crate::json::JsonError;
        if self.robot != robot.name {
            return Err(JsonError::at(
                file,
                "robot",
                format!(
                    "'{}', but the gaits are to drive the robot '{}' (a gait file drives the \
                     robot it was learned for)",
                    self.robot, robot.name
                ),
            ));
        }
        if let Err(e) = crate::failure::FailureSet::parse(&self.failures, robot) {
            return Err(JsonError::at(file, "failures", e.to_string()));
        }
        for (p, g) in &self.primitives {
            if let Err(e) = Gait::new(g.params.clone(), robot.len()) {
                return Err(JsonError::at(
                    file,
                    format!("primitives.{p}.params"),
                    e.to_string(),
                ));
            }
        }
        Ok(())
    }

    /// The validated gait of a primitive for a robot of `modules` modules.
    pub fn gait(&self, primitive: Primitive, modules: usize) -> Result<Gait, GaitError> {
        let p = self
            .primitives
            .get(&primitive)
            .ok_or(GaitError::MissingPrimitive(primitive))?;
        Gait::new(p.params.clone(), modules)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_cpg_follows_e2_1_and_clamps() {
        let g = Gait::new(vec![0.5, 0.5, 0.0, 0.25, 0.785, 0.3, 1.0, 0.785], 2).unwrap();
        let mut cpg = SineCpg::new(g);
        let mut out = [0.0; 2];
        cpg.targets(0.5, &mut out);
        // 0.5·sin(2π·0.5·0.5) + 0.25 = 0.75
        assert!((out[0] - 0.75).abs() < 1e-12);
        // 0.785·sin(…) + 0.785 can exceed π/2: clamped.
        for t in 0..100 {
            cpg.targets(f64::from(t) * 0.1, &mut out);
            assert!(out[1] <= FRAC_PI_2 && out[1] >= -FRAC_PI_2);
        }
    }

    #[test]
    fn gait_validation_names_the_parameter() {
        let e = Gait::new(vec![0.5, 0.9, 0.0, 0.0], 1).unwrap_err();
        assert!(
            matches!(
                e,
                GaitError::OutOfBounds {
                    index: 1,
                    name: "ω",
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(
            Gait::new(vec![0.0; 3], 1),
            Err(GaitError::WrongLength { expected: 4, .. })
        ));
        assert!(Gait::new(vec![f64::NAN, 0.5, 0.0, 0.0], 1).is_err());
    }

    #[test]
    fn default_wave_is_within_bounds() {
        let r = crate::robot::builtin("lizard").unwrap().unwrap();
        for p in Primitive::ALL {
            let g = Gait::travelling_wave(&r, p);
            assert!(Gait::new(g.params().to_vec(), r.len()).is_ok());
        }
    }

    #[test]
    fn gait_file_round_trips() {
        let text =
            r#"{"robot":"x","primitives":{"forward":{"params":[0.1,0.5,0,0],"fitness":1.5}}}"#;
        let f = GaitFile::from_json(text, "t").unwrap();
        assert_eq!(f.gait(Primitive::Forward, 1).unwrap().params()[0], 0.1);
        assert!(matches!(
            f.gait(Primitive::Left, 1),
            Err(GaitError::MissingPrimitive(Primitive::Left))
        ));
        let back = GaitFile::from_json(&serde_json::to_string(&f).unwrap(), "t").unwrap();
        assert_eq!(back, f);
        // Floats survive the round trip bit for bit.
        let mut g = f.clone();
        g.primitives.get_mut(&Primitive::Forward).unwrap().fitness = Some(0.1 + 0.2);
        let back = GaitFile::from_json(&serde_json::to_string(&g).unwrap(), "t").unwrap();
        assert_eq!(
            back.primitives[&Primitive::Forward]
                .fitness
                .map(f64::to_bits),
            Some((0.1f64 + 0.2).to_bits())
        );
    }

    #[test]
    fn a_fingerprint_names_what_the_gaits_play() {
        let text =
            r#"{"robot":"x","primitives":{"forward":{"params":[0.1,0.5,0,0],"fitness":1.5}}}"#;
        let f = GaitFile::from_json(text, "t").unwrap();
        assert_eq!(f.fingerprint().len(), 16);
        // The score does not enter it...
        let mut scored = f.clone();
        scored
            .primitives
            .get_mut(&Primitive::Forward)
            .unwrap()
            .fitness = Some(9.0);
        assert_eq!(scored.fingerprint(), f.fingerprint());
        // ... the gait does, to the last bit, and so do the failures and the primitive.
        let mut nudged = f.clone();
        let p = &mut nudged
            .primitives
            .get_mut(&Primitive::Forward)
            .unwrap()
            .params[1];
        *p = f64::from_bits(p.to_bits() + 1);
        let mut broken = f.clone();
        broken.failures = "0:fix".into();
        let mut moved = f.clone();
        let g = moved.primitives.remove(&Primitive::Forward).unwrap();
        moved.primitives.insert(Primitive::Left, g);
        for other in [nudged, broken, moved] {
            assert_ne!(other.fingerprint(), f.fingerprint());
        }
    }
}
