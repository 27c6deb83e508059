//! `cosmo route-summary`: the route study's shards put together (method §11.5): checks that
//! they are of one study and hold every route once, prints the table of docs/results.md (per
//! goal and mode: routes, reached, median time) and the failures where the two ways of coping
//! differ, and draws the times to the goal per failure as SVG.

use crate::common::{read_input, write_file};
use crate::route_study::Results;
use anyhow::{anyhow, bail, Result};
use cosmo::route::{summarise_routes, ModeSummary, RouteCaseResult, RouteMode};
use plotters::prelude::*;

/// Options of `cosmo route-summary`.
#[derive(clap::Args)]
pub struct Args {
    /// The shards' results files (`cosmo route-study --out`).
    #[arg(required = true)]
    files: Vec<String>,
    /// Draw the times to the goal, per failure and goal, here (SVG).
    #[arg(long)]
    svg: Option<String>,
    /// Print the summary as JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the whole study here as one file: its settings, every route and the summary per
    /// goal (what results.html shows).
    #[arg(long)]
    out: Option<String>,
}

/// The whole study in one file (`--out`).
#[derive(serde::Serialize)]
struct Merged<'a> {
    robot: &'a str,
    study: &'a cosmo::route::RouteStudy,
    relearn: Option<(usize, usize)>,
    library: &'a [String],
    #[serde(skip_serializing_if = "Option::is_none")]
    gaits: &'a Option<String>,
    results: &'a [RouteCaseResult],
    goals: &'a [GoalSummary],
}

/// One goal's outcome per mode.
#[derive(serde::Serialize)]
struct GoalSummary {
    goal: [f64; 2],
    modes: Vec<ModeSummary>,
    /// Failures whose recovering route reached the goal and whose carrying-on one did not.
    only_recovering: Vec<String>,
    /// ... and the other way round.
    only_carrying_on: Vec<String>,
}

pub fn run(a: Args) -> Result<()> {
    let mut first: Option<Results> = None;
    let mut results: Vec<RouteCaseResult> = Vec::new();
    let mut shards = Vec::new();
    for path in &a.files {
        let r: Results = cosmo::json::read(&read_input(path, "route study results")?, path)?;
        if r.results.len() != r.routes {
            bail!(
                "{path}: {} of its {} routes done; finish the shard first (run it again)",
                r.results.len(),
                r.routes
            );
        }
        if let Some(f) = &first {
            if (&f.robot, &f.study, f.relearn, &f.library, &f.gaits)
                != (&r.robot, &r.study, r.relearn, &r.library, &r.gaits)
            {
                bail!(
                    "{path}: another route study than {}'s (robot, settings, library or gaits)",
                    a.files[0]
                );
            }
            if f.shard.count != r.shard.count {
                bail!(
                    "{path}: shard {} of {}, the others are of {}",
                    r.shard.index,
                    r.shard.count,
                    f.shard.count
                );
            }
        }
        if shards.contains(&r.shard.index) {
            bail!("{path}: shard {} given twice", r.shard.index);
        }
        shards.push(r.shard.index);
        results.extend(r.results.iter().cloned());
        first.get_or_insert(r);
    }
    let Some(study) = first else {
        bail!("no results file")
    };
    let robot = cosmo::assets::shipped_robot(&study.robot)
        .ok_or_else(|| anyhow!("{}: not a shipped robot", study.robot))??;
    let cases = study.study.cases(&robot)?;
    if shards.len() != study.shard.count {
        bail!(
            "{} of the study's {} shards given",
            shards.len(),
            study.shard.count
        );
    }
    results.sort_by_key(|r| r.case.index);
    if results.len() != cases.len() || results.iter().zip(&cases).any(|(r, c)| r.case != *c) {
        bail!(
            "the shards do not hold the study's {} routes once each",
            cases.len()
        );
    }
    let goals: Vec<GoalSummary> = study
        .study
        .goals
        .iter()
        .map(|&goal| {
            let of: Vec<RouteCaseResult> = results
                .iter()
                .filter(|r| r.case.goal == goal)
                .cloned()
                .collect();
            let reached = |mode: RouteMode, failure: &str| {
                of.iter()
                    .any(|r| r.case.mode == mode && r.case.failure == failure && r.reached)
            };
            let failures: Vec<&str> = of
                .iter()
                .filter(|r| r.case.mode == RouteMode::Recover)
                .map(|r| r.case.failure.as_str())
                .collect();
            let only = |a: RouteMode, b: RouteMode| {
                failures
                    .iter()
                    .filter(|f| reached(a, f) && !reached(b, f))
                    .map(|f| f.to_string())
                    .collect()
            };
            GoalSummary {
                goal,
                modes: summarise_routes(&of),
                only_recovering: only(RouteMode::Recover, RouteMode::CarryOn),
                only_carrying_on: only(RouteMode::CarryOn, RouteMode::Recover),
            }
        })
        .collect();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&goals)?);
    } else {
        outln!("| goal | healthy | recovering on the move | carrying on | only recovering reached | only carrying on reached |");
        outln!("|---|---|---|---|---|---|");
        for g in &goals {
            let cell = |s: &ModeSummary| {
                let median = if s.reached > 0 {
                    format!(", median {:.0} s", s.median_time_s)
                } else {
                    String::new()
                };
                format!("{} of {}{median}", s.reached, s.routes)
            };
            let list = |v: &[String]| {
                if v.is_empty() {
                    "none".to_string()
                } else {
                    v.join(", ")
                }
            };
            outln!(
                "| {},{} | {} | {} | {} | {} | {} |",
                g.goal[0],
                g.goal[1],
                cell(&g.modes[0]),
                cell(&g.modes[1]),
                cell(&g.modes[2]),
                list(&g.only_recovering),
                list(&g.only_carrying_on)
            );
        }
    }
    if let Some(path) = &a.out {
        let merged = Merged {
            robot: &study.robot,
            study: &study.study,
            relearn: study.relearn,
            library: &study.library,
            gaits: &study.gaits,
            results: &results,
            goals: &goals,
        };
        write_file(path, serde_json::to_string_pretty(&merged)? + "\n")?;
    }
    if let Some(path) = &a.svg {
        write_file(path, plot(&study.robot, &study.study.goals, &results)?)?;
    }
    Ok(())
}

