//! The runs of the convergence study (every default wave and shipped gait, and seeded random
//! gaits, of each robot) and playing them at one setting, in parallel.

use anyhow::Result;
use cosmo::assets;
use cosmo::cpg::{gait_bounds, Gait, Primitive};
use cosmo::learn::{self, SimulateRequest};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What kind of gait a run plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitKind {
    /// The default travelling wave.
    Default,
    /// A shipped (learned) gait.
    Shipped,
    /// A seeded random gait.
    Random,
}

/// One run of the study: a robot, a gait, the primitive it is measured along.
#[derive(Debug, Clone)]
pub(super) struct Run {
    pub(super) robot: usize,
    pub(super) kind: GaitKind,
    pub(super) primitive: Primitive,
    pub(super) gait: Gait,
}

/// A run played at one setting.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) struct Outcome {
    pub(super) progress: f64,
    pub(super) max_hinge_separation_mm: f64,
    pub(super) max_penetration_mm: f64,
    pub(super) diverged: bool,
    pub(super) ms: f64,
}

pub(super) fn runs(robots: &[Robot], random: usize, seed: u64) -> Result<Vec<Run>> {
    let mut out = Vec::new();
    for (i, robot) in robots.iter().enumerate() {
        let prims = Primitive::for_robot(robot);
        for &p in prims {
            out.push(Run {
                robot: i,
                kind: GaitKind::Default,
                primitive: p,
                gait: Gait::travelling_wave(robot, p),
            });
        }
        if let Some(file) = assets::shipped_gaits(&robot.name) {
            let file = file?;
            for &p in prims {
                if file.primitives.contains_key(&p) {
                    out.push(Run {
                        robot: i,
                        kind: GaitKind::Shipped,
                        primitive: p,
                        gait: file.gait(p, robot.len())?,
                    });
                }
            }
        }
        // One generator per robot, so adding a robot does not change another's gaits.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed.wrapping_add(i as u64));
        let (lo, hi) = gait_bounds(robot.len());
        for k in 0..random {
            let v: Vec<f64> = lo
                .iter()
                .zip(&hi)
                .map(|(&l, &h)| rng.random_range(l..=h))
                .collect();
            out.push(Run {
                robot: i,
                kind: GaitKind::Random,
                primitive: prims[k % prims.len()],
                gait: Gait::new(v, robot.len())?,
            });
        }
    }
    Ok(out)
}

pub(super) fn play(
    pool: &rayon::ThreadPool,
    robots: &[Robot],
    runs: &[Run],
    params: &SimParams,
) -> Vec<Outcome> {
    use rayon::prelude::*;
    pool.install(|| {
        runs.par_iter()
            .map(|r| {
                let mut req = SimulateRequest::new(robots[r.robot].clone());
                req.gait = Some(r.gait.clone());
                req.primitive = r.primitive;
                req.params = params.clone();
                req.params.track_penetration = true;
                let t0 = Instant::now();
                let e = learn::evaluate(&req);
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                match e {
                    Ok(e) => Outcome {
                        progress: e.progress,
                        max_hinge_separation_mm: e.accuracy.max_hinge_separation_m * 1e3,
                        max_penetration_mm: e.accuracy.max_penetration_m * 1e3,
                        diverged: e.diverged,
                        ms,
                    },
                    Err(_) => Outcome {
                        progress: f64::NAN,
                        max_hinge_separation_mm: f64::NAN,
                        max_penetration_mm: f64::NAN,
                        diverged: true,
                        ms,
                    },
                }
            })
            .collect()
    })
}

/// Within the acceptance band of the issue: max(0.3 units, 10 %) of the reference.
pub(super) fn within(value: f64, reference: f64) -> bool {
    (value - reference).abs() <= (0.1 * reference.abs()).max(0.3)
}
