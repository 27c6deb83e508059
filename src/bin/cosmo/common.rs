//! What the commands share: the physics flags, reading input files (size-capped, UTF-8 checked)
//! and writing outputs whole, robots and gait files by path or shipped name, and the thread
//! pool that runs evaluations and plan expansions in parallel.

use anyhow::{bail, Context, Result};
use cosmo::assets;
use cosmo::cosmo_plan::CosmoState;
use cosmo::cpg::GaitFile;
use cosmo::failure::FailureSet;
use cosmo::robot::Robot;
use cosmo::route::GaitLibrary;
use cosmo::sim::SimParams;

/// The physics flags every simulating command takes; each one given overrides the base physics
/// (the defaults, or what a gait file was learned with).
#[derive(clap::Args)]
pub(crate) struct PhysicsArgs {
    /// Time step, in seconds (default 1/200).
    #[arg(long)]
    dt: Option<f64>,
    /// Solver iterations per step (default 11).
    #[arg(long)]
    solver_iterations: Option<usize>,
    /// Inner Gauss-Seidel passes per solver iteration (default 3).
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
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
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
    /// The defaults with the flags given, checked (see [`PhysicsArgs::over`]).
    pub(crate) fn params(&self) -> Result<SimParams> {
        self.over(SimParams::default())
    }

    /// `base` with the flags given, checked as [`SimParams::validate`] checks before any work
    /// starts: a value out of range names the flag that set it (`--dt: simulation parameter
    /// dt_s = ... is out of range`), whatever else is wrong with the command.
    pub(crate) fn over(&self, base: SimParams) -> Result<SimParams> {
        let p = self.set(base);
        if let Err(e) = p.validate() {
            let cosmo::sim::BuildError::InvalidParam { name, .. } = &e else {
                return Err(e.into());
            };
            return Err(match self.flag_of(name) {
                Some(flag) => anyhow::anyhow!("{flag}: {e}"),
                None => e.into(),
            });
        }
        Ok(p)
    }

    /// The flag that set the physics field `name`, if one was given.
    fn flag_of(&self, name: &str) -> Option<&'static str> {
        match name {
            "dt_s" => self.dt.is_some().then_some("--dt"),
            "solver_iterations" => self.solver_iterations.map(|_| "--solver-iterations"),
            "pgs_iterations" => self.pgs_iterations.map(|_| "--pgs-iterations"),
            "stabilization_iterations" => self
                .stabilization_iterations
                .map(|_| "--stabilization-iterations"),
            "length_unit_m" => self.length_unit.map(|_| "--length-unit"),
            "contact_prediction_m" => self.contact_prediction.map(|_| "--contact-prediction"),
            "contact_natural_frequency_hz" => self.contact_hz.map(|_| "--contact-hz"),
            "ground_contact_natural_frequency_hz" => {
                self.ground_contact_hz.map(|_| "--ground-contact-hz")
            }
            "servo.stiffness_nm_per_rad" | "servo.damping_nms_per_rad" => {
                self.servo_gains.map(|_| "--servo-gains")
            }
            _ => None,
        }
    }

    /// `base` with the flags given, unchecked.
    fn set(&self, base: SimParams) -> SimParams {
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

/// A count that must be at least 1 (0 was silently read as 1).
pub(crate) fn at_least_one(v: usize, flag: &str) -> Result<usize> {
    if v == 0 {
        bail!("{flag} 0: expected at least 1");
    }
    Ok(v)
}

/// The most worker threads a command takes, as a multiple of the machine's cores: more only
/// queue for the same cores (and ten thousand exhaust what the OS gives a process).
pub const MAX_THREADS_PER_CORE: usize = cosmo::limits::THREADS_PER_CORE;

/// The thread count of `--threads` (default: all cores), from 1 to [`MAX_THREADS_PER_CORE`]
/// times the cores.
pub fn thread_count(threads: Option<usize>) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let Some(t) = threads else { return Ok(cores) };
    let most = MAX_THREADS_PER_CORE * cores;
    if t == 0 || t > most {
        bail!(
            "--threads {t}: expected 1 to {most} ({MAX_THREADS_PER_CORE} per core, {cores} cores)"
        );
    }
    Ok(t)
}

