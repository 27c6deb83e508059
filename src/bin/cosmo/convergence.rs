//! `cosmo bench --convergence`: how far each physics setting's progress is from a converged
//! reference, against what it costs (docs/physics.md holds the study and the chosen default).
//!
//! The runs: every shipped robot's default travelling wave for each of its primitives, every
//! shipped gait, and N seeded random gaits per robot (uniform in the CPG bounds, primitives in
//! turn). Each setting of the ladder plays all of them for 15 s; every run is compared with
//! the reference setting, whose own convergence is checked by playing it again at half its step.
//! (One study in one file, about 650 lines: the ladder, the runs, the table and the saved
//! outcomes it reuses share its types.)

use anyhow::{Context, Result};
use cosmo::assets;
use cosmo::cpg::{gait_bounds, Gait, Primitive};
use cosmo::learn::{self, SimulateRequest};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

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
    fn params(&self, base: &SimParams) -> SimParams {
        SimParams {
            dt_s: 1.0 / f64::from(self.hz),
            solver_iterations: self.solver,
            pgs_iterations: self.pgs,
            stabilization_iterations: self.stab,
            ..base.clone()
        }
    }

    fn label(&self) -> String {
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
/// chosen (1/200 s × 12 × 4).
pub const LADDER: &[Setting] = &[
    Setting {
        hz: 60,
        solver: 9,
        pgs: 1,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 9,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 9,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 6,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 12,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 20,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 60,
        solver: 30,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 90,
        solver: 6,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 90,
        solver: 9,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 4,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 6,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 4,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 6,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 9,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 12,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 120,
        solver: 16,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 180,
        solver: 4,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 180,
        solver: 6,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 2,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 4,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 6,
        pgs: 2,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 9,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 200,
        solver: 9,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 180,
        solver: 12,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 180,
        solver: 9,
        pgs: 6,
        stab: 1,
    },
    Setting {
        hz: 200,
        solver: 12,
        pgs: 4,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 9,
        pgs: 6,
        stab: 1,
    },
    Setting {
        hz: 240,
        solver: 12,
        pgs: 4,
        stab: 1,
    },
];

/// The reference: a setting at which halving the step again changes progress by under 2 %.
pub const REFERENCE: Setting = Setting {
    hz: 240,
    solver: 20,
    pgs: 4,
    stab: 1,
};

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
struct Run {
    robot: usize,
    kind: GaitKind,
    primitive: Primitive,
    gait: Gait,
}

/// A run played at one setting.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Outcome {
    progress: f64,
    max_hinge_separation_mm: f64,
    max_penetration_mm: f64,
    diverged: bool,
    ms: f64,
}

