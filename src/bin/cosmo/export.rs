//! `cosmo export`: a robot as a model file for another simulator (MuJoCo's MJCF, built by
//! [`cosmo::sim::mjcf`]).

use crate::common::{load_robot, write_file, PhysicsArgs};
use anyhow::Result;

#[derive(clap::Args)]
pub struct Args {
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
}

/// Write the robot's MJCF model under the physics flags to `--out` (default: standard output).
pub fn run(a: Args) -> Result<()> {
    let robot = load_robot(&a.robot)?;
    let xml = cosmo::sim::mjcf::mjcf(&robot, &a.physics.params()?)?;
    match a.out {
        Some(path) => write_file(&path, xml)?,
        None => out!("{xml}"),
    }
    Ok(())
}