/// A rayon pool of `threads` threads (see [`thread_count`]).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if threads.is_some() {
        builder = builder.num_threads(thread_count(threads)?);
    }
    Ok(builder.build()?)
}

/// The planner's [`cosmo::cosmo_plan::Parallel`] map on a pool: the jobs in parallel,
/// results in order.
pub fn run_on(
    pool: &rayon::ThreadPool,
    n: usize,
    job: &(dyn Fn(usize) -> Option<CosmoState> + Sync),
) -> Vec<Option<CosmoState>> {
    use rayon::prelude::*;
    pool.install(|| (0..n).into_par_iter().map(job).collect())
}

/// A learning batch evaluated in parallel on a pool, results in order.
pub fn evaluate_on(
    pool: &rayon::ThreadPool,
    problem: &cosmo::learn::FitnessProblem,
    batch: &[Vec<f64>],
) -> Vec<cosmo::learn::Fitness> {
    use rayon::prelude::*;
    pool.install(|| batch.par_iter().map(|x| problem.evaluate(x)).collect())
}

/// Parse "X,Y".
pub fn parse_point(s: &str, what: &str) -> Result<[f64; 2]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite()))
        .with_context(|| format!("{what}: '{s}' is not a point X,Y in units"))?;
    Ok([v[0], v[1]])
}

/// A gait file from a path, or the shipped gaits of a shipped robot.
pub fn load_gaits(path: Option<&str>, robot: &Robot) -> Result<GaitFile> {
    match path {
        Some(p) => {
            let text = read_input(p, "gait file")?;
            Ok(GaitFile::read_for(&text, p, robot)?)
        }
        None => match cosmo::assets::shipped_gaits(&robot.name) {
            Some(g) => Ok(g?),
            None => bail!(
                "{} is not a shipped robot: give its gaits with --gait GAIT.json",
                robot.name
            ),
        },
    }
}

/// The library of gaits for broken selves (method §11.4) from `--library` paths: each a gait
/// file recording its failures, or a folder whose `.json` gait files recorded for `robot` are
/// taken (in name order; those for other robots are left out). Two files for the same
/// failures are an error naming both.
pub fn load_library(paths: &[String], robot: &Robot) -> Result<GaitLibrary> {
    let mut files = Vec::new();
    for path in paths {
        if std::path::Path::new(path).is_dir() {
            let mut inside = Vec::new();
            for entry in std::fs::read_dir(path)
                .with_context(|| format!("{path}: cannot list the library folder"))?
            {
                let p = entry
                    .with_context(|| format!("{path}: cannot list the library folder"))?
                    .path();
                if p.extension().is_some_and(|e| e == "json") {
                    inside.push(p.to_string_lossy().into_owned());
                }
            }
            inside.sort();
            for p in inside {
                let g = GaitFile::from_json(&read_input(&p, "gait file")?, &p)?;
                if g.robot == robot.name {
                    files.push(p);
                }
            }
        } else {
            files.push(path.clone());
        }
    }
    let mut library = GaitLibrary::default();
    let mut from: Vec<String> = Vec::new();
    for path in files {
        let g = GaitFile::read_for(&read_input(&path, "gait file")?, &path, robot)?;
        let failures = FailureSet::parse(&g.failures, robot)?;
        if failures.is_empty() {
            bail!("{path}: a library gait file records its failures (e.g. \"3:fix\"); this one is healthy");
        }
        if let Some(k) = library.entries.iter().position(|(f, _)| *f == failures) {
            bail!(
                "{path} and {}: two library gait files for {failures}",
                from[k]
            );
        }
        library.entries.push((failures, g));
        from.push(path);
    }
    Ok(library)
}

/// The physics a gait file was learned with, with the physics flags given over it.
pub fn gait_physics(gaits: &GaitFile, flags: &PhysicsArgs) -> Result<SimParams> {
    flags.over(cosmo::learn::recorded_physics(gaits, "gait file")?)
}
