//! Benchmark functions for optimisers, all minimised, all with their minimum 0 at the origin:
//! Ackley (E2.8), sphere and Rastrigin.

use std::f64::consts::{E, PI};

/// Ackley's function (E2.8): F(x) = 20 + e − 20·exp(−0.2·√(mean x²)) − exp(mean cos 2πx).
/// Usual domain [−32.768, 32.768]ⁿ.
pub fn ackley(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let sq = x.iter().map(|v| v * v).sum::<f64>() / n;
    let cos = x.iter().map(|v| libm::cos(2.0 * PI * v)).sum::<f64>() / n;
    20.0 + E - 20.0 * libm::exp(-0.2 * libm::sqrt(sq)) - libm::exp(cos)
}

/// The sphere: Σ x². Usual domain [−5.12, 5.12]ⁿ.
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Rastrigin's function: 10·n + Σ (x² − 10·cos 2πx). Usual domain [−5.12, 5.12]ⁿ.
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * libm::cos(2.0 * PI * v))
            .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minima_are_zero_at_the_origin_and_positive_elsewhere() {
        let zero = [0.0; 32];
        assert!(ackley(&zero).abs() < 1e-12);
        assert_eq!(sphere(&zero), 0.0);
        assert!(rastrigin(&zero).abs() < 1e-12);
        let off = [0.5; 32];
        assert!(ackley(&off) > 1.0);
        assert!(sphere(&off) > 1.0);
        assert!(rastrigin(&off) > 1.0);
    }
}
