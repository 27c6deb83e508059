//! `cosmo route`: plan to a goal, walk the plan in a world that need not be the model, break a
//! module on the way, detect it from the servos and plan again (method §11); report, JSON, and
//! the top view of the planned and walked paths.

use crate::common::{
    gait_physics, load_gaits, load_library, load_robot, parse_point, thread_pool, write_file,
    PhysicsArgs,
};
use crate::svg::{top_view, TopView};
use anyhow::Result;
use cosmo::cosmo_plan::CosmoState;
use cosmo::cpg::GaitFile;
use cosmo::failure::FailureSet;
use cosmo::route::{route, GaitSource, RouteConfig, RouteReport};

/// Options of `cosmo route`.
#[derive(clap::Args)]
pub struct Args {
    /// A robot file, or the name of a shipped robot.
    robot: String,
    /// The goal X,Y (units).
    #[arg(long, allow_hyphen_values = true)]
    goal: String,
    /// Its healthy gaits (default: the shipped gaits of a shipped robot).
    #[arg(long)]
    gait: Option<String>,
    /// Gaits learned for a broken self (a gait file recording its failures, e.g. 3:fix), used
    /// once the detector names that failure, or a folder of them (robots/gaits/library);
    /// repeat for more.
    #[arg(long)]
    library: Vec<String>,
    /// Seed of the plans' samples (plan k: seed + k) and of the world's noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// RRT iterations per plan (each stops once a vertex is within the radius).
    #[arg(long, default_value_t = RouteConfig::default().rrt.max_iterations)]
    iterations: usize,
    /// Expansions chained per iteration.
    #[arg(long, default_value_t = RouteConfig::default().rrt.max_expansions)]
    max_expansions: usize,
    /// Probability of sampling the goal.
    #[arg(long, default_value_t = RouteConfig::default().rrt.goal_bias)]
    goal_bias: f64,
    /// The goal's radius (units).
    #[arg(long, default_value_t = RouteConfig::default().radius)]
    radius: f64,
    /// How far from its planned vertex a primitive may end before the route plans again (units).
    #[arg(long, default_value_t = RouteConfig::default().tolerance)]
    tolerance: f64,
    /// Re-plans before giving up.
    #[arg(long, default_value_t = RouteConfig::default().max_replans)]
    max_replans: usize,
    /// Primitives walked before giving up.
    #[arg(long, default_value_t = RouteConfig::default().max_primitives)]
    max_primitives: usize,
    /// How the walking world differs from the model: friction=0.8,servo-gain=0.9,noise=0.02
    /// (friction 0.3 to 2, servo-gain 0.5 to 1.5, noise 0 to 0.2 rad).
    #[arg(long, default_value = "")]
    world: String,
    /// Modules that break in the walking world only (the planner is not told), e.g. 3:fix.
    #[arg(long, default_value = "")]
    fail: String,
    /// When they break (s from the start of the walk).
    #[arg(long, default_value_t = 0.0)]
    fail_at: f64,
    /// Once the detector names a failure the library has no gaits for, re-learn them on the move
    /// (PSO warm-started from the healthy gaits, with the guard) with this many particles...
    #[arg(long)]
    relearn_particles: Option<usize>,
    /// ... for this many iterations per primitive (default 20 when --relearn-particles is given).
    #[arg(long)]
    relearn_iterations: Option<usize>,
    /// A robot that never notices a failure: no detector.
    #[arg(long)]
    no_detector: bool,
    /// Simulated seconds per primitive (T_prim).
    #[arg(long, default_value_t = RouteConfig::default().primitive_seconds)]
    seconds: f64,
    /// Worker threads for the primitives of an expansion (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Write the report (JSON) here.
    #[arg(long)]
    out: Option<String>,
    /// Draw the planned and walked paths (SVG) here.
    #[arg(long)]
    svg: Option<String>,
    #[command(flatten)]
    physics: PhysicsArgs,
}

