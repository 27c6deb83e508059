//! `cosmo experiment`: run a failure experiment from its file, whole or one shard, with JSON, CSV
//! and box-plot outputs.

use crate::common::{evaluate_on, read_input, run_on, thread_pool, write_file, PhysicsArgs};
use crate::svg::{box_plot, BoxGroup};
use anyhow::{bail, Context, Result};
use cosmo::cosmo_plan::CosmoState;
use cosmo::recovery::run::RecoveryPhase;
use cosmo::recovery::RecoveryMemo;
use cosmo::study::{
    parse_experiment, run_experiment, to_csv, units_in_order, Checkpoint, ExperimentOverrides,
    ExperimentResults, Resume, Shard, UnitResult,
};
use std::path::Path;
use std::time::Instant;

/// Options of `cosmo experiment`.
#[derive(clap::Args)]
pub struct Args {
    /// The experiment file.
    pub file: String,
    /// Runs per case (and healthy runs), overriding the file.
    #[arg(long)]
    pub runs: Option<usize>,
    /// Base seed, overriding the file.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run only the I-th of N disjoint shards (I from 0); join them with `cosmo merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// RRT iterations per plan, overriding the file (a reduced budget).
    #[arg(long)]
    pub plan_iterations: Option<usize>,
    /// Chained expansions per RRT iteration at most, overriding the file.
    #[arg(long)]
    pub max_expansions: Option<usize>,
    /// T_prim and T_sim (seconds), overriding the file: plans and re-learning both use it.
    #[arg(long)]
    pub primitive_seconds: Option<f64>,
    /// PSO iterations per primitive per re-learning, overriding the file.
    #[arg(long)]
    pub learn_iterations: Option<usize>,
    /// PSO swarm size, overriding the file.
    #[arg(long)]
    pub particles: Option<usize>,
    /// Re-learning rounds per phase at most, overriding the file.
    #[arg(long)]
    pub rounds: Option<usize>,
    /// Whether independent runs go side by side on the pool. `auto` (the default) puts them
    /// side by side when the pool has more threads than a plan's four primitives can use (a
    /// 64-core node), and one at a time, each on every thread, otherwise: then every plan or
    /// re-learning an earlier run already did is reused, where side by side two runs may do the
    /// same work at once. `--parallel-runs` alone means `always`; `--parallel-runs=never` one
    /// at a time. The results are the same either way.
    #[arg(long, value_enum, default_value_t = SideBySide::Auto, num_args = 0..=1,
          require_equals = true, default_missing_value = "always", value_name = "WHEN")]
    pub parallel_runs: SideBySide,
    /// Run only the healthy runs (their plans and the threshold), none of the cases: the
    /// healthy robot's coverage at the file's budget. The results record the experiment with
    /// its cases left out, so they are never mistaken for (or merged with) the whole one.
    #[arg(long)]
    pub healthy_only: bool,
    /// Take the healthy runs from these results (`--healthy-only`'s, or any of the same file's
    /// with the same seed, planning budget, physics and gaits, checked) instead of planning
    /// them again: every shard of a split runs them otherwise.
    #[arg(long, value_name = "RESULTS.json")]
    pub healthy_from: Option<String>,
    #[command(flatten)]
    pub physics: PhysicsArgs,
    /// Write the results (JSON) here (default: standard output).
    #[arg(long)]
    pub out: Option<String>,
    /// Write one CSV row per run here.
    #[arg(long)]
    pub csv: Option<String>,
    /// Draw the box plot (SVG) here.
    #[arg(long)]
    pub svg: Option<String>,
    /// Keep every run in this file as it finishes, and resume from it: after a kill (a batch
    /// job's time limit, a reboot), the same command runs only the unfinished runs, and the
    /// results are those of one uninterrupted run.
    #[arg(long)]
    pub checkpoint: Option<String>,
    /// Reuse what other runs already did: the plans and re-learnings kept in these checkpoints
    /// (of any shard, any experiment). One is reused only where its inputs (robot, failures,
    /// gaits to the bit, seed, budget, physics) are this run's, so the results are those of a
    /// run without it. Shards that share work do it once: the fix-joint and free-joint cases
    /// of one module set plan the same detached robot, and a recovery's first plan is the plan
    /// of the same run without re-learning.
    #[arg(long, value_name = "CHECKPOINT.json")]
    pub memo_from: Vec<String>,
}

