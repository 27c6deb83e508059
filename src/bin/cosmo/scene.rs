//! `cosmo scene`: a robot's physical scene as JSON (bodies, boxes, hinges, excluded contacts).

use crate::common::load_robot;
use anyhow::Result;

#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    robot: String,
}

pub fn run(a: Args) -> Result<()> {
    let Args { robot } = a;
    let r = load_robot(&robot)?;
    outln!(
        "{}",
        serde_json::to_string_pretty(&cosmo::sim::scene::scene(&r))?
    );
    Ok(())
}