/// Per goal a panel: each failure's recovering (blue) and carrying-on (red) route, its time to
/// the goal, or a cross at the top where it did not get there; the healthy route's time as a
/// green line.
fn plot(robot: &str, goals: &[[f64; 2]], results: &[RouteCaseResult]) -> Result<String> {
    let e = |e: DrawingAreaErrorKind<_>| anyhow!("{e}");
    let failures: Vec<String> = {
        let mut f: Vec<String> = Vec::new();
        for r in results.iter().filter(|r| r.case.mode == RouteMode::Recover) {
            if !f.contains(&r.case.failure) {
                f.push(r.case.failure.clone());
            }
        }
        f
    };
    let top = results.iter().map(|r| r.time_s).fold(0.0, f64::max);
    let y_max = (top / 50.0).ceil() * 50.0 + 50.0;
    let mut buf = String::new();
    {
        let legend_band = 190;
        let width = 120 + legend_band + 34 * failures.len() as u32;
        let root = SVGBackend::with_string(&mut buf, (width, 360 * goals.len() as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        for (panel, &goal) in root.split_evenly((goals.len(), 1)).iter().zip(goals) {
            let (panel, key) = panel.split_horizontally(width - legend_band);
            let mut chart = ChartBuilder::on(&panel)
                .caption(
                    format!(
                        "{robot}: routes to ({}, {}), a failure on the way (× at the top: not reached)",
                        goal[0], goal[1]
                    ),
                    ("sans-serif", 16),
                )
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(-0.5f64..(failures.len() as f64 - 0.5), 0f64..y_max)
                .map_err(e)?;
            let label = |x: &f64| {
                let i = x.round();
                match ((x - i).abs() < 1e-6 && i >= 0.0).then(|| failures.get(i as usize)) {
                    Some(Some(f)) => f.clone(),
                    _ => String::new(),
                }
            };
            chart
                .configure_mesh()
                .x_labels(failures.len())
                .x_label_formatter(&label)
                .disable_x_mesh()
                .y_desc("walk time to the goal (s)")
                .y_label_formatter(&|v| format!("{v:.0}"))
                .light_line_style(RGBColor(238, 238, 238))
                .draw()
                .map_err(e)?;
            let here = |mode: RouteMode| {
                results
                    .iter()
                    .filter(move |r| r.case.goal == goal && r.case.mode == mode)
            };
            // The key, in its band right of the plot: no time or cross hides under it.
            let text = ("sans-serif", 12).into_font();
            let row = |i: i32| 46 + 18 * i;
            let green = RGBColor(44, 160, 44);
            if let Some(h) = here(RouteMode::Healthy).next().filter(|h| h.reached) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(-0.5, h.time_s), (failures.len() as f64 - 0.5, h.time_s)],
                        green.stroke_width(2),
                    )))
                    .map_err(e)?;
                key.draw(&PathElement::new(
                    vec![(4, row(0)), (18, row(0))],
                    green.stroke_width(2),
                ))
                .map_err(e)?;
                key.draw(&Text::new(
                    format!("healthy ({:.0} s)", h.time_s),
                    (26, row(0) - 5),
                    text.clone(),
                ))
                .map_err(e)?;
            }
            for (k, (mode, colour, off, name)) in [
                (
                    RouteMode::Recover,
                    RGBColor(31, 119, 180),
                    -0.15,
                    "recovering on the move",
                ),
                (
                    RouteMode::CarryOn,
                    RGBColor(214, 39, 40),
                    0.15,
                    "carrying on",
                ),
            ]
            .into_iter()
            .enumerate()
            {
                let y = row(k as i32 + 1);
                key.draw(&Circle::new((11, y), 4, colour.filled()))
                    .map_err(e)?;
                key.draw(&Text::new(name, (26, y - 5), text.clone()))
                    .map_err(e)?;
                let at = |r: &RouteCaseResult| {
                    let i = failures
                        .iter()
                        .position(|f| *f == r.case.failure)
                        .unwrap_or(0);
                    i as f64 + off
                };
                let style = colour.filled();
                chart
                    .draw_series(
                        here(mode)
                            .filter(|r| r.reached)
                            .map(|r| Circle::new((at(r), r.time_s), 4, style)),
                    )
                    .map_err(e)?;
                chart
                    .draw_series(
                        here(mode)
                            .filter(|r| !r.reached)
                            .map(|r| Cross::new((at(r), y_max - 20.0), 5, colour.stroke_width(2))),
                    )
                    .map_err(e)?;
            }
            let y = row(3);
            key.draw(&Cross::new(
                (11, y),
                5,
                RGBColor(90, 90, 90).stroke_width(2),
            ))
            .map_err(e)?;
            key.draw(&Text::new("not reached", (26, y - 5), text))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(buf)
}
