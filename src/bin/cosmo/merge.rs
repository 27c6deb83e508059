//! `cosmo merge`: join shard results into the result of the unsharded experiment, checking each
//! is whole and unedited.

use crate::common::read_input;
use crate::experiment::write_outputs;
use anyhow::Result;
use cosmo::study::{merge, ExperimentResults, Sealed};

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    merge_cmd(
        &a.results,
        a.out.as_deref(),
        a.csv.as_deref(),
        a.svg.as_deref(),
    )
}

pub fn merge_cmd(
    files: &[String],
    out: Option<&str>,
    csv: Option<&str>,
    svg: Option<&str>,
) -> Result<()> {
    let mut parts = Vec::new();
    for f in files {
        let t = read_input(f, "results file")?;
        let (r, sealed) = ExperimentResults::from_json(&t, f)?;
        if sealed == Sealed::BeforeDigests {
            eprintln!(
                "{f}: written before results carried digests: its numbers cannot be checked \
                 against hand edits (everything else is checked)"
            );
        }
        parts.push(r);
    }
    let merged = merge(&parts).map_err(anyhow::Error::msg)?;
    write_outputs(&merged, out, csv, svg)
}
