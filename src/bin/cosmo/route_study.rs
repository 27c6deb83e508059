//! `cosmo route-study`: the route study (method §11.5): every single failure of a robot on
//! routes to goals in perturbed worlds, recovering on the move against carrying on, healthy
//! routes as the baseline; one shard of it, kept in its results file as each route finishes
//! and resumed from it.

use crate::common::{
    gait_physics, load_gaits, load_library, load_robot, parse_point, thread_pool, write_file,
    PhysicsArgs,
};
use anyhow::{bail, Result};
use cosmo::cosmo_plan::CosmoState;
use cosmo::cpg::GaitFile;
use cosmo::failure::FailureSet;
use cosmo::route::{route, summarise_routes, ModeSummary, RouteCaseResult, RouteMode, RouteStudy};
use cosmo::study::Shard;
use serde::{Deserialize, Serialize};

/// Options of `cosmo route-study`.
#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    robot: String,
    /// Its healthy gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    gait: Option<String>,
    /// Gaits learned for a broken self (a gait file recording its failures), or a folder of
    /// them (robots/gaits/library); repeat for more.
    #[arg(long)]
    library: Vec<String>,
    /// The goals, X,Y;X,Y (units).
    #[arg(long, default_value = "30,0;0,30", allow_hyphen_values = true)]
    goals: String,
    /// Seed of the worlds, the failure times and the routes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// RRT iterations per plan.
    #[arg(long, default_value_t = RouteStudy::default().iterations)]
    iterations: usize,
    /// Expansions chained per iteration.
    #[arg(long, default_value_t = RouteStudy::default().expansions)]
    max_expansions: usize,
    /// Simulated seconds per primitive (T_prim).
    #[arg(long, default_value_t = RouteStudy::default().seconds)]
    seconds: f64,
    /// Primitives a route may walk before it gives up.
    #[arg(long, default_value_t = RouteStudy::default().max_primitives)]
    max_primitives: usize,
    /// Re-learn a named failure's gaits on the move where the library has none, with this
    /// many particles (default: no re-learning; the recovering robot then plans with its
    /// healthy gaits for the broken model).
    #[arg(long)]
    relearn_particles: Option<usize>,
    /// ... and this many iterations per primitive (default 20).
    #[arg(long)]
    relearn_iterations: Option<usize>,
    /// Run only the I-th of N disjoint shards (route i is shard i mod N's).
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// The results file: written as each route finishes, and resumed from if it exists.
    #[arg(long)]
    out: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    physics: PhysicsArgs,
}

/// A route study's results file (one shard's).
#[derive(Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct Results {
    pub(crate) robot: String,
    pub(crate) study: RouteStudy,
    /// The re-learning budget on the move (particles, iterations), if any.
    pub(crate) relearn: Option<(usize, usize)>,
    /// The library's failure sets.
    pub(crate) library: Vec<String>,
    /// The healthy gaits and the library's, together
    /// ([`cosmo::route::GaitLibrary::fingerprint_with`]); absent in files written before it
    /// was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) gaits: Option<String>,
    pub(crate) shard: Shard,
    /// Routes of this shard.
    pub(crate) routes: usize,
    pub(crate) results: Vec<RouteCaseResult>,
    pub(crate) summary: Vec<ModeSummary>,
}

