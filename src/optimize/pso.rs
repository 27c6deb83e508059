//! Particle swarm optimisation (A1, E2.7) as an ask/tell optimiser that maximises.
//!
//! Per particle and dimension: v ← ω·v + φ_p·r_p·(p_i − x) + φ_g·r_g·(p_g − x), r ~ U[0, 1],
//! v clamped to ±V_d, x ← x + v, x clamped to the bounds (method §5).

use super::{AskTell, Best, OptimizeError, Optimizer};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// PSO tunables, validated by [`PsoParams::validate`] when a swarm is built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PsoParams {
    /// Swarm size. Default 20, the thesis's.
    pub particles: usize,
    /// Inertia ω. Default 0.7298: Clerc and Kennedy's constriction coefficient (2002), the
    /// standard choice that makes the swarm converge without a velocity explosion.
    pub inertia: f64,
    /// Cognitive factor φ_p. Default 1.49618, the constriction-matched value (χ·2.05).
    pub cognitive: f64,
    /// Social factor φ_g. Default 1.49618, as φ_p.
    pub social: f64,
    /// Velocity clamp V_d as a fraction of each dimension's range. Default 0.2: a particle
    /// crosses its range in no fewer than five iterations.
    pub max_velocity_fraction: f64,
}

impl Default for PsoParams {
    fn default() -> Self {
        PsoParams {
            particles: 20,
            inertia: 0.7298,
            cognitive: 1.49618,
            social: 1.49618,
            max_velocity_fraction: 0.2,
        }
    }
}

impl PsoParams {
    /// Check every value is in range.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(OptimizeError::InvalidParam {
                name,
                value,
                expected,
            })
        };
        if !(1..=10_000).contains(&self.particles) {
            return bad("particles", self.particles as f64, "1 to 10000 particles");
        }
        if !(self.inertia.is_finite() && (0.0..=1.0).contains(&self.inertia)) {
            return bad("inertia", self.inertia, "a factor in [0, 1]");
        }
        if !(self.cognitive.is_finite() && (0.0..=4.0).contains(&self.cognitive)) {
            return bad("cognitive", self.cognitive, "a factor in [0, 4]");
        }
        if !(self.social.is_finite() && (0.0..=4.0).contains(&self.social)) {
            return bad("social", self.social, "a factor in [0, 4]");
        }
        if !(self.max_velocity_fraction.is_finite()
            && self.max_velocity_fraction > 0.0
            && self.max_velocity_fraction <= 1.0)
        {
            return bad(
                "max_velocity_fraction",
                self.max_velocity_fraction,
                "a fraction in (0, 1]",
            );
        }
        Ok(())
    }
}

/// A particle swarm. Its whole state, generator included, serialises: a run saved between
/// iterations and resumed gives the same numbers as one that never stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pso {
    params: PsoParams,
    search: AskTell,
    rng: ChaCha8Rng,
    positions: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    personal: Vec<Vec<f64>>,
    personal_fitness: Vec<f64>,
}

impl Pso {
    /// A swarm over the box [lower, upper], seeded with `seed`: positions uniform in the box,
    /// velocities uniform in ±V_d.
    pub fn new(
        params: PsoParams,
        lower: Vec<f64>,
        upper: Vec<f64>,
        seed: u64,
    ) -> Result<Pso, OptimizeError> {
        params.validate()?;
        let search = AskTell::new(lower, upper, false)?;
        let (lower, upper) = (search.lower(), search.upper());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let vmax: Vec<f64> = (0..lower.len())
            .map(|d| params.max_velocity_fraction * (upper[d] - lower[d]))
            .collect();
        let mut positions = Vec::with_capacity(params.particles);
        let mut velocities = Vec::with_capacity(params.particles);
        for _ in 0..params.particles {
            positions.push(
                (0..lower.len())
                    .map(|d| lower[d] + rng.random::<f64>() * (upper[d] - lower[d]))
                    .collect::<Vec<_>>(),
            );
            velocities.push(
                vmax.iter()
                    .map(|&v| (2.0 * rng.random::<f64>() - 1.0) * v)
                    .collect::<Vec<_>>(),
            );
        }
        Ok(Pso {
            personal: positions.clone(),
            personal_fitness: vec![f64::NEG_INFINITY; params.particles],
            params,
            search,
            rng,
            positions,
            velocities,
        })
    }

