//! CMA-ES, the covariance matrix adaptation evolution strategy, as an ask/tell optimiser that
//! maximises: a second optimiser beside PSO for comparison (issue "gait learning").
//!
//! Written here rather than taken from a crate: the crates on crates.io at the time either have
//! no ask/tell interface with a serialisable state or draw from a generator they own, and this
//! project needs both (runs saved and resumed; batches evaluated by Web Workers). It follows
//! Hansen's tutorial (N. Hansen, "The CMA Evolution Strategy: A Tutorial", 2016), with the
//! default population size and weights, in coordinates normalised to [0, 1] per dimension (the
//! gait's parameters have ranges from 0.4 Hz to 2π rad). Samples outside the box are repaired
//! to its surface and the repaired points drive the update, so every candidate is in bounds.

// Matrix-vector code reads best with indices, as the tutorial's equations are written.
#![allow(clippy::needless_range_loop)]

use super::{AskTell, Best, OptimizeError, Optimizer};
use nalgebra::{DMatrix, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// CMA-ES tunables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CmaesParams {
    /// Population λ; 0 means Hansen's default 4 + ⌊3 ln n⌋. Set it to PSO's swarm size to
    /// compare at the same evaluations per iteration.
    pub population: usize,
    /// Initial step size σ₀ in normalised coordinates (fractions of each range). Default 0.3:
    /// the initial cloud covers most of the box, as the tutorial advises (a third of the range).
    pub initial_sigma: f64,
}

impl Default for CmaesParams {
    fn default() -> Self {
        CmaesParams {
            population: 0,
            initial_sigma: 0.3,
        }
    }
}

/// A CMA-ES run. Its whole state, generator included, serialises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cmaes {
    params: CmaesParams,
    search: AskTell,
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    rng: ChaCha8Rng,
    /// Mean, in normalised coordinates.
    mean: Vec<f64>,
    sigma: f64,
    /// Covariance C (row-major n × n), its eigenvectors B (columns) and the square roots D of
    /// its eigenvalues.
    cov: Vec<f64>,
    eig_vectors: Vec<f64>,
    eig_sqrt: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    /// The current batch: normalised points and the same in the caller's coordinates.
    samples: Vec<Vec<f64>>,
    candidates: Vec<Vec<f64>>,
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller with libm, so the numbers are the same natively and in wasm.
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
}

impl Cmaes {
    /// A run over the box [lower, upper] starting at its centre, seeded with `seed`.
    pub fn new(
        params: CmaesParams,
        lower: Vec<f64>,
        upper: Vec<f64>,
        seed: u64,
    ) -> Result<Cmaes, OptimizeError> {
        let search = AskTell::new(lower, upper, true)?;
        if !(params.initial_sigma.is_finite()
            && params.initial_sigma > 0.0
            && params.initial_sigma <= 1.0)
        {
            return Err(OptimizeError::InvalidParam {
                name: "initial_sigma",
                value: params.initial_sigma,
                expected: "a step in (0, 1]",
            });
        }
        if params.population == 1 || params.population > 10_000 {
            return Err(OptimizeError::InvalidParam {
                name: "population",
                value: params.population as f64,
                expected: "0 (default) or 2 to 10000",
            });
        }
        let n = search.dimension();
        let nf = n as f64;
        let lambda = if params.population == 0 {
            4 + (3.0 * libm::log(nf)) as usize
        } else {
            params.population
        };
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(i as f64 + 1.0))
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma =
            1.0 + 2.0 * (libm::sqrt((mu_eff - 1.0) / (nf + 1.0)) - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = libm::sqrt(nf) * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut identity = vec![0.0; n * n];
        for i in 0..n {
            identity[i * n + i] = 1.0;
        }
        let mut c = Cmaes {
            sigma: params.initial_sigma,
            params,
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            rng: ChaCha8Rng::seed_from_u64(seed),
            mean: vec![0.5; n],
            cov: identity.clone(),
            eig_vectors: identity,
            eig_sqrt: vec![1.0; n],
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            samples: Vec::new(),
            candidates: Vec::new(),
            search,
        };
        c.sample();
        Ok(c)
    }

    /// Warm start: the mean starts at `x` (clamped to the box), which is also the best so far
    /// with `fitness`.
    pub fn with_warm_start(mut self, x: &[f64], fitness: f64) -> Result<Cmaes, OptimizeError> {
        let start = self.search.warm_start(x, fitness)?.params.clone();
        let (lower, upper) = (self.search.lower(), self.search.upper());
        self.mean = (0..start.len())
            .map(|d| (start[d] - lower[d]) / (upper[d] - lower[d]))
            .collect();
        self.sample();
        Ok(self)
    }

