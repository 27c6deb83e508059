//! `cosmo detach`: detach a robot's broken modules (A5 step 3), substituting healthy ones where
//! a broken module holds the robot together.

use crate::common::{load_robot, write_file};
use anyhow::{Context, Result};
use cosmo::failure::FailureSet;

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        robot,
        fail,
        out,
        json,
    } = a;
    let r = load_robot(&robot)?;
    let failures = FailureSet::parse(&fail, &r).context("--fail")?;
    let d = cosmo::recovery::detach(&r, &failures)?;
    let text = d.robot.to_text();
    if let Some(path) = &out {
        write_file(path, &text)?;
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
    Ok(())
}