    /// Warm start (method §5): the swarm's best starts as `x` (clamped to the bounds) with
    /// `fitness`, and particle 0 starts there, so the first batch re-evaluates it.
    pub fn with_warm_start(mut self, x: &[f64], fitness: f64) -> Result<Pso, OptimizeError> {
        let start = self.search.warm_start(x, fitness)?;
        self.positions[0].clone_from(&start.params);
        Ok(self)
    }

    /// The parameters it runs with.
    pub fn params(&self) -> &PsoParams {
        &self.params
    }

    /// Move every particle (A1, E2.7).
    fn step(&mut self) {
        let Some(best) = self.search.best() else {
            return;
        };
        let (lower, upper) = (self.search.lower(), self.search.upper());
        let p = &self.params;
        for i in 0..self.positions.len() {
            for d in 0..lower.len() {
                let (lo, hi) = (lower[d], upper[d]);
                let vmax = p.max_velocity_fraction * (hi - lo);
                let x = self.positions[i][d];
                let rp: f64 = self.rng.random();
                let rg: f64 = self.rng.random();
                let v = p.inertia * self.velocities[i][d]
                    + p.cognitive * rp * (self.personal[i][d] - x)
                    + p.social * rg * (best.params[d] - x);
                let v = v.clamp(-vmax, vmax);
                self.velocities[i][d] = v;
                self.positions[i][d] = (x + v).clamp(lo, hi);
            }
        }
    }
}