pub fn run(a: Args) -> Result<()> {
    use rayon::prelude::*;
    let robot = &load_robot(&a.robot)?;
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    let library = load_library(&a.library, robot)?;
    let goals = a
        .goals
        .split(';')
        .map(|g| parse_point(g, "--goals"))
        .collect::<Result<Vec<_>>>()?;
    let shard = match Shard::parse(&a.shard) {
        Some(s) => s,
        None => bail!("--shard '{}': expected I/N with 0 ≤ I < N", a.shard),
    };
    let study = RouteStudy {
        seed: a.seed,
        goals,
        iterations: a.iterations,
        expansions: a.max_expansions,
        seconds: a.seconds,
        params: gait_physics(&gaits, &a.physics)?,
        max_primitives: a.max_primitives,
        ..RouteStudy::default()
    };
    let relearn = match (a.relearn_particles, a.relearn_iterations) {
        (None, None) => None,
        (p, i) => Some((p.unwrap_or(12), i.unwrap_or(20))),
    };
    let cases: Vec<_> = study
        .cases(robot)?
        .into_iter()
        .filter(|c| shard.owns(c.index))
        .collect();
    for c in &cases {
        study.config(robot, c)?;
    }
    let mut file = Results {
        robot: robot.name.clone(),
        study: study.clone(),
        relearn,
        library: library.entries.iter().map(|(f, _)| f.to_string()).collect(),
        gaits: Some(library.fingerprint_with(&gaits)),
        shard,
        routes: cases.len(),
        results: Vec::new(),
        summary: Vec::new(),
    };
    if let Ok(text) = std::fs::read_to_string(&a.out) {
        let old: Results = cosmo::json::read(&text, &a.out)?;
        if (&old.robot, &old.study, old.relearn, &old.library, old.shard)
            != (
                &file.robot,
                &file.study,
                file.relearn,
                &file.library,
                file.shard,
            )
        {
            bail!(
                "{}: results of another route study (robot, settings, library or shard); give another --out",
                a.out
            );
        }
        if old.gaits != file.gaits {
            bail!(
                "{}: results of the same study with other gaits (its healthy gaits or library are not these); give another --out",
                a.out
            );
        }
        file.results = old.results;
        eprintln!(
            "route-study: resuming {}: {} of {} routes done",
            a.out,
            file.results.len(),
            file.routes
        );
    }
    let pool = thread_pool(a.threads)?;
    let parallel = |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| {
        pool.install(|| (0..n).into_par_iter().map(job).collect())
    };
    for case in &cases {
        if file.results.iter().any(|r| r.case.index == case.index) {
            continue;
        }
        let config = study.config(robot, case)?;
        let mut relearn_fn = |robot: &cosmo::robot::Robot,
                              failures: &FailureSet,
                              healthy: &GaitFile|
         -> cosmo::Result<GaitFile> {
            let (particles, iterations) = relearn.unwrap_or((12, 20));
            let mut lc = cosmo::learn::LearnConfig::new(robot);
            lc.optimizer = cosmo::learn::OptimizerChoice::Pso(cosmo::optimize::PsoParams {
                particles,
                ..Default::default()
            });
            lc.iterations = iterations;
            lc.seed = case.seed;
            lc.seconds = study.seconds;
            lc.params = study.params.clone();
            lc.warm_start = Some(healthy.clone());
            cosmo::learn::learn(
                robot,
                failures,
                &lc,
                &mut |problem, batch| crate::common::evaluate_on(&pool, problem, batch),
                &mut |_| {},
            )
        };
        let learn_now = relearn.is_some() && case.mode == RouteMode::Recover;
        let started = std::time::Instant::now();
        let report = route(
            robot,
            &gaits,
            &library,
            &config,
            &parallel,
            None,
            learn_now.then_some(&mut relearn_fn as _),
        )?;
        let result = RouteCaseResult::of(case, &report);
        eprintln!(
            "route-study: route {} ({:?}, {}, goal {:?}): {} in {:.0} s of walk, {:.0} s here",
            case.index,
            case.mode,
            if case.failure.is_empty() {
                "healthy"
            } else {
                &case.failure
            },
            case.goal,
            if result.reached {
                "reached"
            } else {
                "not reached"
            },
            result.time_s,
            started.elapsed().as_secs_f64()
        );
        file.results.push(result);
        file.results.sort_by_key(|r| r.case.index);
        file.summary = summarise_routes(&file.results);
        write_file(&a.out, serde_json::to_string_pretty(&file)? + "\n")?;
    }
    file.summary = summarise_routes(&file.results);
    write_file(&a.out, serde_json::to_string_pretty(&file)? + "\n")?;
    for s in &file.summary {
        outln!(
            "{:?}: {} of {} routes reached the goal, median time {:.1} s",
            s.mode,
            s.reached,
            s.routes,
            s.median_time_s
        );
    }
    Ok(())
}
