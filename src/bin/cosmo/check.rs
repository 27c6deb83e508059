//! `cosmo check`: validate a robot file and print a summary.

use crate::common::load_robot;
use anyhow::Result;
use cosmo::cpg::Primitive;

#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot (cross, dog, s-shape, snake, caterpillar, lizard).
    robot: String,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args { robot, json } = a;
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
    Ok(())
}