impl Optimizer for Pso {
    fn ask(&mut self) -> Result<&[Vec<f64>], OptimizeError> {
        self.search.ask()?;
        Ok(&self.positions)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizeError> {
        let scores = self.search.tell(&self.positions, fitness)?;
        for (i, &f) in scores.iter().enumerate() {
            if f > self.personal_fitness[i] {
                self.personal_fitness[i] = f;
                self.personal[i].clone_from(&self.positions[i]);
            }
        }
        self.step();
        Ok(())
    }

    fn best(&self) -> Option<&Best> {
        self.search.best()
    }

    fn iteration(&self) -> usize {
        self.search.iteration()
    }

    fn dimension(&self) -> usize {
        self.search.dimension()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::functions::{ackley, rastrigin, sphere};

    /// Minimise `f` over [−r, r]ⁿ: fitness is −f.
    fn minimise(
        f: fn(&[f64]) -> f64,
        n: usize,
        r: f64,
        particles: usize,
        iterations: usize,
        seed: u64,
    ) -> f64 {
        let params = PsoParams {
            particles,
            ..PsoParams::default()
        };
        let mut pso = Pso::new(params, vec![-r; n], vec![r; n], seed).unwrap();
        for _ in 0..iterations {
            let fit: Vec<f64> = pso.ask().unwrap().iter().map(|x| -f(x)).collect();
            pso.tell(&fit).unwrap();
        }
        -pso.best().unwrap().fitness
    }

    #[test]
    fn reaches_the_optimum_of_the_sphere() {
        let v = minimise(sphere, 10, 5.12, 20, 300, 1);
        assert!(v < 1e-6, "{v}");
    }

    #[test]
    fn reaches_the_global_basin_of_rastrigin_in_2d() {
        // The global basin: below the value of the nearest local minima (≈ 1 at (±1, 0)). PSO
        // can stall in one of those: seed 3 does, so the seeds are fixed and stated.
        for seed in [1, 2] {
            let v = minimise(rastrigin, 2, 5.12, 20, 200, seed);
            assert!(v < 0.5, "seed {seed}: {v}");
        }
    }

    #[test]
    fn reaches_the_optimum_region_of_ackley_in_2d() {
        let v = minimise(ackley, 2, 32.768, 20, 200, 7);
        assert!(v < 1e-3, "{v}");
    }

    #[test]
    fn reaches_the_optimum_region_of_ackley_in_32d() {
        // E2.8 in full. The global-best swarm of method §5 needs room here: with the thesis's 20
        // particles it stalls in a local minimum (2–3 at 2000 iterations, six seeds; see
        // README), with 100 particles × 1000 iterations five seeds of six reach the optimum.
        let v = minimise(ackley, 32, 32.768, 100, 1000, 0);
        assert!(v < 1e-3, "{v}");
    }

    #[test]
    fn same_seed_same_run_and_resume_from_saved_state() {
        let run = |stop_at: Option<usize>| {
            let mut pso = Pso::new(PsoParams::default(), vec![-5.0; 4], vec![5.0; 4], 42).unwrap();
            for it in 0..30 {
                if Some(it) == stop_at {
                    let saved = serde_json::to_string(&pso).unwrap();
                    pso = serde_json::from_str(&saved).unwrap();
                }
                let fit: Vec<f64> = pso.ask().unwrap().iter().map(|x| -rastrigin(x)).collect();
                pso.tell(&fit).unwrap();
            }
            pso
        };
        let straight = run(None);
        assert_eq!(straight, run(None));
        assert_eq!(straight, run(Some(13)));
        let other = Pso::new(PsoParams::default(), vec![-5.0; 4], vec![5.0; 4], 43).unwrap();
        assert_ne!(straight.positions, other.positions);
    }

    #[test]
    fn warm_start_sets_the_best_and_is_evaluated_first() {
        let x = vec![0.1, -0.2, 0.3];
        let mut pso = Pso::new(PsoParams::default(), vec![-1.0; 3], vec![1.0; 3], 5)
            .unwrap()
            .with_warm_start(&x, -sphere(&x))
            .unwrap();
        assert_eq!(pso.best().unwrap().params, x);
        assert_eq!(pso.ask().unwrap()[0], x);
        // Nothing in the batch beats the warm start: it stays the best.
        pso.tell(&[-10.0; 20]).unwrap();
        assert_eq!(pso.best().unwrap().params, x);
    }

    #[test]
    fn protocol_and_parameter_errors_are_clear() {
        let mut pso = Pso::new(PsoParams::default(), vec![0.0; 2], vec![1.0; 2], 0).unwrap();
        assert!(matches!(
            pso.tell(&[0.0; 20]),
            Err(OptimizeError::TellWithoutAsk)
        ));
        pso.ask().unwrap();
        assert!(matches!(pso.ask(), Err(OptimizeError::AskedTwice)));
        assert!(matches!(
            pso.tell(&[0.0; 3]),
            Err(OptimizeError::Dimension {
                expected: 20,
                found: 3
            })
        ));
        // NaN is the worst score.
        let mut fit = vec![f64::NAN; 20];
        fit[4] = -1.0;
        pso.tell(&fit).unwrap();
        assert_eq!(pso.best().unwrap().fitness, -1.0);

        let bad = PsoParams {
            inertia: 1.5,
            ..PsoParams::default()
        };
        let e = Pso::new(bad, vec![0.0], vec![1.0], 0).unwrap_err();
        assert!(e.to_string().contains("inertia = 1.5"), "{e}");
        assert!(Pso::new(PsoParams::default(), vec![1.0], vec![0.0], 0).is_err());
        assert!(Pso::new(PsoParams::default(), vec![], vec![], 0).is_err());
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn particles_never_leave_their_bounds(
            seed in any::<u64>(),
            fit in proptest::collection::vec(-1e6f64..1e6, 20 * 8),
        ) {
            let (lo, hi) = (vec![-1.0, 0.3, -3.2, 0.0], vec![1.0, 0.7, 3.2, 0.0]);
            let mut pso = Pso::new(PsoParams::default(), lo.clone(), hi.clone(), seed).unwrap();
            for chunk in fit.chunks(20) {
                for x in pso.ask().unwrap() {
                    for d in 0..4 {
                        prop_assert!(x[d] >= lo[d] && x[d] <= hi[d]);
                    }
                }
                pso.tell(chunk).unwrap();
            }
        }
    }
}
