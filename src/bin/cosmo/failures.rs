//! `cosmo failures`: a robot's failure space (E2.2): count, list or sample its failure states.

use crate::common::load_robot;
use anyhow::{bail, Context, Result};
use cosmo::failure::FailureSet;
use cosmo::robot::Robot;

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        robot,
        max_broken,
        kinds,
        count: _,
        list,
        sample,
        seed,
        json,
    } = a;
    failures(
        &load_robot(&robot)?,
        max_broken,
        &kinds,
        list,
        sample,
        seed,
        json,
    )
}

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
