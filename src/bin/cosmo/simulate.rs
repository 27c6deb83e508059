//! `cosmo simulate`: a robot under a gait (or the default wave), with its report.

use crate::common::{load_robot, read_input, PhysicsArgs};
use anyhow::{bail, Context, Result};
use cosmo::cpg::{GaitFile, Primitive};
use cosmo::failure::FailureSet;
use cosmo::learn::{self, SimulateRequest, SimulationReport};

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        robot,
        gait,
        primitive,
        seconds,
        fail,
        fail_at,
        penetration,
        physics,
        json,
    } = a;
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
    req.params = physics.over(req.params)?;
    req.params.track_penetration = penetration;
    let report = learn::simulate(&req)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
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