    /// The population size λ.
    pub fn population(&self) -> usize {
        self.lambda
    }

    /// Draw the next batch: x = m + σ·B·D·z, repaired into [0, 1]ⁿ.
    fn sample(&mut self) {
        let n = self.search.dimension();
        let (lower, upper) = (self.search.lower(), self.search.upper());
        self.samples.clear();
        self.candidates.clear();
        for _ in 0..self.lambda {
            let z: Vec<f64> = (0..n).map(|_| gaussian(&mut self.rng)).collect();
            let mut x = vec![0.0; n];
            for (i, xi) in x.iter_mut().enumerate() {
                let mut bdz = 0.0;
                for (j, zj) in z.iter().enumerate() {
                    bdz += self.eig_vectors[i * n + j] * self.eig_sqrt[j] * zj;
                }
                *xi = (self.mean[i] + self.sigma * bdz).clamp(0.0, 1.0);
            }
            let cand = (0..n)
                .map(|d| lower[d] + x[d] * (upper[d] - lower[d]))
                .collect();
            self.samples.push(x);
            self.candidates.push(cand);
        }
    }

    /// The update of the tutorial's Figure 6 (without the negative weights of its later
    /// refinement), from the batch ranked best first.
    fn update(&mut self, order: &[usize]) {
        let n = self.search.dimension();
        let old_mean = self.mean.clone();
        let mut mean = vec![0.0; n];
        for (k, &i) in order.iter().take(self.mu).enumerate() {
            for d in 0..n {
                mean[d] += self.weights[k] * self.samples[i][d];
            }
        }
        let y_w: Vec<f64> = (0..n)
            .map(|d| (mean[d] - old_mean[d]) / self.sigma)
            .collect();
        // C^(−1/2)·y_w = B·D⁻¹·Bᵀ·y_w.
        let mut bt_y = vec![0.0; n];
        for (j, b) in bt_y.iter_mut().enumerate() {
            *b = (0..n)
                .map(|i| self.eig_vectors[i * n + j] * y_w[i])
                .sum::<f64>()
                / self.eig_sqrt[j];
        }
        let c_inv_sqrt_y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| self.eig_vectors[i * n + j] * bt_y[j]).sum())
            .collect();
        let cs = self.c_sigma;
        let ps_factor = libm::sqrt(cs * (2.0 - cs) * self.mu_eff);
        for d in 0..n {
            self.p_sigma[d] = (1.0 - cs) * self.p_sigma[d] + ps_factor * c_inv_sqrt_y[d];
        }
        let ps_norm = libm::sqrt(self.p_sigma.iter().map(|v| v * v).sum::<f64>());
        // Generations told, this one included (the search counts it before the update).
        let generation = self.search.iteration() as f64;
        let h_sigma = ps_norm / libm::sqrt(1.0 - libm::pow(1.0 - cs, 2.0 * generation))
            < (1.4 + 2.0 / (n as f64 + 1.0)) * self.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let pc_factor = libm::sqrt(self.c_c * (2.0 - self.c_c) * self.mu_eff);
        for d in 0..n {
            self.p_c[d] = (1.0 - self.c_c) * self.p_c[d] + h * pc_factor * y_w[d];
        }
        let delta_h = (1.0 - h) * self.c_c * (2.0 - self.c_c);
        let keep = 1.0 - self.c_1 - self.c_mu;
        for i in 0..n {
            for j in 0..n {
                let mut rank_mu = 0.0;
                for (k, &s) in order.iter().take(self.mu).enumerate() {
                    let yi = (self.samples[s][i] - old_mean[i]) / self.sigma;
                    let yj = (self.samples[s][j] - old_mean[j]) / self.sigma;
                    rank_mu += self.weights[k] * yi * yj;
                }
                self.cov[i * n + j] = keep * self.cov[i * n + j]
                    + self.c_1 * (self.p_c[i] * self.p_c[j] + delta_h * self.cov[i * n + j])
                    + self.c_mu * rank_mu;
            }
        }
        self.sigma *= libm::exp((cs / self.d_sigma) * (ps_norm / self.chi_n - 1.0));
        self.sigma = self.sigma.clamp(1e-12, 1.0);
        self.mean = mean;
        // Eigendecomposition of the (symmetrised) covariance.
        let c = DMatrix::from_fn(n, n, |i, j| {
            0.5 * (self.cov[i * n + j] + self.cov[j * n + i])
        });
        let eig = SymmetricEigen::new(c);
        for i in 0..n {
            for j in 0..n {
                self.eig_vectors[i * n + j] = eig.eigenvectors[(i, j)];
            }
            self.eig_sqrt[i] = libm::sqrt(eig.eigenvalues[i].max(1e-20));
        }
    }
}