/// When runs go side by side (`--parallel-runs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SideBySide {
    /// Side by side when the pool has more than four threads.
    Auto,
    /// Always side by side.
    Always,
    /// Always one at a time.
    Never,
}

/// The most threads one plan keeps busy: an expansion runs its four primitives side by side
/// (method §6), so threads beyond four idle during a plan unless runs go side by side.
pub const PLAN_WIDTH: usize = cosmo::cpg::Primitive::ALL.len();

impl SideBySide {
    /// Whether runs go side by side on a pool of `threads`.
    pub fn on(self, threads: usize) -> bool {
        match self {
            SideBySide::Auto => threads > PLAN_WIDTH,
            SideBySide::Always => true,
            SideBySide::Never => false,
        }
    }
}

/// Write the outputs asked for.
pub fn write_outputs(
    r: &ExperimentResults,
    out: Option<&str>,
    csv: Option<&str>,
    svg: Option<&str>,
) -> Result<()> {
    let json = serde_json::to_string_pretty(r)? + "\n";
    match out {
        Some(p) => write_file(p, &json)?,
        None => out!("{json}"),
    }
    if let Some(p) = csv {
        write_file(p, to_csv(r))?;
    }
    if let Some(p) = svg {
        let mut groups = vec![BoxGroup {
            label: "healthy".into(),
            values: r.healthy.iter().map(|h| h.coverage_percent).collect(),
            after: Vec::new(),
        }];
        for c in &r.cases {
            groups.push(BoxGroup {
                label: c.name.clone(),
                values: c.runs.iter().map(|x| x.before_detaching_percent).collect(),
                after: c
                    .runs
                    .iter()
                    .filter_map(|x| x.after_detaching_percent)
                    .collect(),
            });
        }
        let title = format!(
            "{}: {} {}{}",
            r.experiment.name,
            r.experiment.runs,
            if r.cases.is_empty() {
                "healthy runs"
            } else {
                "runs per case"
            },
            r.shard.map_or(String::new(), |s| format!(
                " (shard {}/{})",
                s.index, s.count
            ))
        );
        let drawing = box_plot(&title, &groups, r.threshold_percent)?;
        write_file(p, drawing)?;
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    let text = read_input(&a.file, "experiment file")?;
    let mut exp = parse_experiment(&text, &a.file)?;
    // The overrides, checked as the file's statements are (the same limits as the browser's).
    ExperimentOverrides {
        runs: a.runs,
        seed: a.seed,
        plan_iterations: a.plan_iterations,
        max_expansions: a.max_expansions,
        primitive_seconds: a.primitive_seconds,
        learn_iterations: a.learn_iterations,
        particles: a.particles,
        rounds: a.rounds,
    }
    .apply(&mut exp)
    .map_err(|e| anyhow::anyhow!("--{e}"))?;
    if a.healthy_only {
        if a.shard.is_some() {
            bail!("--healthy-only runs no case, so there is nothing to shard: drop --shard");
        }
        exp.cases.clear();
    }
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).with_context(|| {
            format!(
                "--shard '{s}': expected I/N with 0 ≤ I < N and N {}",
                cosmo::limits::SHARDS
            )
        })?,
        None => Shard::ALL,
    };
    // The robot: a file beside the experiment (or in a folder under it), else a shipped robot.
    // Never a path out of the experiment's folder: an experiment file someone sends must not
    // read (and echo in its errors) other files of the machine.
    let inside = Path::new(&exp.robot)
        .components()
        .all(|c| matches!(c, std::path::Component::Normal(_)));
    if !inside {
        bail!(
            "{}:{}: robot '{}': expected a shipped robot's name or a robot file beside the \
             experiment (no absolute path, no '..')",
            a.file,
            exp.robot_line,
            exp.robot
        );
    }
    let beside = Path::new(&a.file)
        .parent()
        .unwrap_or(Path::new("."))
        .join(&exp.robot);
    let given = if beside.is_file() {
        let t = read_input(&beside.to_string_lossy(), "robot file")?;
        Some(cosmo::assets::load_robot(&t, &beside.to_string_lossy())?)
    } else {
        None
    };
    let (robot, gaits) = exp.robot_and_gaits(&a.file, given)?;
    exp.check_cases(&robot, &a.file)?;
    // Physics flags override what the gaits were learned with; only a real change is recorded
    // in the experiment (so results without flags are the browser's, byte for byte).
    let recorded = cosmo::learn::recorded_physics(&gaits, "gait file")?;
    let physics = a.physics.over(recorded.clone())?;
    if physics != recorded {
        exp.physics = Some(physics);
    }
    let pool = thread_pool(a.threads)?;
    let parallel =
        |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| run_on(&pool, n, job);
    let evaluate = |problem: &cosmo::learn::FitnessProblem, batch: &[Vec<f64>]| {
        evaluate_on(&pool, problem, batch)
    };
    let side_by_side = a.parallel_runs.on(pool.current_num_threads());
    if side_by_side {
        eprintln!(
            "experiment: runs side by side on {} threads",
            pool.current_num_threads()
        );
    }
    let units = |n: usize, job: &(dyn Fn(usize) -> cosmo::Result<UnitResult> + Sync)| {
        if side_by_side {
            use rayon::prelude::*;
            pool.install(|| (0..n).into_par_iter().map(job).collect())
        } else {
            units_in_order(n, job)
        }
    };
    let run = cosmo::study::ExperimentRun::new(&exp, &robot, &gaits, &a.file)?;
    let mut from = match &a.checkpoint {
        Some(path) if Path::new(path).exists() => {
            let c = Checkpoint::from_json(&read_input(path, "checkpoint")?, path)?;
            c.check_for(&run, shard, path)?;
            eprintln!(
                "experiment: resuming from {path}: {} healthy and {} recovery runs already done",
                c.healthy.iter().flatten().count(),
                c.runs.len()
            );
            Some(c)
        }
        _ => None,
    };
    if let Some(path) = &a.healthy_from {
        let (given, _) = ExperimentResults::from_json(&read_input(path, "results")?, path)?;
        let c = from.get_or_insert_with(|| Checkpoint::new(&run, shard));
        let taken = c
            .take_healthy(&run, &given)
            .map_err(|e| anyhow::anyhow!("--healthy-from {path}: {e}"))?;
        eprintln!("experiment: {taken} healthy runs taken from {path}");
    }
    let store = |c: &Checkpoint| {
        if let Some(path) = &a.checkpoint {
            // A checkpoint that cannot be written costs a resume, not the run.
            if let Err(e) = write_file(path, c.to_json()) {
                eprintln!("experiment: cannot keep the checkpoint: {e:#}");
            }
        }
    };
    let store: Option<&(dyn Fn(&Checkpoint) + Sync)> = a.checkpoint.as_ref().map(|_| &store as _);
    let started = Instant::now();
    let memo = RecoveryMemo::default();
    for path in &a.memo_from {
        let c = Checkpoint::from_json(&read_input(path, "checkpoint")?, path).map_err(|e| {
            anyhow::anyhow!("--memo-from: {e} (expected a file `--checkpoint` wrote)")
        })?;
        let before = memo.sizes();
        memo.restore(&c.memo, &format!("{path}: memo"))?;
        let after = memo.sizes();
        eprintln!(
            "experiment: {} plans and {} re-learnings remembered from {path}",
            after.0 - before.0,
            after.1 - before.1
        );
    }
    let results = run_experiment(
        &exp,
        &robot,
        &gaits,
        shard,
        &parallel,
        &evaluate,
        &units,
        &memo,
        Resume { from, store },
        &|p| {
            eprintln!(
                "experiment [{:>7.1} s] {}/{} runs done; run {}: {}",
                started.elapsed().as_secs_f64(),
                p.done,
                p.total,
                p.unit,
                match p.phase {
                    RecoveryPhase::HealthyPlan => "healthy plan",
                    RecoveryPhase::Plan => "plan",
                    RecoveryPhase::Relearn => "re-learning",
                }
            );
        },
    )?;
    eprintln!(
        "experiment: {} runs in {:.1} s; recovery plans and re-learnings: {} computed, {} reused",
        results.healthy.len() + results.cases.iter().map(|c| c.runs.len()).sum::<usize>(),
        started.elapsed().as_secs_f64(),
        memo.misses(),
        memo.hits()
    );
    write_outputs(
        &results,
        a.out.as_deref(),
        a.csv.as_deref(),
        a.svg.as_deref(),
    )
}
