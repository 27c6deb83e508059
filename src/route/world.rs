//! The world a route is walked in, which need not be the planner's model of it (method §11.2):
//! another ground friction, servos of another gain, and a seeded perturbation of every servo's
//! setpoint. A walk in the model itself would replay the plan exactly; routes are about the
//! difference.

use crate::cpg::Controller;
use crate::limits::{Limit, OutOfRange, WORLD_FRICTION, WORLD_NOISE, WORLD_SERVO_GAIN};
use crate::sim::SimParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How the walking world differs from the model. Default: not at all.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Ground and module friction coefficient (the model's is 1). Range [`WORLD_FRICTION`].
    pub friction: f64,
    /// Factor on every servo's stiffness and damping (the model's is 1). Range
    /// [`WORLD_SERVO_GAIN`].
    pub servo_gain: f64,
    /// Standard deviation (rad) of the seeded offset added to every hinge's target; each
    /// hinge's offset is drawn uniform on [−√3·σ, √3·σ] and held for [`NOISE_HOLD_S`]. Range
    /// [`WORLD_NOISE`].
    pub noise_rad: f64,
}

/// Seconds each setpoint offset of the world's noise is held before the next is drawn: slow
/// enough for the servo (2.1 rad/s) to follow, as a disturbance rather than a jitter.
pub const NOISE_HOLD_S: f64 = 0.1;

impl Default for World {
    fn default() -> Self {
        World {
            friction: 1.0,
            servo_gain: 1.0,
            noise_rad: 0.0,
        }
    }
}

/// Why a world's text is not a world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A part is not `name=value`.
    #[error("world: `{0}` is not name=value (friction=0.8,servo-gain=0.9,noise=0.02)")]
    Malformed(String),
    /// A name it does not know.
    #[error("world: unknown setting `{0}` (friction, servo-gain, noise)")]
    Unknown(String),
    /// A value that is not a number.
    #[error("world: {name} = `{value}` is not a number")]
    NotANumber {
        /// The setting.
        name: String,
        /// What was given.
        value: String,
    },
    /// A value outside its range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
}

impl World {
    /// `friction=0.8,servo-gain=0.9,noise=0.02`, any of them, any order; "" is the model.
    pub fn parse(text: &str) -> Result<World, WorldError> {
        let mut w = World::default();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (name, value) = part
                .split_once('=')
                .ok_or_else(|| WorldError::Malformed(part.to_string()))?;
            let (name, value) = (name.trim(), value.trim());
            let v: f64 = value.parse().map_err(|_| WorldError::NotANumber {
                name: name.to_string(),
                value: value.to_string(),
            })?;
            let (slot, limit): (&mut f64, Limit) = match name {
                "friction" => (&mut w.friction, WORLD_FRICTION),
                "servo-gain" => (&mut w.servo_gain, WORLD_SERVO_GAIN),
                "noise" => (&mut w.noise_rad, WORLD_NOISE),
                _ => return Err(WorldError::Unknown(name.to_string())),
            };
            *slot = limit.check(&format!("world {name}"), v)?;
        }
        Ok(w)
    }

    /// Check every field against its range (a world read from a file).
    pub fn validate(&self) -> Result<(), OutOfRange> {
        WORLD_FRICTION.check("world friction", self.friction)?;
        WORLD_SERVO_GAIN.check("world servo-gain", self.servo_gain)?;
        WORLD_NOISE.check("world noise", self.noise_rad)?;
        Ok(())
    }

    /// The world's physics: the model's with this friction and servo gains.
    pub fn params(&self, model: &SimParams) -> SimParams {
        let mut p = model.clone();
        p.friction = self.friction;
        p.servo.stiffness_nm_per_rad *= self.servo_gain;
        p.servo.damping_nms_per_rad *= self.servo_gain;
        p
    }

    /// The seeded setpoint noise of a walk in this world.
    pub fn noise(&self, modules: usize, dt_s: f64, seed: u64) -> Noise {
        // Its own stream of the seed: the plans draw from stream 0 of seeds near it.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        Noise {
            rng,
            half_width: self.noise_rad * libm::sqrt(3.0),
            offsets: vec![0.0; modules],
            hold_steps: (libm::round(NOISE_HOLD_S / dt_s) as u64).max(1),
            calls: 0,
        }
    }
}

