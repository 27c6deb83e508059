//! `cosmo recover`: recover a broken robot (A5): plan, re-learn, detach, re-learn; write the
//! recovery file; run a recovery file's recovery again and check it gives the same report.

use crate::common::{
    evaluate_on, gait_physics, load_gaits, load_robot, read_input, run_on, thread_pool, write_file,
    PhysicsArgs,
};
use anyhow::Result;
use cosmo::cosmo_plan::CosmoState;
use cosmo::recovery::{RecoveryFile, RecoveryInputs};
use std::time::Instant;

/// Options of `cosmo recover`.
#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    #[arg(required_unless_present = "rerun")]
    pub robot: Option<String>,
    /// Its healthy gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    pub gait: Option<String>,
    /// Broken modules, e.g. 1:fix,2:fix.
    #[arg(long, required_unless_present = "rerun")]
    pub fail: Option<String>,
    /// The coverage to reach, percent (default: 2 points under the lowest of
    /// --healthy-runs plans of the healthy robot).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Seed of the plans (and, offset per round, of the learning).
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().seed)]
    pub seed: u64,
    /// RRT iterations per plan.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().plan_iterations)]
    pub iterations: usize,
    /// Chained expansions per RRT iteration.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().expansions)]
    pub max_expansions: usize,
    /// PSO iterations per primitive per re-learning.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().learn_iterations)]
    pub learn_iterations: usize,
    /// PSO swarm size.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().particles)]
    pub particles: usize,
    /// Re-learning rounds per phase at most.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().rounds)]
    pub rounds: usize,
    /// Healthy plans the threshold is computed from.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().healthy_runs)]
    pub healthy_runs: usize,
    /// How far under the lowest healthy coverage the threshold sits, percentage points.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().margin_percent)]
    pub margin: f64,
    /// Simulated seconds per primitive and per fitness evaluation.
    #[arg(long, default_value_t = cosmo::options::RecoverOptions::default().seconds)]
    pub seconds: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the recovery file (the report with its inputs) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the recovery file (JSON, with what --rerun needs) here.
    #[arg(long)]
    pub out: Option<String>,
    /// Run a recovery file's recovery again from its inputs (they replace every flag but
    /// --threads, --json and --out) and check that the report is the same, bit for bit.
    #[arg(long, conflicts_with_all = ["robot", "fail", "gait", "threshold"])]
    pub rerun: Option<String>,
    #[command(flatten)]
    pub physics: PhysicsArgs,
}

/// `cosmo recover`: A5 with progress on stderr.
pub fn run(a: Args) -> Result<()> {
    use cosmo::recovery::run::{recover_robot, RecoveryPhase};
    use cosmo::recovery::RecoveryStep;
    let again = match &a.rerun {
        Some(path) => Some(RecoveryFile::from_json(
            &read_input(path, "recovery file")?,
            path,
        )?),
        None => None,
    };
    let (robot, gaits, failures, config, inputs) = match &again {
        Some(file) => {
            let (robot, gaits, failures, config) = file.setup()?;
            (robot, gaits, failures, config, file.inputs.clone())
        }
        None => {
            let robot = load_robot(a.robot.as_deref().unwrap_or_default())?;
            let gaits = load_gaits(a.gait.as_deref(), &robot)?;
            // The flags as the core's options: the same checks and messages as node's and
            // the browser's.
            let options = cosmo::options::RecoverOptions {
                failures: a.fail.clone().unwrap_or_default(),
                threshold: a.threshold,
                seed: a.seed,
                plan_iterations: a.iterations,
                expansions: a.max_expansions,
                seconds: a.seconds,
                learn_iterations: a.learn_iterations,
                particles: a.particles,
                rounds: a.rounds,
                healthy_runs: a.healthy_runs,
                margin_percent: a.margin,
                always_detach: false,
            };
            let physics = gait_physics(&gaits, &a.physics)?;
            // The core names its option; here it is the flag.
            let (failures, config) =
                options
                    .config(&robot, physics.clone())
                    .map_err(|e| match e {
                        cosmo::Error::Option(o) if o.option == "failures" => {
                            anyhow::anyhow!("--fail: {}", o.message)
                        }
                        e => e.into(),
                    })?;
            let inputs = RecoveryInputs {
                robot_text: robot.to_text(),
                gait: gaits.clone(),
                options,
                physics,
            };
            (robot, gaits, failures, config, inputs)
        }
    };
    let robot = &robot;
    let pool = thread_pool(a.threads)?;
    let parallel =
        |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| run_on(&pool, n, job);
    let mut evaluate = |problem: &cosmo::learn::FitnessProblem, batch: &[Vec<f64>]| {
        evaluate_on(&pool, problem, batch)
    };
    let started = Instant::now();
    let mut step = 0;
    let report = recover_robot(
        robot,
        &gaits,
        &failures,
        &config,
        &parallel,
        &mut evaluate,
        &cosmo::recovery::RecoveryMemo::default(),
        &mut |phase| {
            step += 1;
            let what = match phase {
                RecoveryPhase::HealthyPlan => "planning the healthy robot (threshold)",
                RecoveryPhase::Plan => "planning",
                RecoveryPhase::Relearn => "re-learning every primitive (warm start)",
            };
            eprintln!(
                "recover [{:>6.1} s] step {step}: {what}",
                started.elapsed().as_secs_f64()
            );
        },
    )?;
    let wall_s = started.elapsed().as_secs_f64();
    let file = RecoveryFile {
        report,
        inputs,
        measured: Some(
            serde_json::json!({ "threads": pool.current_num_threads(), "wall_s": wall_s }),
        ),
    };
    let json = file.to_json() + "\n";
    if let Some(path) = &a.out {
        write_file(path, &json)?;
    }
    if let (Some(path), Some(before)) = (&a.rerun, &again) {
        if let Some(at) = before.differs_from(&file.report) {
            anyhow::bail!(
                "{path}: run again, the recovery differs from the file's at {at} (same inputs, \
                 another report: the file was written by another version or edited)"
            );
        }
        eprintln!("{path}: run again from its inputs, the same report bit for bit");
    }
    if a.json {
        out!("{json}");
        return Ok(());
    }
    let report = &file.report;
    let r = &report.recovery;
    if !report.healthy_coverage_percent.is_empty() {
        outln!(
            "threshold {:.2} % (healthy plans: {})",
            r.threshold_percent,
            report
                .healthy_coverage_percent
                .iter()
                .map(|c| format!("{c:.2} %"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for s in &r.steps {
        match s {
            RecoveryStep::Plan {
                detached,
                round,
                coverage_percent,
            } => outln!(
                "  plan{}{}: coverage {coverage_percent:.2} %",
                if *detached { " (detached)" } else { "" },
                if *round > 0 {
                    format!(" after re-learning round {round}")
                } else {
                    String::new()
                }
            ),
            RecoveryStep::Relearn { detached, round } => outln!(
                "  re-learn round {round}{}",
                if *detached { " (detached)" } else { "" }
            ),
            RecoveryStep::Detach {
                modules_before,
                modules_after,
                ..
            } => outln!("  detach: {modules_before} → {modules_after} modules"),
        }
    }
    outln!(
        "{} with {}: {:?} (threshold {:.2} %) in {:.0} s",
        robot.name,
        failures,
        r.outcome,
        r.threshold_percent,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
