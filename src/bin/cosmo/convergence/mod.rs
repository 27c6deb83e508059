//! `cosmo bench --convergence`: how far each physics setting's progress is from a converged
//! reference, against what it costs (docs/physics.md holds the study and the chosen default).
//!
//! The runs: every shipped robot's default travelling wave for each of its primitives, every
//! shipped gait, and N seeded random gaits per robot (uniform in the CPG bounds, primitives in
//! turn). Each setting of the ladder plays all of them for 15 s; every run is compared with
//! the reference setting, whose own convergence is checked by playing it again at half its step.
//! The ladder and the reference are in `ladder`, the runs and playing them in `runs`; here the
//! study itself: the table and the saved outcomes it reuses.

mod ladder;
mod runs;

pub use ladder::{Setting, LADDER, REFERENCE};
use runs::{play, runs, within, GaitKind, Outcome, Run};

use anyhow::{Context, Result};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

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