fn runs(robots: &[Robot], random: usize, seed: u64) -> Result<Vec<Run>> {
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

fn play(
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
fn within(value: f64, reference: f64) -> bool {
    (value - reference).abs() <= (0.1 * reference.abs()).max(0.3)
}

/// The options of `cosmo bench --convergence`.
pub struct Options {
    /// Random gaits per robot.
    pub random: usize,
    /// Seed of the random gaits.
    pub seed: u64,
    /// The ladder (default [`LADDER`]).
    pub ladder: Vec<Setting>,
    /// The reference (default [`REFERENCE`]).
    pub reference: Setting,
    /// Skip the check of the reference at half its step.
    pub skip_reference_check: bool,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Outcomes of an earlier run to reuse (settings already played with the same runs).
    pub reuse: Option<String>,
    /// Write every outcome here (JSON), to reuse or to plot.
    pub out: Option<String>,
    /// Only these robots (default: every shipped one).
    pub robots: Vec<String>,
    /// The physics each setting changes the step and passes of (the defaults with the physics
    /// flags given).
    pub base: SimParams,
}

/// Every outcome of a study, keyed by setting label: what `--out` writes and `--reuse` reads.
#[derive(Serialize, Deserialize, Default)]
struct Saved {
    random: usize,
    seed: u64,
    robots: Vec<String>,
    /// The physics every setting changes the step and passes of.
    base: SimParams,
    /// A fingerprint of every run's gait (FNV-1a over the parameters' bits): the shipped
    /// gaits change when they are re-learned, and outcomes of other gaits must not be reused.
    /// Absent in studies written before it was kept.
    #[serde(default)]
    gaits: Option<String>,
    settings: BTreeMap<String, Vec<Outcome>>,
}

/// The fingerprint of the runs' gaits kept in [`Saved::gaits`].
fn fingerprint(runs: &[Run]) -> String {
    let mut h = cosmo::fnv::Fnv::new();
    for r in runs {
        h.write_f64s(r.gait.params());
    }
    h.hex()
}

/// The base physics without what each setting sets, to compare studies by.
fn unset(base: &SimParams) -> SimParams {
    SimParams {
        dt_s: 0.0,
        solver_iterations: 0,
        pgs_iterations: 0,
        stabilization_iterations: 0,
        ..base.clone()
    }
}

pub fn convergence(o: &Options) -> Result<()> {
    let names: Vec<&str> = if o.robots.is_empty() {
        cosmo::robot::builtin_names().collect()
    } else {
        o.robots.iter().map(String::as_str).collect()
    };
    let robots: Vec<Robot> = names
        .iter()
        .map(|n| crate::common::load_robot(n))
        .collect::<Result<_>>()?;
    let runs = runs(&robots, o.random, o.seed)?;
    let pool = crate::common::thread_pool(o.threads)?;
    let base = o.base.clone();
    let mut saved = match &o.reuse {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).with_context(|| format!("{path}: cannot read"))?;
            let s: Saved = serde_json::from_str(&text)
                .with_context(|| format!("{path}: not a convergence study"))?;
            if s.random != o.random
                || s.seed != o.seed
                || s.robots != names
                || unset(&s.base) != unset(&base)
            {
                anyhow::bail!(
                    "{path}: another study (random gaits, seed, robots or base physics differ)"
                );
            }
            if s.gaits.as_deref() != Some(fingerprint(&runs).as_str()) {
                anyhow::bail!(
                    "{path}: played with other gaits (the shipped gaits were re-learned since, or \
                     the study predates the gaits' fingerprint): start a new study"
                );
            }
            s
        }
        None => Saved {
            random: o.random,
            seed: o.seed,
            robots: names.iter().map(|s| s.to_string()).collect(),
            base: base.clone(),
            gaits: Some(fingerprint(&runs)),
            settings: BTreeMap::new(),
        },
    };
    // Each setting's outcomes are written as soon as they are played, so a long study that is
    // stopped resumes with --reuse.
    let get = |s: Setting, only: &[usize], saved: &mut Saved| -> Result<Vec<Outcome>> {
        let key = s.label();
        if let Some(v) = saved.settings.get(&key) {
            return Ok(v.clone());
        }
        let t0 = Instant::now();
        let subset: Vec<Run> = only.iter().map(|&i| runs[i].clone()).collect();
        let v = play(&pool, &robots, &subset, &s.params(&base));
        eprintln!(
            "  {key}: {} runs in {:.0} s",
            subset.len(),
            t0.elapsed().as_secs_f64()
        );
        saved.settings.insert(key, v.clone());
        if let Some(path) = &o.out {
            crate::common::write_file(path, serde_json::to_string(&saved)? + "\n")?;
        }
        Ok(v)
    };
    let all: Vec<usize> = (0..runs.len()).collect();
    // The reference's own check at half its step: every default wave and shipped gait and the
    // first ten random gaits of each robot (a full check doubles the study's cost).
    let checked: Vec<usize> = {
        let mut seen = vec![0usize; robots.len()];
        (0..runs.len())
            .filter(|&i| {
                let r = &runs[i];
                if r.kind != GaitKind::Random {
                    return true;
                }
                seen[r.robot] += 1;
                seen[r.robot] <= 10
            })
            .collect()
    };
    outln!(
        "Convergence study: {} runs ({} robots: default wave and shipped gait per primitive, {} random gaits each), 15 s each",
        runs.len(),
        robots.len(),
        o.random
    );
    let reference = get(o.reference, &all, &mut saved)?;
    let kinds = [GaitKind::Default, GaitKind::Shipped, GaitKind::Random];
    let count = |k: GaitKind| runs.iter().filter(|r| r.kind == k).count();
    outln!(
        "Per setting: runs within max(0.3 units, 10 %) of the reference (default waves of {}, shipped gaits of {}, random gaits of {}), median |error| (units), worst hinge separation and penetration (mm), ms per evaluation (mean over the runs, one thread each)",
        count(GaitKind::Default),
        count(GaitKind::Shipped),
        count(GaitKind::Random)
    );
    outln!(
        "  {:<32} {:>7} {:>7} {:>9} {:>7} {:>8} {:>8} {:>8}",
        "setting",
        "default",
        "shipped",
        "random",
        "median",
        "sep mm",
        "pen mm",
        "ms/eval"
    );
    let mut ladder = o.ladder.clone();
    if !ladder.contains(&o.reference) {
        ladder.push(o.reference);
    }
    for s in ladder {
        let v = get(s, &all, &mut saved)?;
        let ok = |k: GaitKind| {
            runs.iter()
                .zip(&v)
                .zip(&reference)
                .filter(|((r, a), b)| r.kind == k && !a.diverged && within(a.progress, b.progress))
                .count()
        };
        let mut errors: Vec<f64> = v
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a.progress - b.progress).abs())
            .collect();
        errors.sort_by(f64::total_cmp);
        let worst = |f: &dyn Fn(&Outcome) -> f64| v.iter().map(f).fold(0.0, f64::max);
        let ms = v.iter().map(|a| a.ms).sum::<f64>() / v.len().max(1) as f64;
        let random = count(GaitKind::Random);
        outln!(
            "  {:<32} {:>3}/{:<3} {:>3}/{:<3} {:>4}/{:<4} {:>7.3} {:>8.3} {:>8.2} {:>8.1}{}",
            s.label(),
            ok(kinds[0]),
            count(kinds[0]),
            ok(kinds[1]),
            count(kinds[1]),
            ok(kinds[2]),
            random,
            errors.get(errors.len() / 2).copied().unwrap_or(0.0),
            worst(&|a| a.max_hinge_separation_mm),
            worst(&|a| a.max_penetration_mm),
            ms,
            if v.iter().any(|a| a.diverged) {
                "  (divergences)"
            } else {
                ""
            }
        );
    }
    if !o.skip_reference_check {
        let mut half = o.reference;
        half.hz *= 2;
        let finer = get(half, &checked, &mut saved)?;
        let base: Vec<&Outcome> = checked.iter().map(|&i| &reference[i]).collect();
        let changes: Vec<f64> = base
            .iter()
            .zip(&finer)
            .map(|(a, b)| (b.progress - a.progress).abs())
            .collect();
        let rel_ok = base
            .iter()
            .zip(&changes)
            .filter(|(a, &d)| d <= 0.02 * a.progress.abs().max(1.0))
            .count();
        let mut sorted = changes.clone();
        sorted.sort_by(f64::total_cmp);
        outln!(
            "Reference {} against half its step ({}): |Δ progress| median {:.3}, 95th percentile {:.3}, max {:.3} units; within 2 % (of max(|progress|, 1 unit)): {} of {}",
            o.reference.label(),
            half.label(),
            sorted[sorted.len() / 2],
            sorted[(sorted.len() * 95 / 100).min(sorted.len() - 1)],
            sorted[sorted.len() - 1],
            rel_ok,
            checked.len()
        );
    }
    // Per-robot detail for the default waves and shipped gaits at every setting.
    outln!("Default waves and shipped gaits, progress per setting (units):");
    let played: Vec<(String, Vec<Outcome>)> = saved
        .settings
        .iter()
        .filter(|(_, v)| v.len() == runs.len())
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    for (i, r) in runs.iter().enumerate() {
        if r.kind == GaitKind::Random {
            continue;
        }
        let line: Vec<String> = played
            .iter()
            .map(|(_, v)| format!("{:+.2}", v[i].progress))
            .collect();
        outln!(
            "  {:<12} {:<8} {:<8} ref {:+.2} | {}",
            robots[r.robot].name,
            format!("{:?}", r.kind).to_lowercase(),
            r.primitive.name(),
            reference[i].progress,
            line.join(" ")
        );
    }
    outln!(
        "  (columns: {})",
        played
            .iter()
            .map(|(k, _)| k.as_str())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    Ok(())
}
