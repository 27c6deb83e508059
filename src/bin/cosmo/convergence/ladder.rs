//! The settings of the convergence study: the ladder of physics settings it compares and the
//! reference it compares them with (docs/physics.md).

use anyhow::{Context, Result};
use cosmo::sim::SimParams;
use serde::{Deserialize, Serialize};

/// A physics setting of the ladder: step and solver passes; everything else the default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// Steps per second (1/dt).
    pub hz: u32,
    /// Solver iterations (substeps) per step.
    pub solver: usize,
    /// Inner PGS passes per solver iteration.
    pub pgs: usize,
    /// Stabilisation passes per solver iteration.
    pub stab: usize,
}

impl Setting {
    /// 1/`hz` s × `solver` substeps × `pgs` passes × `stab` stabilisation passes.
    pub const fn new(hz: u32, solver: usize, pgs: usize, stab: usize) -> Setting {
        Setting {
            hz,
            solver,
            pgs,
            stab,
        }
    }

    pub(super) fn params(&self, base: &SimParams) -> SimParams {
        SimParams {
            dt_s: 1.0 / f64::from(self.hz),
            solver_iterations: self.solver,
            pgs_iterations: self.pgs,
            stabilization_iterations: self.stab,
            ..base.clone()
        }
    }

    pub(super) fn label(&self) -> String {
        format!(
            "1/{} s × {} × {} pgs × {} stab",
            self.hz, self.solver, self.pgs, self.stab
        )
    }

    /// "HZ,SOLVER,PGS,STAB", e.g. "120,6,2,1".
    pub fn parse(s: &str) -> Result<Setting> {
        let v: Vec<&str> = s.split(',').map(str::trim).collect();
        if v.len() != 4 {
            anyhow::bail!("setting '{s}': expected HZ,SOLVER,PGS,STAB (e.g. 120,6,2,1)");
        }
        let n = |i: usize| -> Result<usize> {
            v[i].parse::<usize>()
                .with_context(|| format!("setting '{s}': '{}' is not a whole number", v[i]))
        };
        let hz = u32::try_from(n(0)?).context("steps per second")?;
        if !(20..=2000).contains(&hz) {
            anyhow::bail!("setting '{s}': {hz} steps per second is out of range (20 to 2000)");
        }
        Ok(Setting {
            hz,
            solver: n(1)?,
            pgs: n(2)?,
            stab: n(3)?,
        })
    }
}

/// The default ladder (docs/physics.md's table): the default before the study (1/60 s × 9 ×
/// 1), more PGS passes, more substeps, smaller steps, and the candidates around the default
/// chosen (1/200 s × 12 × 4, the default until the speed study).
pub const LADDER: &[Setting] = &[
    Setting::new(60, 9, 1, 1),
    Setting::new(60, 9, 2, 1),
    Setting::new(60, 9, 4, 1),
    Setting::new(60, 6, 4, 1),
    Setting::new(60, 12, 4, 1),
    Setting::new(60, 20, 4, 1),
    Setting::new(60, 30, 4, 1),
    Setting::new(90, 6, 4, 1),
    Setting::new(90, 9, 2, 1),
    Setting::new(120, 4, 2, 1),
    Setting::new(120, 6, 2, 1),
    Setting::new(120, 4, 4, 1),
    Setting::new(120, 6, 4, 1),
    Setting::new(120, 9, 4, 1),
    Setting::new(120, 12, 4, 1),
    Setting::new(120, 16, 4, 1),
    Setting::new(180, 4, 2, 1),
    Setting::new(180, 6, 2, 1),
    Setting::new(240, 2, 2, 1),
    Setting::new(240, 4, 2, 1),
    Setting::new(240, 6, 2, 1),
    Setting::new(240, 9, 4, 1),
    Setting::new(200, 9, 4, 1),
    Setting::new(180, 12, 4, 1),
    Setting::new(180, 9, 6, 1),
    Setting::new(200, 12, 4, 1),
    Setting::new(240, 9, 6, 1),
    Setting::new(240, 12, 4, 1),
    // The speed study (issue 26): fewer substeps with more inner passes, larger steps, fewer
    // passes and no stabilisation around the old default; 1/200 s × 11 × 3 is the default since.
    Setting::new(200, 6, 8, 1),
    Setting::new(100, 12, 8, 1),
    Setting::new(100, 6, 16, 1),
    Setting::new(100, 24, 4, 1),
    Setting::new(150, 8, 8, 1),
    Setting::new(200, 8, 4, 1),
    Setting::new(200, 10, 4, 1),
    Setting::new(200, 12, 4, 0),
    Setting::new(200, 12, 2, 1),
    Setting::new(200, 11, 2, 1),
    Setting::new(200, 9, 3, 1),
    Setting::new(200, 10, 3, 1),
    Setting::new(200, 11, 3, 1),
    Setting::new(200, 12, 3, 1),
    Setting::new(180, 12, 3, 1),
    Setting::new(220, 10, 3, 1),
    Setting::new(240, 10, 3, 1),
];

/// The reference: a setting at which halving the step again changes progress by under 2 %.
pub const REFERENCE: Setting = Setting::new(240, 20, 4, 1);