impl std::fmt::Display for World {
    /// As [`World::parse`] reads it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "friction={},servo-gain={},noise={}",
            self.friction, self.servo_gain, self.noise_rad
        )
    }
}

/// The world's perturbation of the setpoints: per hinge, an offset drawn every
/// [`NOISE_HOLD_S`] from one seeded generator, for the whole walk (across primitives).
#[derive(Debug, Clone)]
pub struct Noise {
    rng: ChaCha8Rng,
    half_width: f64,
    offsets: Vec<f64>,
    hold_steps: u64,
    calls: u64,
}

impl Noise {
    /// Add this step's offsets to `targets` (one call per simulation step).
    fn perturb(&mut self, targets: &mut [f64]) {
        if self.half_width == 0.0 {
            return;
        }
        if self.calls.is_multiple_of(self.hold_steps) {
            for o in &mut self.offsets {
                *o = (self.rng.random::<f64>() * 2.0 - 1.0) * self.half_width;
            }
        }
        self.calls += 1;
        for (t, o) in targets.iter_mut().zip(&self.offsets) {
            *t += o;
        }
    }
}

/// A controller whose targets the world perturbs.
pub struct Perturbed<'a, C: Controller + ?Sized> {
    /// The controller (a primitive's CPG).
    pub inner: &'a mut C,
    /// The world's noise.
    pub noise: &'a mut Noise,
}

impl<C: Controller + ?Sized> Controller for Perturbed<'_, C> {
    fn targets(&mut self, t_s: f64, out: &mut [f64]) {
        self.inner.targets(t_s, out);
        self.noise.perturb(out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_reads_its_settings_and_refuses_bad_ones() {
        let w = World::parse("friction=0.8, servo-gain=0.9,noise=0.02").unwrap();
        assert_eq!((w.friction, w.servo_gain, w.noise_rad), (0.8, 0.9, 0.02));
        assert_eq!(World::parse(&w.to_string()).unwrap(), w);
        assert_eq!(World::parse("").unwrap(), World::default());
        let e = World::parse("friction=9").unwrap_err().to_string();
        assert!(e.contains("world friction = 9 is out of range"), "{e}");
        assert!(matches!(
            World::parse("grip=1"),
            Err(WorldError::Unknown(n)) if n == "grip"
        ));
        assert!(matches!(
            World::parse("noise"),
            Err(WorldError::Malformed(_))
        ));
        assert!(matches!(
            World::parse("noise=a"),
            Err(WorldError::NotANumber { .. })
        ));
        let model = SimParams::default();
        let p = w.params(&model);
        assert_eq!(p.friction, 0.8);
        assert_eq!(
            p.servo.stiffness_nm_per_rad,
            model.servo.stiffness_nm_per_rad * 0.9
        );
        assert_eq!(p.dt_s, model.dt_s);
    }

    #[test]
    fn the_noise_is_seeded_held_and_within_its_width() {
        let w = World {
            noise_rad: 0.05,
            ..World::default()
        };
        let draw = |seed| {
            let mut n = w.noise(2, 0.01, seed);
            (0..40)
                .map(|_| {
                    let mut t = [0.0, 0.0];
                    n.perturb(&mut t);
                    t
                })
                .collect::<Vec<_>>()
        };
        let a = draw(1);
        assert_eq!(a, draw(1));
        assert_ne!(a, draw(2));
        // Held for 0.1 s (10 steps of 0.01 s), then redrawn.
        assert!(a[..10].iter().all(|t| *t == a[0]));
        assert_ne!(a[10], a[0]);
        let bound = 0.05 * 3f64.sqrt();
        assert!(a.iter().flatten().all(|o| o.abs() <= bound && *o != 0.0));
        // No noise: the targets untouched.
        let mut quiet = World::default().noise(2, 0.01, 1);
        let mut t = [0.3, -0.2];
        quiet.perturb(&mut t);
        assert_eq!(t, [0.3, -0.2]);
    }
}
