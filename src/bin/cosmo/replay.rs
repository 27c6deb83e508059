//! `cosmo replay`: re-run a planned path from the start and check it ends on its vertex.

use crate::common::{parse_point, read_input};
use anyhow::{bail, Result};
use cosmo::cosmo_plan::PlanFile;

#[derive(clap::Args)]
pub struct Args {
    /// A plan file written by `cosmo plan --out`.
    plan: String,
    /// Replay the path to the vertex nearest X,Y instead of the plan's own path.
    #[arg(long, allow_hyphen_values = true)]
    goal: Option<String>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<std::process::ExitCode> {
    Ok(if replay_cmd(&a.plan, a.goal.as_deref(), a.json)? {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::from(1)
    })
}

/// `cosmo replay PLAN.json [--goal X,Y]`: re-run the path from the start in one simulation and
/// check it ends on the planned vertex, bit for bit.
fn replay_cmd(path: &str, goal: Option<&str>, json: bool) -> Result<bool> {
    let text = read_input(path, "plan file")?;
    let plan = PlanFile::from_json(&text, path)?;
    // The vertex: the given goal's nearest, or the plan's own path's end.
    let target = match goal {
        Some(g) => plan.nearest(parse_point(g, "--goal")?),
        None => match &plan.report.path {
            Some(p) => p.vertex,
            None => bail!("{path}: the plan was planned without a goal (no path): give --goal X,Y"),
        },
    };
    let (r, same) = plan.replay(target)?;
    let planned_hash = &plan.report.vertices[target].pose_hash;
    let planned = [
        plan.report.vertices[target].x,
        plan.report.vertices[target].y,
    ];
    let primitives = &r.primitives;
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "vertex": target,
                "replay": r,
                "planned": {"position": planned, "pose_hash": planned_hash},
                "same_state": same,
            }))?
        );
    } else {
        outln!(
            "replayed {} primitives to vertex {target}: ({:.4}, {:.4}), planned ({:.4}, {:.4}); {}",
            primitives.len(),
            r.position[0],
            r.position[1],
            planned[0],
            planned[1],
            if same {
                "the same state, bit for bit"
            } else {
                "DIFFERENT from the planned state"
            }
        );
    }
    Ok(same)
}
