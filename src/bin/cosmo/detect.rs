//! `cosmo detect`: the failure detector's measurement (method §11.3): every single-module
//! failure of a robot on walks in seeded perturbed worlds, and healthy walks for false alarms,
//! in parallel; prints the summary and writes every walk's alarms.

use crate::common::{gait_physics, load_gaits, load_robot, thread_pool, write_file, PhysicsArgs};
use anyhow::Result;
use cosmo::route::{run_walk, summarise, DetectionStudy, DetectionSummary, WalkOutcome};
use serde::Serialize;

/// Options of `cosmo detect`.
#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    robot: String,
    /// Its gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    gait: Option<String>,
    /// Seed of the worlds, the failure times and the noise.
    #[arg(long, default_value_t = DetectionStudy::default().seed)]
    seed: u64,
    /// Walks per single failure (module and kind).
    #[arg(long, default_value_t = DetectionStudy::default().walks_per_failure)]
    walks_per_failure: usize,
    /// Healthy walks, for false alarms.
    #[arg(long, default_value_t = DetectionStudy::default().healthy_walks)]
    healthy: usize,
    /// Seconds of each walk.
    #[arg(long, default_value_t = DetectionStudy::default().seconds)]
    seconds: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print the results as JSON.
    #[arg(long)]
    json: bool,
    /// Write the results (JSON: the study, every walk's alarms, the summary) here.
    #[arg(long)]
    out: Option<String>,
    #[command(flatten)]
    physics: PhysicsArgs,
}

/// A detection results file.
#[derive(Serialize)]
struct Results<'a> {
    robot: &'a str,
    /// The gaits walked ([`cosmo::cpg::GaitFile::fingerprint`]).
    gaits: String,
    study: &'a DetectionStudy,
    summary: &'a DetectionSummary,
    walks: &'a [WalkOutcome],
}

pub fn run(a: Args) -> Result<()> {
    use rayon::prelude::*;
    let robot = &load_robot(&a.robot)?;
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    cosmo::limits::RUNS.check_count("--walks-per-failure", a.walks_per_failure)?;
    cosmo::limits::RUNS.check_count("--healthy", a.healthy)?;
    cosmo::limits::SIMULATE_SECONDS.check("--seconds", a.seconds)?;
    let study = DetectionStudy {
        seed: a.seed,
        walks_per_failure: a.walks_per_failure,
        healthy_walks: a.healthy,
        seconds: a.seconds,
        params: gait_physics(&gaits, &a.physics)?,
        ..DetectionStudy::default()
    };
    let walks = study.walks(robot)?;
    let pool = thread_pool(a.threads)?;
    let outcomes = pool.install(|| {
        walks
            .par_iter()
            .map(|w| run_walk(robot, &gaits, &study, w))
            .collect::<cosmo::Result<Vec<_>>>()
    })?;
    let summary = summarise(&outcomes);
    let json = serde_json::to_string_pretty(&Results {
        robot: &robot.name,
        gaits: gaits.fingerprint(),
        study: &study,
        summary: &summary,
        walks: &outcomes,
    })? + "\n";
    if let Some(path) = &a.out {
        write_file(path, &json)?;
    }
    if a.json {
        out!("{json}");
        return Ok(());
    }
    let s = &summary;
    let pct = |n: usize, d: usize| 100.0 * n as f64 / d.max(1) as f64;
    outln!(
        "{}: {} walks with a single failure ({:.1} s each, failure at {}–{} s, worlds: friction {}–{}, servo gain {}–{}, noise {}–{} rad)",
        robot.name,
        s.failure_walks,
        study.seconds,
        study.fail_at_s[0],
        study.fail_at_s[1],
        study.friction[0],
        study.friction[1],
        study.servo_gain[0],
        study.servo_gain[1],
        study.noise_rad[0],
        study.noise_rad[1]
    );
    outln!(
        "  named correctly (module and kind): {} ({:.1} %): fix {}/{}, free {}/{}; wrong {}, missed {}, alarms before the failure {}",
        s.correct,
        pct(s.correct, s.failure_walks),
        s.by_kind[0].0,
        s.by_kind[0].1,
        s.by_kind[1].0,
        s.by_kind[1].1,
        s.wrong,
        s.missed,
        s.early_alarms
    );
    outln!(
        "  delay: median {:.2} s, worst {:.2} s",
        s.median_delay_s,
        s.worst_delay_s
    );
    outln!(
        "  false alarms: {} of {} healthy walks",
        s.false_alarms,
        s.healthy_walks
    );
    Ok(())
}
