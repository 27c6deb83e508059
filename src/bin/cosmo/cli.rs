//! The CLI: subcommands, argument parsing, reading files, printing reports.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use cosmo::assets;
use cosmo::cpg::{GaitFile, Primitive};
use cosmo::failure::FailureSet;
use cosmo::learn::OptimizerChoice;
use cosmo::learn::{self, SimulateRequest, SimulationReport};
use cosmo::robot::Robot;
use cosmo::sim::SimParams;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "cosmo",
    version,
    about = "CoSMO Lab: simulate CoSMO modular robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot file and print a summary.
    Check {
        /// A robot file, or the name of a shipped robot (cross, dog, s-shape, snake, caterpillar, lizard).
        robot: String,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print a robot's physical scene as JSON: bodies, boxes, hinges, excluded contact pairs.
    Scene {
        /// A robot file, or the name of a shipped robot.
        robot: String,
    },
    /// Write a robot as a model file for another simulator: MuJoCo's MJCF (its bodies, boxes
    /// and masses, hinge joints, position servos, contact exclusions, ground, friction, gravity
    /// and time step).
    ///
    /// Of the physics flags, --dt sets the model's time step and --servo-gains its actuators'
    /// kp and kv; rapier's solver settings have no MuJoCo counterpart and change nothing.
    Export {
        /// A robot file, or the name of a shipped robot.
        robot: String,
        /// Write MuJoCo's MJCF (the one format so far).
        #[arg(long, required = true)]
        mjcf: bool,
        /// Write the model here (default: standard output).
        #[arg(long)]
        out: Option<String>,
        #[command(flatten)]
        physics: PhysicsArgs,
    },
    /// Simulate a robot under a gait.
    Simulate {
        /// A robot file, or the name of a shipped robot.
        robot: String,
        /// A gait file (JSON), played at the physics it was learned with (physics flags override
        /// it); without it, the default travelling-wave gait runs at the default physics.
        #[arg(long)]
        gait: Option<String>,
        /// The primitive to run (and to measure progress along).
        #[arg(long, default_value = "forward")]
        primitive: Primitive,
        /// Simulated time, in seconds.
        #[arg(long, default_value_t = 15.0)]
        seconds: f64,
        /// Broken modules, e.g. 3:fix,5:free.
        #[arg(long, default_value = "")]
        fail: String,
        /// When the failures happen, in seconds (default: from the start).
        #[arg(long, default_value_t = 0.0)]
        fail_at: f64,
        /// Measure ground penetration too.
        #[arg(long)]
        penetration: bool,
        #[command(flatten)]
        physics: PhysicsArgs,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Learn gaits with PSO (A1) for every primitive (or one), in parallel.
    Learn {
        /// A robot file, or the name of a shipped robot.
        robot: String,
        /// The primitive to learn, or all the robot has (line-shaped robots: forward, backward).
        #[arg(long, default_value = "all")]
        primitive: String,
        /// Swarm size (PSO) or population (CMA-ES).
        #[arg(long, default_value_t = 20)]
        particles: usize,
        /// The optimiser: pso (the thesis's) or cmaes.
        #[arg(long, default_value = "pso", value_parser = ["pso", "cmaes"])]
        optimizer: String,
        /// Iterations per primitive.
        #[arg(long, default_value_t = 200)]
        iterations: usize,
        /// Broken modules, e.g. 3:fix,5:free (present from the start).
        #[arg(long, default_value = "")]
        fail: String,
        /// A gait file to warm-start from (method §5).
        #[arg(long)]
        warm_start: Option<String>,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads for evaluations (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Simulated seconds per evaluation (T_sim).
        #[arg(long, default_value_t = 15.0)]
        seconds: f64,
        /// The fitness's accuracy bar: a run whose hinges separate further (mm) scores the
        /// worst value, like a diverged one.
        #[arg(long, default_value_t = 1.0)]
        max_hinge_separation_mm: f64,
        /// Write the gait file here (default: standard output).
        #[arg(long)]
        out: Option<String>,
        /// Turn off the convergence guard (every new best re-simulated at the reference
        /// physics and at half its step, docs/physics.md).
        #[arg(long)]
        no_guard: bool,
        #[command(flatten)]
        physics: PhysicsArgs,
    },
    /// Plan with the CoSMO RRT (A4): grow a tree of primitive runs, report coverage and paths.
    Plan(crate::plan::PlanArgs),
    /// Re-run a planned path from the start and check it ends on its vertex, bit for bit.
    Replay {
        /// A plan file written by `cosmo plan --out`.
        plan: String,
        /// Replay the path to the vertex nearest X,Y instead of the plan's own path.
        #[arg(long, allow_hyphen_values = true)]
        goal: Option<String>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Plan for the differential-drive robot of E2.9 among a map's polygons.
    PlanDiff(crate::plan::PlanDiffArgs),
    /// A robot's failure space (E2.2): count, list or sample its failure states.
    Failures {
        /// A robot file, or the name of a shipped robot.
        robot: String,
        /// At most this many broken modules at once.
        #[arg(long, default_value_t = 3)]
        max_broken: usize,
        /// The ways a module breaks: fix, free or fix,free.
        #[arg(long, default_value = "fix,free")]
        kinds: String,
        /// Print the count (per number of broken modules too); the default.
        #[arg(long, conflicts_with_all = ["list", "sample"])]
        count: bool,
        /// List every state, in the stable order, as INDEX FAILURES.
        #[arg(long, conflicts_with = "sample")]
        list: bool,
        /// Sample this many distinct states (with --seed), in ascending order.
        #[arg(long)]
        sample: Option<u128>,
        /// Seed of the sample.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Detach a robot's broken modules (A5 step 3), substituting healthy ones where a broken
    /// module holds the robot together; print what happened to each module.
    Detach {
        /// A robot file, or the name of a shipped robot.
        robot: String,
        /// Broken modules, e.g. 0:fix,4:free.
        #[arg(long)]
        fail: String,
        /// Write the new robot file here.
        #[arg(long)]
        out: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Recover a broken robot (A5): plan, re-learn, detach, re-learn, with each step's coverage.
    Recover(crate::plan::RecoverArgs),
    /// Run a failure experiment (robots/experiments/README.md): every case's recovery, every
    /// run, with the healthy runs first; whole or one shard of it.
    Experiment(crate::study::ExperimentArgs),
    /// Join shard results into the result of the unsharded experiment.
    Merge {
        /// The shards' result files.
        #[arg(required = true)]
        results: Vec<String>,
        /// Write the merged results (JSON) here (default: standard output).
        #[arg(long)]
        out: Option<String>,
        /// Write one CSV row per run here.
        #[arg(long)]
        csv: Option<String>,
        /// Draw the box plot (SVG) here.
        #[arg(long)]
        svg: Option<String>,
    },
    /// Compare PSO and CMA-ES on a benchmark function at the same evaluation budget.
    OptimizeBench {
        /// ackley, sphere or rastrigin.
        #[arg(long, default_value = "ackley", value_parser = ["ackley", "sphere", "rastrigin"])]
        function: String,
        /// Dimensions.
        #[arg(long, default_value_t = 32)]
        dim: usize,
        /// Evaluations per run (20 per iteration for both).
        #[arg(long, default_value_t = 4000)]
        evaluations: usize,
        /// Runs (seeds 0..N) per optimiser.
        #[arg(long, default_value_t = 10)]
        runs: u64,
    },
    /// Measure simulation throughput for a robot (default: the 9-module cross), natively.
    Bench {
        /// A robot file, or the name of a shipped robot.
        #[arg(default_value = "cross")]
        robot: String,
        /// How many 15 s evaluations to time.
        #[arg(long, default_value_t = 10)]
        repeats: usize,
        #[command(flatten)]
        physics: PhysicsArgs,
        /// Instead of timing one robot, measure accuracy: every shipped robot, every primitive,
        /// 15 s of its default gait each.
        #[arg(long)]
        accuracy: bool,
        /// Instead, measure learning throughput: the same PSO iterations (20 particles, the
        /// robot's forward primitive) on 1 thread and on --threads, evaluations per second.
        #[arg(long, conflicts_with = "accuracy")]
        learning: bool,
        /// Instead, measure planning: snapshot and nearest-neighbour costs, and a CoSMO plan of
        /// --iterations on 1 thread and on --threads.
        #[arg(long, conflicts_with_all = ["accuracy", "learning"])]
        planning: bool,
        /// Instead, the convergence study: the default waves, shipped gaits and --random
        /// seeded random gaits of every shipped robot at a ladder of physics settings, each
        /// against the reference (docs/physics.md).
        #[arg(long, conflicts_with_all = ["accuracy", "learning", "planning"])]
        convergence: bool,
        /// Random gaits per robot (--convergence).
        #[arg(long, default_value_t = 50)]
        random: usize,
        /// Seed of the random gaits (--convergence).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The settings to compare, as HZ,SOLVER,PGS,STAB separated by ';' (--convergence;
        /// default: the built-in ladder).
        #[arg(long)]
        ladder: Option<String>,
        /// The reference setting, HZ,SOLVER,PGS,STAB (--convergence; default 240,20,4,1).
        #[arg(long)]
        reference: Option<String>,
        /// Do not check the reference against half its step (--convergence).
        #[arg(long)]
        skip_reference_check: bool,
        /// Only these robots, comma-separated (--convergence).
        #[arg(long)]
        robots: Option<String>,
        /// Reuse the outcomes of settings already played in this file (--convergence).
        #[arg(long)]
        reuse: Option<String>,
        /// Write every outcome here as JSON (--convergence).
        #[arg(long)]
        out: Option<String>,
        /// PSO iterations (--learning) or RRT iterations (--planning) per measurement.
        #[arg(long, default_value_t = 10)]
        iterations: usize,
        /// Threads to compare with one (--learning, --planning; default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print the figures as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// The physics flags every simulating command takes; each one given overrides the base physics
/// (the defaults, or what a gait file was learned with).
#[derive(clap::Args)]
pub(crate) struct PhysicsArgs {
    /// Time step, in seconds (default 1/200).
    #[arg(long)]
    dt: Option<f64>,
    /// Solver iterations per step (default 12).
    #[arg(long)]
    solver_iterations: Option<usize>,
    /// Inner Gauss-Seidel passes per solver iteration (default 4).
    #[arg(long)]
    pgs_iterations: Option<usize>,
    /// Stabilisation passes per solver iteration (default 1).
    #[arg(long)]
    stabilization_iterations: Option<usize>,
    /// Warm-start joint impulses (default false).
    #[arg(long)]
    warmstart_joints: Option<bool>,
    /// rapier's length unit, in metres (default 1).
    #[arg(long)]
    length_unit: Option<f64>,
    /// How far ahead rapier generates contacts, in metres (default 0.01).
    #[arg(long)]
    contact_prediction: Option<f64>,
    /// Keep a contact pair's old points while it moves less than 5 cm (default true).
    #[arg(long)]
    contact_recycling: Option<bool>,
    /// Stiffness of module–module contacts as a natural frequency, in Hz (default 30).
    #[arg(long)]
    contact_hz: Option<f64>,
    /// Stiffness of ground contacts as a natural frequency, in Hz (default 60).
    #[arg(long)]
    ground_contact_hz: Option<f64>,
    /// Servo gains kp (N·m/rad), kd (N·m·s/rad), as KP,KD.
    #[arg(long, value_parser = parse_pair)]
    servo_gains: Option<(f64, f64)>,
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or("expected two numbers A,B")?;
    Ok((
        a.trim().parse().map_err(|e| format!("{a}: {e}"))?,
        b.trim().parse().map_err(|e| format!("{b}: {e}"))?,
    ))
}

impl PhysicsArgs {
    /// The defaults with the flags given.
    pub(crate) fn params(&self) -> SimParams {
        self.over(SimParams::default())
    }

    /// `base` with the flags given.
    pub(crate) fn over(&self, base: SimParams) -> SimParams {
        let mut p = base;
        if let Some(dt) = self.dt {
            p.dt_s = dt;
        }
        if let Some(i) = self.solver_iterations {
            p.solver_iterations = i;
        }
        if let Some(i) = self.pgs_iterations {
            p.pgs_iterations = i;
        }
        if let Some(l) = self.length_unit {
            p.length_unit_m = l;
        }
        if let Some(c) = self.contact_prediction {
            p.contact_prediction_m = c;
        }
        if let Some(i) = self.stabilization_iterations {
            p.stabilization_iterations = i;
        }
        if let Some(w) = self.warmstart_joints {
            p.warmstart_joints = w;
        }
        if let Some(c) = self.contact_recycling {
            p.contact_recycling = c;
        }
        if let Some(c) = self.contact_hz {
            p.contact_natural_frequency_hz = c;
        }
        if let Some(c) = self.ground_contact_hz {
            p.ground_contact_natural_frequency_hz = c;
        }
        if let Some((kp, kd)) = self.servo_gains {
            p.servo.stiffness_nm_per_rad = kp;
            p.servo.damping_nms_per_rad = kd;
        }
        p
    }
}

/// Exit status for invalid input (a robot file that does not parse, a bad option value).
const EXIT_INVALID: u8 = 2;

pub fn main() -> ExitCode {
    // Negative numbers are values, not flags, in every subcommand (`--seconds -5` reaches the
    // range check that names it; clap's own hint, "use '-- -5'", would not work). clap does not
    // propagate the setting to subcommands, so it is set on each.
    use clap::{CommandFactory, FromArgMatches};
    let command = Cli::command().mut_subcommands(|c| c.allow_negative_numbers(true));
    let cli = match Cli::from_arg_matches(&command.get_matches()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e:#}");
            ExitCode::from(EXIT_INVALID)
        }
    }
}

/// The largest input file cosmo reads, in bytes (256 MiB): a plan of the largest tree a plan may
/// grow (about a million vertices) fits; `/dev/zero` or a runaway file is refused once it passes
/// this, instead of filling memory.
pub(crate) const MAX_INPUT_BYTES: u64 = cosmo::limits::INPUT_BYTES as u64;

/// Read a user's input file (`what`: "plan file", "gait file", ...) as text: at most
/// [`MAX_INPUT_BYTES`], a UTF-8 byte-order mark dropped, invalid UTF-8 refused with its line and
/// column.
pub(crate) fn read_input(path: &str, what: &str) -> Result<String> {
    use std::io::Read;
    let file = std::fs::File::open(path).with_context(|| format!("{path}: cannot read {what}"))?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{path}: cannot read {what}"))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        bail!(
            "{path}: {what} is larger than {} MiB, the most cosmo reads",
            MAX_INPUT_BYTES >> 20
        );
    }
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    match std::str::from_utf8(body) {
        Ok(s) => Ok(s.to_string()),
        Err(e) => {
            let before = &body[..e.valid_up_to()];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            let column = before.len()
                - before
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |i| i + 1)
                + 1;
            bail!(
                "{path}:{line}:{column}: {what} is not UTF-8 text (byte {:#04x})",
                body[e.valid_up_to()]
            )
        }
    }
}

/// Write an output file whole or not at all: into a temporary file beside it, then renamed over
/// it, so a full disk or a killed run never leaves a partial file that looks whole.
pub(crate) fn write_file(path: &str, contents: impl AsRef<[u8]>) -> Result<()> {
    let target = std::path::Path::new(path);
    if target.exists() && !target.is_file() {
        // A device or a pipe (/dev/stdout, /dev/null): written in place, never replaced.
        return std::fs::write(target, contents).with_context(|| format!("{path}: cannot write"));
    }
    let name = target
        .file_name()
        .with_context(|| format!("{path}: not a file name"))?;
    let tmp = target.with_file_name(format!(
        ".{}.{}.partial",
        name.to_string_lossy(),
        std::process::id()
    ));
    let written = std::fs::write(&tmp, contents).and_then(|()| std::fs::rename(&tmp, target));
    if let Err(e) = written {
        std::fs::remove_file(&tmp).ok();
        return Err(anyhow::Error::new(e).context(format!("{path}: cannot write")));
    }
    Ok(())
}

pub(crate) fn load_robot(arg: &str) -> Result<Robot> {
    if let Some(r) = assets::shipped_robot(arg) {
        if !std::path::Path::new(arg).exists() {
            return Ok(r?);
        }
    }
    if !std::path::Path::new(arg).exists() {
        bail!("{arg}: no such robot file, nor is it a shipped robot");
    }
    let text = read_input(arg, "robot file")?;
    Ok(assets::load_robot(&text, arg)?)
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check { robot, json } => {
            let r = load_robot(&robot)?;
            let groups = r.rigid_groups();
            if json {
                let v = serde_json::json!({
                    "name": r.name,
                    "modules": r.len(),
                    "docks": r.docks.len(),
                    "bodies": groups.bodies,
                    "line_shaped": r.is_line(),
                    "primitives": Primitive::for_robot(&r),
                });
                outln!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                outln!(
                    "{}: {} modules, {} docks, {} rigid bodies, primitives {}",
                    r.name,
                    r.len(),
                    r.docks.len(),
                    groups.bodies,
                    Primitive::for_robot(&r)
                        .iter()
                        .map(|p| p.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        Command::Learn {
            robot,
            primitive,
            particles,
            optimizer,
            iterations,
            fail,
            warm_start,
            seed,
            threads,
            seconds,
            max_hinge_separation_mm,
            out,
            no_guard,
            physics,
        } => {
            let r = load_robot(&robot)?;
            let failures = FailureSet::parse(&fail, &r).context("--fail")?;
            let mut config = cosmo::learn::LearnConfig::new(&r);
            if primitive != "all" {
                let p: Primitive = primitive.parse().map_err(anyhow::Error::msg)?;
                if !Primitive::for_robot(&r).contains(&p) {
                    anyhow::bail!(
                        "{} is line-shaped: it has forward and backward primitives only",
                        r.name
                    );
                }
                config.primitives = vec![p];
            }
            config.optimizer = if optimizer == "cmaes" {
                OptimizerChoice::Cmaes(cosmo::optimize::CmaesParams {
                    population: particles,
                    ..Default::default()
                })
            } else {
                OptimizerChoice::Pso(cosmo::optimize::PsoParams {
                    particles,
                    ..Default::default()
                })
            };
            config.iterations = iterations;
            config.seed = seed;
            config.seconds = seconds;
            config.max_hinge_separation_m = max_hinge_separation_mm * 1e-3;
            config.params = physics.params();
            config.params.validate()?;
            if no_guard {
                config.guard = None;
            }
            if let Some(path) = &warm_start {
                let text = read_input(path, "gait file")?;
                config.warm_start = Some(GaitFile::read_for(&text, path, &r)?);
            }
            let file = learn(&r, &failures, &config, threads, true)?;
            let json = serde_json::to_string_pretty(&file)? + "\n";
            match out {
                Some(path) => crate::cli::write_file(&path, json)?,
                None => out!("{json}"),
            }
        }
        Command::Plan(a) => crate::plan::plan_cmd(a)?,
        Command::Replay { plan, goal, json } => {
            if !crate::plan::replay_cmd(&plan, goal.as_deref(), json)? {
                return Ok(ExitCode::from(1));
            }
        }
        Command::PlanDiff(a) => crate::plan::plan_diff_cmd(a)?,
        Command::Failures {
            robot,
            max_broken,
            kinds,
            count: _,
            list,
            sample,
            seed,
            json,
        } => failures(
            &load_robot(&robot)?,
            max_broken,
            &kinds,
            list,
            sample,
            seed,
            json,
        )?,
        Command::Detach {
            robot,
            fail,
            out,
            json,
        } => {
            let r = load_robot(&robot)?;
            let failures = FailureSet::parse(&fail, &r).context("--fail")?;
            let d = cosmo::recovery::detach(&r, &failures)?;
            let text = d.robot.to_text();
            if let Some(path) = &out {
                crate::cli::write_file(path, &text)?;
            }
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&serde_json::json!({
                        "robot": d.robot.name,
                        "modules": d.robot.len(),
                        "failures": d.failures.to_string(),
                        "fates": d.fates,
                        "new_id": d.new_id,
                        "robot_text": text,
                    }))?
                );
            } else {
                use cosmo::recovery::ModuleFate;
                outln!(
                    "{}: {} of {} modules left{}",
                    d.robot.name,
                    d.robot.len(),
                    r.len(),
                    if d.failures.is_empty() {
                        String::new()
                    } else {
                        format!(", still broken: {}", d.failures)
                    }
                );
                for (m, f) in d.fates.iter().enumerate() {
                    let what = match f {
                        ModuleFate::Stays => continue,
                        ModuleFate::Detached => "detached".to_string(),
                        ModuleFate::Substituted { by } => {
                            format!("substituted by module {by} ({})", r.modules[by.0].label)
                        }
                        ModuleFate::Moved { replaces, to } => {
                            format!("moved to {to} to replace module {replaces}")
                        }
                        ModuleFate::KeptBroken => "kept (broken)".to_string(),
                    };
                    outln!("  module {m} ({}): {what}", r.modules[m].label);
                }
                if out.is_none() {
                    out!("{text}");
                }
            }
        }
        Command::Recover(a) => crate::plan::recover_cmd(a)?,
        Command::Experiment(a) => crate::study::experiment_cmd(a)?,
        Command::Merge {
            results,
            out,
            csv,
            svg,
        } => crate::study::merge_cmd(&results, out.as_deref(), csv.as_deref(), svg.as_deref())?,
        Command::OptimizeBench {
            function,
            dim,
            evaluations,
            runs,
        } => optimize_bench(&function, dim, evaluations, runs)?,
        Command::Export {
            robot,
            mjcf: _,
            out,
            physics,
        } => crate::export::export_cmd(&load_robot(&robot)?, out.as_deref(), &physics.params())?,
        Command::Scene { robot } => {
            let r = load_robot(&robot)?;
            outln!(
                "{}",
                serde_json::to_string_pretty(&cosmo::sim::scene::scene(&r))?
            );
        }
        Command::Simulate {
            robot,
            gait,
            primitive,
            seconds,
            fail,
            fail_at,
            penetration,
            physics,
            json,
        } => {
            let r = load_robot(&robot)?;
            let failures = FailureSet::parse(&fail, &r).context("--fail")?;
            let mut req = SimulateRequest::new(r);
            req.primitive = primitive;
            req.seconds = seconds;
            req.failures = failures;
            req.fail_at_s = fail_at;
            cosmo::limits::SIMULATE_SECONDS.check("seconds", seconds)?;
            if fail_at > seconds {
                // A failure after the end would never happen, yet the report would list it.
                bail!("--fail-at {fail_at}: after the end of the {seconds} s simulation");
            }
            if let Some(path) = gait {
                let text = read_input(&path, "gait file")?;
                let file = GaitFile::read_for(&text, &path, &req.robot)?;
                // The file's physics, then the flags over it.
                req = req
                    .with_gait_file(&file, primitive)
                    .with_context(|| format!("gait file {path}"))?;
            }
            req.params = physics.over(req.params);
            req.params.track_penetration = penetration;
            let report = learn::simulate(&req)?;
            if json {
                outln!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_report(&report);
            }
        }
        Command::Bench {
            convergence: true,
            random,
            seed,
            ladder,
            reference,
            skip_reference_check,
            robots,
            reuse,
            out,
            threads,
            physics,
            ..
        } => {
            use crate::convergence::{Options, Setting, LADDER, REFERENCE};
            let ladder = match ladder {
                Some(l) => l.split(';').map(Setting::parse).collect::<Result<_>>()?,
                None => LADDER.to_vec(),
            };
            let reference = reference.as_deref().map_or(Ok(REFERENCE), Setting::parse)?;
            crate::convergence::convergence(&Options {
                random,
                seed,
                ladder,
                reference,
                skip_reference_check,
                threads,
                reuse,
                out,
                robots: robots
                    .map(|r| r.split(',').map(|s| s.trim().to_string()).collect())
                    .unwrap_or_default(),
                base: physics.params(),
            })?
        }
        Command::Bench {
            physics,
            accuracy: true,
            json,
            ..
        } => accuracy_matrix(physics.params(), json)?,
        Command::Bench {
            robot,
            planning: true,
            iterations,
            threads,
            json,
            ..
        } => crate::plan::bench_planning(
            &load_robot(&robot)?,
            at_least_one(iterations, "--iterations")?,
            threads,
            json,
        )?,
        Command::Bench {
            robot,
            physics,
            learning: true,
            iterations,
            threads,
            json,
            ..
        } => bench_learning(
            &load_robot(&robot)?,
            at_least_one(iterations, "--iterations")?,
            threads,
            physics.params(),
            json,
        )?,
        Command::Bench {
            robot,
            repeats,
            physics,
            json,
            ..
        } => bench(
            &load_robot(&robot)?,
            at_least_one(repeats, "--repeats")?,
            physics.params(),
            json,
        )?,
    }
    Ok(ExitCode::SUCCESS)
}

/// A count that must be at least 1 (0 was silently read as 1).
fn at_least_one(v: usize, flag: &str) -> Result<usize> {
    if v == 0 {
        bail!("{flag} 0: expected at least 1");
    }
    Ok(v)
}

fn print_report(r: &SimulationReport) {
    outln!(
        "{} {}{} for {:.2} s ({} steps of {:.4} s){}",
        r.robot,
        r.primitive,
        if r.default_gait {
            " (default travelling wave)"
        } else {
            ""
        },
        r.seconds,
        r.steps,
        r.dt_s,
        if r.failures.is_empty() {
            String::new()
        } else {
            format!(", failures {} at {} s", r.failures, r.fail_at_s)
        }
    );
    outln!(
        "  displacement ({:+.3}, {:+.3}) units, progress {:+.3} units, position ({:.3}, {:.3})",
        r.displacement[0],
        r.displacement[1],
        r.progress,
        r.position[0],
        r.position[1]
    );
    let a = &r.accuracy;
    outln!(
        "  hinge separation max {:.3} mm; servo tracking error max {:.3} rad, rms {:.3} rad",
        a.max_hinge_separation_m * 1e3,
        a.max_tracking_error_rad,
        a.rms_tracking_error_rad
    );
    match &r.divergence {
        Some(d) => outln!("  DIVERGED: {d}"),
        None => outln!("  stable"),
    }
}

fn bench(robot: &Robot, repeats: usize, params: SimParams, json: bool) -> Result<()> {
    let mut req = SimulateRequest::new(robot.clone());
    req.params = params;
    let mut times = Vec::with_capacity(repeats);
    // One warm-up evaluation, then the timed ones.
    let r = learn::evaluate(&req)?;
    for _ in 0..repeats {
        let t0 = Instant::now();
        learn::evaluate(&req)?;
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let throughput = req.seconds / median;
    let [pairs, touching, manifolds, points] = learn::contact_profile(&req)?;
    let groups = robot.rigid_groups();
    if json {
        let v = serde_json::json!({
            "robot": robot.name,
            "repeats": repeats,
            "dt_s": req.params.dt_s,
            "solver_iterations": req.params.solver_iterations,
            "steps": r.steps,
            "median_ms_per_evaluation": median * 1e3,
            "min_ms_per_evaluation": times[0] * 1e3,
            "max_ms_per_evaluation": times[times.len() - 1] * 1e3,
            "simulated_seconds_per_wall_second": throughput,
            "us_per_step": median / r.steps as f64 * 1e6,
            "mean_contact_pairs": pairs,
            "mean_touching_pairs": touching,
            "mean_manifolds": manifolds,
            "mean_contact_points": points,
            "max_hinge_separation_mm": r.accuracy.max_hinge_separation_m * 1e3,
            "max_tracking_error_rad": r.accuracy.max_tracking_error_rad,
            "rms_tracking_error_rad": r.accuracy.rms_tracking_error_rad,
            "progress_units": r.progress,
            "diverged": r.diverged,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "{}: {} bodies, dt = {:.4} s, {} solver iterations, {} steps per {:.0} s evaluation",
            robot.name,
            groups.bodies,
            req.params.dt_s,
            req.params.solver_iterations,
            r.steps,
            req.seconds
        );
        outln!(
            "  wall time per evaluation: median {:.2} ms (min {:.2}, max {:.2}) over {} runs",
            median * 1e3,
            times[0] * 1e3,
            times[times.len() - 1] * 1e3,
            repeats
        );
        outln!(
            "  throughput: {:.0} simulated seconds per wall second ({:.1} µs per step)",
            throughput,
            median / r.steps as f64 * 1e6
        );
        outln!(
            "  contacts per step: {pairs:.1} collider pairs, {touching:.1} touching, {manifolds:.1} manifolds, {points:.1} points"
        );
        outln!(
            "  accuracy: hinge separation max {:.3} mm; tracking error max {:.3} rad, rms {:.3} rad; progress {:+.3} units{}",
            r.accuracy.max_hinge_separation_m * 1e3,
            r.accuracy.max_tracking_error_rad,
            r.accuracy.rms_tracking_error_rad,
            r.progress,
            if r.diverged { " (DIVERGED)" } else { "" }
        );
    }
    Ok(())
}

fn accuracy_matrix(params: SimParams, json: bool) -> Result<()> {
    let mut rows = Vec::new();
    let t0 = Instant::now();
    for name in cosmo::robot::builtin_names() {
        let robot = load_robot(name)?;
        for &p in Primitive::for_robot(&robot) {
            let mut req = SimulateRequest::new(robot.clone());
            req.primitive = p;
            req.params = params.clone();
            req.params.track_penetration = true;
            let r = learn::evaluate(&req)?;
            rows.push((name, p, r));
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let worst = |f: &dyn Fn(&learn::Evaluation) -> f64| {
        rows.iter().map(|(_, _, r)| f(r)).fold(0.0, f64::max)
    };
    let max_sep = worst(&|r| r.accuracy.max_hinge_separation_m);
    let max_pen = worst(&|r| r.accuracy.max_penetration_m);
    if json {
        let cases: Vec<_> = rows
            .iter()
            .map(|(n, p, r)| serde_json::json!({"robot": n, "primitive": p, "evaluation": r}))
            .collect();
        let v = serde_json::json!({
            "dt_s": params.dt_s,
            "solver_iterations": params.solver_iterations,
            "max_hinge_separation_mm": max_sep * 1e3,
            "max_penetration_mm": max_pen * 1e3,
            "wall_s": wall,
            "cases": cases,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!(
        "dt = {:.5} s, {} solver iterations, contact prediction {} mm: every shipped robot, every primitive, 15 s",
        params.dt_s,
        params.solver_iterations,
        params.contact_prediction_m * 1e3
    );
    outln!("  robot        primitive  progress  hinge sep  penetration  tracking rms/max");
    for (n, p, r) in &rows {
        outln!(
            "  {:<12} {:<9} {:>+8.3}  {:>6.3} mm  {:>8.3} mm  {:.3}/{:.3} rad{}",
            n,
            p.name(),
            r.progress,
            r.accuracy.max_hinge_separation_m * 1e3,
            r.accuracy.max_penetration_m * 1e3,
            r.accuracy.rms_tracking_error_rad,
            r.accuracy.max_tracking_error_rad,
            if r.diverged { "  DIVERGED" } else { "" }
        );
    }
    outln!(
        "  worst: hinge separation {:.3} mm, penetration {:.3} mm; {:.1} s wall for {} runs",
        max_sep * 1e3,
        max_pen * 1e3,
        wall,
        rows.len()
    );
    Ok(())
}

/// Run the learning loop with batches evaluated in parallel on a rayon pool of `threads`
/// threads (each candidate independently, results in order: the same file for any count),
/// and a progress bar on stderr.
fn learn(
    robot: &Robot,
    failures: &FailureSet,
    config: &cosmo::learn::LearnConfig,
    threads: Option<usize>,
    show_progress: bool,
) -> Result<GaitFile> {
    use indicatif::{ProgressBar, ProgressStyle};
    let pool = crate::plan::thread_pool(threads)?;
    let total = (config.primitives.len() * config.iterations) as u64;
    let bar = if show_progress {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>9} [{bar:30}] {pos}/{len} iterations, best {msg}, {elapsed} elapsed, ETA {eta}",
        )?
        .progress_chars("=> "),
    );
    let started = Instant::now();
    let mut evaluate = |problem: &cosmo::learn::FitnessProblem, batch: &[Vec<f64>]| {
        crate::plan::evaluate_on(&pool, problem, batch)
    };
    let mut report = |p: cosmo::learn::LearnProgress| {
        let rate = p.evaluations as f64 / started.elapsed().as_secs_f64().max(1e-9);
        bar.set_prefix(p.primitive.name());
        bar.set_message(format!("{:+.3} units, {rate:.1} evaluations/s", p.best));
        bar.inc(1);
    };
    let file = cosmo::learn::learn(robot, failures, config, &mut evaluate, &mut report)?;
    bar.finish();
    Ok(file)
}

/// `cosmo failures`: count, list or sample a robot's failure space.
fn failures(
    robot: &Robot,
    max_broken: usize,
    kinds: &str,
    list: bool,
    sample: Option<u128>,
    seed: u64,
    json: bool,
) -> Result<()> {
    use cosmo::failure::{FailureKind, FailureSpace};
    let kinds: Vec<FailureKind> = kinds
        .split(',')
        .map(|k| match k.trim() {
            "fix" => Ok(FailureKind::Fix),
            "free" => Ok(FailureKind::Free),
            other => Err(anyhow::anyhow!(
                "--kinds: unknown failure kind '{other}' (expected fix, free or fix,free)"
            )),
        })
        .collect::<Result<_>>()?;
    let space =
        FailureSpace::new(robot.len(), &kinds, max_broken).context("--max-broken/--kinds")?;
    // A listing or sample is held in memory: at most this many states (a million lines of
    // output; the cross's whole space with three broken modules is 2 025).
    const MOST: u128 = 1_000_000;
    if list && space.count() > MOST {
        bail!(
            "--list: the space has {} states, more than {MOST} to list: --sample some, or lower \
             --max-broken",
            space.count()
        );
    }
    if let Some(n) = sample {
        if n == 0 || n > MOST {
            bail!("--sample {n}: expected 1 to {MOST} states");
        }
    }
    let show = |i: u128| -> Result<(u128, String)> {
        let state = space.state(i).context("index past the end")?;
        Ok((i, FailureSet::new(state, robot)?.to_string()))
    };
    let states: Option<Vec<(u128, String)>> = if list {
        Some((0..space.count()).map(show).collect::<Result<_>>()?)
    } else if let Some(n) = sample {
        Some(
            space
                .sample(n, seed)
                .into_iter()
                .map(show)
                .collect::<Result<_>>()?,
        )
    } else {
        None
    };
    let per_size: Vec<u128> = (0..=max_broken).map(|i| space.count_with(i)).collect();
    if json {
        let mut v = serde_json::json!({
            "robot": robot.name,
            "modules": robot.len(),
            "kinds": space.kinds().iter().map(|k| k.name()).collect::<Vec<_>>(),
            "max_broken": max_broken,
            "count": space.count().to_string(),
            "count_by_broken": per_size.iter().map(|c| c.to_string()).collect::<Vec<_>>(),
        });
        if let Some(s) = &states {
            v["states"] = s
                .iter()
                .map(|(i, f)| serde_json::json!({"index": i.to_string(), "failures": f}))
                .collect();
            if sample.is_some() {
                v["seed"] = seed.into();
            }
        }
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else if let Some(s) = states {
        for (i, f) in s {
            outln!("{i}\t{}", if f.is_empty() { "healthy" } else { &f });
        }
    } else {
        outln!(
            "{}: {} modules, kinds {}, at most {max_broken} broken: {} failure states (E2.2)",
            robot.name,
            robot.len(),
            space
                .kinds()
                .iter()
                .map(|k| k.name())
                .collect::<Vec<_>>()
                .join(","),
            space.count()
        );
        for (i, c) in per_size.iter().enumerate() {
            outln!("  {i} broken: {c}");
        }
    }
    Ok(())
}

/// Learning throughput: the same seeded PSO iterations on one thread and on `threads`, with
/// the check that both give the same gait file.
fn bench_learning(
    robot: &Robot,
    iterations: usize,
    threads: Option<usize>,
    params: cosmo::sim::SimParams,
    json: bool,
) -> Result<()> {
    let threads = crate::plan::thread_count(threads)?;
    let mut config = cosmo::learn::LearnConfig::new(robot);
    config.primitives = vec![Primitive::Forward];
    config.iterations = iterations;
    config.params = params;
    let mut rows = Vec::new();
    let mut files = Vec::new();
    for t in [1, threads] {
        let started = Instant::now();
        let file = learn(robot, &FailureSet::healthy(), &config, Some(t), false)?;
        let wall = started.elapsed().as_secs_f64();
        let evaluations: u64 = file.primitives.values().map(|g| g.evaluations).sum();
        rows.push((t, evaluations, wall, evaluations as f64 / wall));
        files.push(file);
    }
    let speedup = rows[1].3 / rows[0].3;
    let same = files[0] == files[1];
    if json {
        let runs: Vec<_> = rows
            .iter()
            .map(|&(t, e, w, r)| {
                serde_json::json!({"threads": t, "evaluations": e, "wall_s": w,
                    "evaluations_per_s": r})
            })
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "robot": robot.name, "runs": runs, "speedup": speedup, "same_gait_file": same,
            }))?
        );
    } else {
        outln!(
            "{}: PSO, 20 particles × {iterations} iterations of the forward gait (15 s evaluations)",
            robot.name
        );
        for &(t, e, w, r) in &rows {
            outln!("  {t} thread(s): {e} evaluations in {w:.2} s, {r:.2} evaluations/s");
        }
        outln!(
            "  speedup {speedup:.2}× with {threads} threads; same gait file: {}",
            if same { "yes" } else { "NO" }
        );
    }
    if !same {
        anyhow::bail!("the gait file depends on the thread count");
    }
    Ok(())
}

/// The most dimensions `optimize-bench` takes: the thesis's benchmark has 32, and CMA-ES keeps a
/// dim × dim covariance (8 MB at 1000).
const MAX_BENCH_DIM: usize = cosmo::limits::BENCH_DIM.hi as usize;

fn optimize_bench(function: &str, dim: usize, evaluations: usize, runs: u64) -> Result<()> {
    use cosmo::optimize::functions::{ackley, rastrigin, sphere};
    if !(1..=MAX_BENCH_DIM).contains(&dim) {
        bail!("--dim {dim}: expected 1 to {MAX_BENCH_DIM} dimensions");
    }
    if evaluations < 20 {
        bail!("--evaluations {evaluations}: at least 20 (one iteration of 20 candidates)");
    }
    if !(1..=10_000).contains(&runs) {
        bail!("--runs {runs}: expected 1 to 10000 seeds");
    }
    let (f, r): (fn(&[f64]) -> f64, f64) = match function {
        "sphere" => (sphere, 5.12),
        "rastrigin" => (rastrigin, 5.12),
        _ => (ackley, 32.768),
    };
    let iterations = evaluations / 20;
    outln!(
        "{function} in {dim} dimensions on [-{r}, {r}], {} evaluations per run (20 per iteration), {runs} seeds",
        iterations * 20
    );
    for choice in [
        OptimizerChoice::Pso(cosmo::optimize::PsoParams::default()),
        OptimizerChoice::Cmaes(cosmo::optimize::CmaesParams {
            population: 20,
            ..Default::default()
        }),
    ] {
        let mut finals = Vec::new();
        for seed in 0..runs {
            let mut o = choice.build(vec![-r; dim], vec![r; dim], seed, None)?;
            for _ in 0..iterations {
                let fit: Vec<f64> = o.ask()?.iter().map(|x| -f(x)).collect();
                o.tell(&fit)?;
            }
            finals.push(-o.best().map_or(f64::INFINITY, |b| b.fitness));
        }
        finals.sort_by(f64::total_cmp);
        let mean = finals.iter().sum::<f64>() / finals.len() as f64;
        outln!(
            "  {:<6} best value: median {:.3e}, mean {:.3e}, best {:.3e}, worst {:.3e}",
            choice.name(),
            finals[finals.len() / 2],
            mean,
            finals[0],
            finals[finals.len() - 1]
        );
    }
    Ok(())
}