pub fn run(a: Args) -> Result<()> {
    use rayon::prelude::*;
    let robot = &load_robot(&a.robot)?;
    let gaits = load_gaits(a.gait.as_deref(), robot)?;
    let library = load_library(&a.library, robot)?;
    // The flags as the core's options (the same checks and messages as node's).
    let config = cosmo::options::RouteOptions {
        goal: parse_point(&a.goal, "--goal")?,
        radius: a.radius,
        iterations: a.iterations,
        expansions: a.max_expansions,
        goal_bias: a.goal_bias,
        seed: a.seed,
        seconds: a.seconds,
        world: a.world.clone(),
        failures: a.fail.clone(),
        fail_at: a.fail_at,
        tolerance: a.tolerance,
        max_replans: a.max_replans,
        max_primitives: a.max_primitives,
        detector: !a.no_detector,
        physics: Some(gait_physics(&gaits, &a.physics)?),
    }
    .config(robot, &gaits)?;
    let pool = thread_pool(a.threads)?;
    let parallel = |n: usize, job: &(dyn Fn(usize) -> Option<CosmoState> + Sync)| {
        pool.install(|| (0..n).into_par_iter().map(job).collect())
    };
    // Re-learning on the move, if asked for: the route's physics, its seed, evaluations in
    // parallel; what it costs is printed.
    let relearning = match (a.relearn_particles, a.relearn_iterations) {
        (None, None) => None,
        (p, i) => {
            let mut lc = cosmo::learn::LearnConfig::new(robot);
            lc.optimizer = cosmo::learn::OptimizerChoice::Pso(cosmo::optimize::PsoParams {
                particles: cosmo::limits::PARTICLES
                    .check_count("--relearn-particles", p.unwrap_or(12))?,
                ..Default::default()
            });
            lc.iterations = cosmo::limits::LEARN_ITERATIONS
                .check_count("--relearn-iterations", i.unwrap_or(20))?;
            lc.seed = a.seed;
            lc.seconds = a.seconds;
            lc.params = config.params.clone();
            Some(lc)
        }
    };
    let mut relearn = |robot: &cosmo::robot::Robot,
                       failures: &FailureSet,
                       healthy: &GaitFile|
     -> cosmo::Result<GaitFile> {
        let Some(lc) = &relearning else {
            return Ok(healthy.clone());
        };
        let lc = cosmo::learn::LearnConfig {
            warm_start: Some(healthy.clone()),
            ..lc.clone()
        };
        let started = std::time::Instant::now();
        let mut evaluations = 0;
        let g = cosmo::learn::learn(
            robot,
            failures,
            &lc,
            &mut |problem, batch| crate::common::evaluate_on(&pool, problem, batch),
            &mut |p| evaluations = p.evaluations,
        )?;
        eprintln!(
            "route: re-learned gaits for {failures} on the move: {evaluations} evaluations in {:.1} s",
            started.elapsed().as_secs_f64()
        );
        Ok(g)
    };
    let report = route(
        robot,
        &gaits,
        &library,
        &config,
        &parallel,
        None,
        relearning.is_some().then_some(&mut relearn as _),
    )?;
    let json = serde_json::to_string_pretty(&report)? + "\n";
    if let Some(path) = &a.out {
        write_file(path, &json)?;
    }
    if let Some(path) = &a.svg {
        write_file(path, route_svg(&report)?)?;
    }
    if a.json {
        out!("{json}");
    } else {
        print_report(&report);
    }
    Ok(())
}

fn print_report(r: &RouteReport) {
    let broke = if r.failures.is_empty() {
        String::new()
    } else {
        format!(", {} breaks at {:.1} s", r.failures, r.fail_at_s)
    };
    outln!(
        "{} to ({:.1}, {:.1}) within {:.1} in world {}{}",
        r.robot,
        r.goal[0],
        r.goal[1],
        r.radius,
        r.world,
        broke
    );
    match &r.not_reached {
        None => outln!(
            "  reached in {:.1} s: {} primitives, {} re-plans, ends {:.2} units from the goal",
            r.time_s,
            r.legs.len(),
            r.replans(),
            r.distance
        ),
        Some(why) => outln!(
            "  not reached ({why}) after {:.1} s: {} primitives, {} re-plans, ends {:.2} units from the goal",
            r.time_s,
            r.legs.len(),
            r.replans(),
            r.distance
        ),
    }
    for (i, p) in r.plans.iter().enumerate() {
        outln!(
            "  plan {} at {:.1} s ({}) from ({:.2}, {:.2}){}: {} iterations, {} vertices, {}: {}",
            i + 1,
            p.time_s,
            p.why.name(),
            p.from[0],
            p.from[1],
            if p.model_failures.is_empty() {
                String::new()
            } else {
                format!(
                    " told {}{}",
                    p.model_failures,
                    match p.gaits {
                        GaitSource::Healthy => ", healthy gaits",
                        GaitSource::Library => ", library gaits",
                        GaitSource::Relearned => ", re-learned gaits",
                    }
                )
            },
            p.iterations,
            p.vertices,
            if p.reached_goal {
                "reaches the goal"
            } else {
                "nearest the goal"
            },
            p.primitives
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    for d in &r.detections {
        let a = &d.detection;
        outln!(
            "  detected at {:.2} s: module {} {}{}",
            a.time_s,
            a.module,
            a.kind.name(),
            match d.delay_s {
                Some(s) => format!(" ({s:.2} s after it broke)"),
                None => " (a false alarm)".into(),
            }
        );
    }
}

fn route_svg(r: &RouteReport) -> Result<String> {
    // The view: every point of the plans and the walk, with a margin, as a square.
    let points = r
        .plans
        .iter()
        .flat_map(|p| p.path.iter())
        .chain(&r.walked)
        .chain(std::iter::once(&r.goal));
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let margin = r.radius + 2.0;
    let side = (hi[0] - lo[0]).max(hi[1] - lo[1]) + 2.0 * margin;
    let origin = [(lo[0] + hi[0] - side) / 2.0, (lo[1] + hi[1] - side) / 2.0];
    let edges = r
        .plans
        .iter()
        .enumerate()
        .flat_map(|(i, p)| p.path.windows(2).map(move |w| (w[0], w[1], i)))
        .collect();
    let legend = r
        .plans
        .iter()
        .enumerate()
        .map(|(i, p)| format!("plan {} ({})", i + 1, p.why.name()))
        .collect();
    top_view(&TopView {
        title: format!(
            "{} route to ({:.0}, {:.0}){}: {}",
            r.robot,
            r.goal[0],
            r.goal[1],
            if r.failures.is_empty() {
                String::new()
            } else {
                format!(", {} at {:.0} s", r.failures, r.fail_at_s)
            },
            if r.reached {
                format!("reached in {:.0} s, {} re-plans", r.time_s, r.replans())
            } else {
                "not reached".to_string()
            }
        ),
        origin,
        size: [side, side],
        cells: None,
        obstacles: Vec::new(),
        edges,
        legend,
        path: r.walked.clone(),
        path_label: "walked",
        start: r.walked.first().copied().unwrap_or([0.0, 0.0]),
        goal: Some((r.goal, r.radius)),
        goal_disc: true,
    })
}