impl Optimizer for Cmaes {
    fn ask(&mut self) -> Result<&[Vec<f64>], OptimizeError> {
        self.search.ask()?;
        Ok(&self.candidates)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizeError> {
        let f = self.search.tell(&self.candidates, fitness)?;
        // Rank best first; ties keep the sampling order, so the ranking is deterministic.
        let mut order: Vec<usize> = (0..f.len()).collect();
        order.sort_by(|&a, &b| f[b].total_cmp(&f[a]));
        self.update(&order);
        self.sample();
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

    fn minimise(f: fn(&[f64]) -> f64, n: usize, r: f64, generations: usize, seed: u64) -> f64 {
        minimise_with(CmaesParams::default(), f, n, r, generations, seed)
    }

    fn minimise_with(
        params: CmaesParams,
        f: fn(&[f64]) -> f64,
        n: usize,
        r: f64,
        generations: usize,
        seed: u64,
    ) -> f64 {
        let mut es = Cmaes::new(params, vec![-r; n], vec![r; n], seed).unwrap();
        for _ in 0..generations {
            let fit: Vec<f64> = es.ask().unwrap().iter().map(|x| -f(x)).collect();
            es.tell(&fit).unwrap();
        }
        -es.best().unwrap().fitness
    }

    #[test]
    fn reaches_the_optimum_of_the_sphere() {
        let v = minimise(sphere, 10, 5.12, 300, 1);
        assert!(v < 1e-8, "{v}");
    }

    #[test]
    fn reaches_the_optimum_region_of_ackley_in_32d() {
        let v = minimise(ackley, 32, 32.768, 800, 2);
        assert!(v < 1e-3, "{v}");
    }

    #[test]
    fn reaches_the_global_basin_of_rastrigin_in_2d() {
        // With the default λ = 6 CMA-ES often stalls in a local minimum of Rastrigin; with a
        // population of 20 (PSO's swarm) it finds the global basin.
        let params = CmaesParams {
            population: 20,
            ..CmaesParams::default()
        };
        let v = minimise_with(params, rastrigin, 2, 5.12, 100, 4);
        assert!(v < 0.5, "{v}");
    }

    #[test]
    fn candidates_stay_in_bounds_and_runs_resume_exactly() {
        let run = |stop: Option<usize>| {
            let mut es = Cmaes::new(
                CmaesParams::default(),
                vec![-1.0, 0.3, -3.0],
                vec![1.0, 0.7, 3.0],
                7,
            )
            .unwrap();
            for g in 0..40 {
                if Some(g) == stop {
                    es = serde_json::from_str(&serde_json::to_string(&es).unwrap()).unwrap();
                }
                let batch = es.ask().unwrap().to_vec();
                for x in &batch {
                    assert!(x[0] >= -1.0 && x[0] <= 1.0 && x[1] >= 0.3 && x[1] <= 0.7);
                }
                let fit: Vec<f64> = batch
                    .iter()
                    .map(|x| -(x[0] - 2.0).abs() - x[2] * x[2])
                    .collect();
                es.tell(&fit).unwrap();
            }
            es
        };
        let a = run(None);
        assert_eq!(a, run(Some(17)));
        // The optimum sits on the boundary x0 = 1: the repaired samples find it.
        assert!((a.best().unwrap().params[0] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_parameters_are_clear_errors() {
        let bad = CmaesParams {
            initial_sigma: 0.0,
            ..CmaesParams::default()
        };
        assert!(Cmaes::new(bad, vec![0.0], vec![1.0], 0).is_err());
        assert!(Cmaes::new(CmaesParams::default(), vec![1.0], vec![1.0], 0).is_err());
        let mut es = Cmaes::new(CmaesParams::default(), vec![0.0; 2], vec![1.0; 2], 0).unwrap();
        assert!(matches!(
            es.tell(&[0.0]),
            Err(OptimizeError::TellWithoutAsk)
        ));
    }
}
