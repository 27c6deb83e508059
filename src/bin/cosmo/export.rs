//! `cosmo export`: a robot as a model file for another simulator (MuJoCo's MJCF, built by
//! [`cosmo::sim::mjcf`]).

use anyhow::Result;
use cosmo::robot::Robot;
use cosmo::sim::SimParams;

/// Write `robot`'s MJCF model under `params` to `out` (default: standard output).
pub fn export_cmd(robot: &Robot, out: Option<&str>, params: &SimParams) -> Result<()> {
    let xml = cosmo::sim::mjcf::mjcf(robot, params)?;
    match out {
        Some(path) => crate::cli::write_file(path, xml)?,
        None => out!("{xml}"),
    }
    Ok(())
}
