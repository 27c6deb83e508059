//! Routes (method §11) through the public API and the CLI: a walk in the model itself is the
//! plan bit for bit; a module that breaks on the way in a perturbed world is detected from the
//! servos, named, planned around, and the goal still reached; bad input is refused with what
//! and where. (That a route is the same number for number per seed and world, natively and in
//! WebAssembly, is tests/determinism.rs's and tests/wasm.rs's.)

#![cfg(not(target_arch = "wasm32"))]

use cosmo::cosmo_plan::{sequential, PlanPath, Propagator, RemotePlan};
use cosmo::cpg::GaitFile;
use cosmo::failure::{Failure, FailureKind, FailureSet};
use cosmo::plan::Ask;
use cosmo::robot::{ModuleId, Robot};
use cosmo::route::{
    route, GaitLibrary, Next, NotReached, PlanOutcome, RouteConfig, RouteDriver, RouteReport,
    Walked, Why, World,
};
use std::process::Command;

fn cross() -> (cosmo::robot::Robot, cosmo::cpg::GaitFile) {
    let robot = cosmo::robot::builtin("cross").unwrap().unwrap();
    let gaits = cosmo::assets::shipped_gaits("cross").unwrap().unwrap();
    (robot, gaits)
}

/// A small route of the cross: 5 s primitives, a goal 6 units ahead.
fn small() -> RouteConfig {
    let mut c = RouteConfig {
        goal: [6.0, 0.0],
        radius: 1.5,
        primitive_seconds: 5.0,
        ..RouteConfig::default()
    };
    c.rrt.max_iterations = 6;
    c.rrt.max_expansions = 2;
    c.rrt.seed = 1;
    c
}

#[test]
fn a_route_walked_in_the_model_is_its_plan_bit_for_bit() {
    let (robot, gaits) = cross();
    let config = RouteConfig {
        tolerance: 1e-9,
        ..small()
    };
    let r = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &config,
        &sequential,
        None,
        None,
    )
    .unwrap();
    assert!(!r.legs.is_empty(), "{r:?}");
    // Every leg the walk finished ends exactly on its planned vertex (the last may stop early,
    // at the goal), so the walk never re-plans for drift.
    let finished = if r.reached {
        &r.legs[..r.legs.len() - 1]
    } else {
        &r.legs[..]
    };
    for leg in finished {
        assert_eq!(leg.end, leg.planned, "{leg:?}");
    }
    assert!(r.plans.iter().all(|p| p.why != Why::Drift), "{:?}", r.plans);
    assert!(r.detections.is_empty());
}

#[test]
fn a_module_that_breaks_on_the_way_is_named_and_the_goal_still_reached() {
    let (robot, gaits) = cross();
    let config = RouteConfig {
        world: World::parse("friction=0.8,servo-gain=0.9,noise=0.02").unwrap(),
        failures: FailureSet::parse("2:fix", &robot).unwrap(),
        fail_at_s: 2.0,
        ..small()
    };
    let r = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &config,
        &sequential,
        None,
        None,
    )
    .unwrap();
    // Named from the servos: module 2, stuck, after it broke and within two seconds.
    assert_eq!(r.detections.len(), 1, "{:?}", r.detections);
    let d = &r.detections[0];
    assert!(d.correct, "{d:?}");
    assert_eq!(
        (d.detection.module, d.detection.kind),
        (2, FailureKind::Fix)
    );
    let delay = d.delay_s.unwrap();
    assert!(delay > 0.0 && delay < 2.0, "{delay}");
    // The planner was told, from the alarm on.
    let told = r
        .plans
        .iter()
        .position(|p| p.why == Why::Detection)
        .unwrap();
    assert!(r.plans[..told].iter().all(|p| p.model_failures.is_empty()));
    assert!(r.plans[told..].iter().all(|p| p.model_failures == "2:fix"));
    assert!(r.reached, "{:?}", r.not_reached);
    assert!(r.distance <= config.radius);
    // A plan whose tree reaches the goal region stops there (method §11.1).
    assert!(
        r.plans
            .iter()
            .any(|p| p.reached_goal && p.iterations < config.rrt.max_iterations),
        "{:?}",
        r.plans
    );
    // A robot that does not notice walks on under a healthy model.
    let blind = RouteConfig {
        detector: None,
        max_primitives: 3,
        ..config.clone()
    };
    let b = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &blind,
        &sequential,
        None,
        None,
    )
    .unwrap();
    assert!(b.detections.is_empty());
    assert!(b.plans.iter().all(|p| p.model_failures.is_empty()));
    assert_ne!(b.walked, r.walked);
    // The same route driven as a page drives it: plans grown by propagators from snapshot
    // bytes, the walk a few steps at a time, and the module broken "now" by a click at 2 s
    // rather than scheduled: the same report, bit for bit.
    let clicked = RouteConfig {
        failures: FailureSet::healthy(),
        fail_at_s: 0.0,
        ..config.clone()
    };
    let broken = Failure {
        module: ModuleId(2),
        kind: FailureKind::Fix,
    };
    let stepwise = drive_remotely(&robot, &gaits, &clicked, Some((400, broken)), 37);
    assert_eq!(stepwise, r);
}

#[test]
fn a_driven_route_refuses_calls_out_of_order_and_a_second_break() {
    let robot = cosmo::robot::builtin("cross").unwrap().unwrap();
    let gaits = cosmo::assets::shipped_gaits("cross").unwrap().unwrap();
    let config = RouteConfig::default();
    let mut d = RouteDriver::new(&robot, &gaits, &GaitLibrary::default(), &config).unwrap();
    let nothing = PlanOutcome {
        cancelled: false,
        reached_goal: false,
        path: PlanPath {
            goal: config.goal,
            vertex: 0,
            end: [0.0, 0.0],
            distance: 30.0,
            primitives: Vec::new(),
            vertices: vec![0],
        },
        points: vec![[0.0, 0.0]],
        iterations: 0,
        vertices: 1,
    };
    let e = d.planned(nothing.clone()).unwrap_err().to_string();
    assert!(
        e.contains("planned: the route has asked for no plan"),
        "{e}"
    );
    assert_eq!(d.ask().unwrap(), Next::Plan);
    assert_eq!(d.plan_request().unwrap().why, Why::Start);
    // Nothing to walk while a plan is asked for.
    assert_eq!(d.walk(10).unwrap(), Walked::default());
    let fix = |m| Failure {
        module: ModuleId(m),
        kind: FailureKind::Fix,
    };
    assert!(d.break_now(fix(99)).is_err());
    assert_eq!(d.report().failures, "");
    d.break_now(fix(3)).unwrap();
    let e = d.break_now(fix(4)).unwrap_err().to_string();
    assert!(e.contains("broken already"), "{e}");
    assert_eq!(
        (d.report().failures.as_str(), d.report().fail_at_s),
        ("3:fix", 0.0)
    );
    // The planner is not told.
    assert!(d.model().is_empty());
    // A plan that gets no closer ends the route, and says so.
    d.planned(nothing).unwrap();
    assert_eq!(d.ask().unwrap(), Next::Done);
    let r = d.report();
    assert!(!r.reached);
    assert!(
        matches!(r.not_reached, Some(NotReached::NoProgress { .. })),
        "{:?}",
        r.not_reached
    );
}

/// A route driven step by step ([`RouteDriver`]): each plan grown as the browser grows it
/// ([`RemotePlan`], every primitive by a fresh [`Propagator`] from the snapshot's bytes), the
/// walk `chunk` steps at a time, and `brk`'s module broken when the walk has taken its steps.
fn drive_remotely(
    robot: &Robot,
    gaits: &GaitFile,
    config: &RouteConfig,
    brk: Option<(u64, Failure)>,
    chunk: u64,
) -> RouteReport {
    let mut d = RouteDriver::new(robot, gaits, &GaitLibrary::default(), config).unwrap();
    loop {
        match d.ask().unwrap() {
            Next::Done => break,
            Next::Relearn(_) => unreachable!("not asked to re-learn"),
            Next::Plan => {
                let r = d.plan_request().unwrap();
                let mut plan = RemotePlan::from_state(
                    robot,
                    &r.gaits,
                    &r.model,
                    &r.config,
                    &r.snapshot,
                    r.goal,
                )
                .unwrap();
                let spec = plan.spec().clone();
                loop {
                    match plan.ask() {
                        Ask::Done => break,
                        Ask::Iterated => {}
                        Ask::Propagate(q) => {
                            let from = plan.snapshot(q.vertex).unwrap().to_vec();
                            let results = q
                                .controls
                                .map(|c| {
                                    Propagator::new(&spec).unwrap().propagate(&from, c).unwrap()
                                })
                                .collect();
                            plan.tell(results);
                        }
                    }
                }
                let outcome = PlanOutcome::of(plan.tree(), config.goal).unwrap();
                d.planned(outcome).unwrap();
            }
            Next::Walk => {
                let mut n = chunk;
                if let Some((at, f)) = brk {
                    let steps = d.sim().steps();
                    if steps == at && d.config().failures.is_empty() {
                        d.break_now(f).unwrap();
                    } else if steps < at {
                        n = n.min(at - steps);
                    }
                }
                d.walk(n).unwrap();
            }
        }
    }
    // Asking again at the end: done, nothing to walk.
    assert_eq!(d.ask().unwrap(), Next::Done);
    assert_eq!(d.walk(10).unwrap(), Walked::default());
    d.into_report()
}

#[test]
fn bad_routes_are_refused_with_what_was_wrong() {
    let (robot, gaits) = cross();
    let run = |c: RouteConfig| {
        route(
            &robot,
            &gaits,
            &GaitLibrary::default(),
            &c,
            &sequential,
            None,
            None,
        )
        .unwrap_err()
        .to_string()
    };
    let e = run(RouteConfig {
        radius: 0.0,
        ..small()
    });
    assert!(e.contains("radius = 0 is out of range"), "{e}");
    let e = run(RouteConfig {
        goal: [f64::NAN, 0.0],
        ..small()
    });
    assert!(e.contains("goal x"), "{e}");
    // A goal outside the planning area is not reached, and says why.
    let far = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &RouteConfig {
            goal: [80.0, 0.0],
            ..small()
        },
        &sequential,
        None,
        None,
    )
    .unwrap();
    assert!(!far.reached);
    assert!(far
        .not_reached
        .unwrap()
        .to_string()
        .contains("outside the 100 × 100 planning area"));
    // The CLI: a world it cannot read is a clear error and status 2.
    let out = Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(["route", "cross", "--goal", "4,0", "--world", "friction=9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("world friction = 9 is out of range: expected 0.3 to 2"),
        "{err}"
    );
}

#[test]
fn the_cli_walks_a_route_and_draws_it() {
    let dir = std::env::temp_dir().join(format!("cosmo-route-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("route.svg");
    let out = Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args([
            "route",
            "cross",
            "--goal",
            "6,0",
            "--radius",
            "1.5",
            "--seconds",
            "5",
            "--iterations",
            "6",
            "--max-expansions",
            "2",
            "--seed",
            "1",
            "--json",
            "--svg",
        ])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["robot"], "cross");
    assert!(!r["plans"].as_array().unwrap().is_empty());
    assert!(r["walked"].as_array().unwrap().len() > 2);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.contains("walked") && drawn.contains("plan 1 (start)"));
    std::fs::remove_dir_all(&dir).ok();
}

/// `--library FOLDER` takes the folder's gait files recorded for the robot (a dog's file there
/// is left out), and the route walks on with them once its detector names their failure; two
/// files for one failure, or a healthy file, are refused with the files named.
#[test]
fn a_library_folder_gives_the_route_its_broken_gaits() {
    let dir = std::env::temp_dir().join(format!("cosmo-library-{}", std::process::id()));
    let lib = dir.join("library");
    std::fs::create_dir_all(&lib).unwrap();
    let with_failures = |robot: &str, failures: &str| {
        let mut g: serde_json::Value = serde_json::from_str(
            cosmo::assets::SHIPPED_GAITS
                .iter()
                .find(|(name, _)| *name == robot)
                .unwrap()
                .1,
        )
        .unwrap();
        g["failures"] = failures.into();
        g.to_string()
    };
    std::fs::write(
        lib.join("cross-2-fix.json"),
        with_failures("cross", "2:fix"),
    )
    .unwrap();
    std::fs::write(lib.join("dog-2-fix.json"), with_failures("dog", "2:fix")).unwrap();
    std::fs::write(lib.join("README.md"), "not a gait file").unwrap();
    let route_with = |library: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_cosmo"))
            .args([
                "route",
                "cross",
                "--goal",
                "6,0",
                "--radius",
                "1.5",
                "--seconds",
                "5",
                "--iterations",
                "6",
                "--max-expansions",
                "2",
                "--seed",
                "1",
                "--world",
                "friction=0.8,servo-gain=0.9,noise=0.02",
                "--fail",
                "2:fix",
                "--fail-at",
                "2",
                "--max-primitives",
                "1",
                "--json",
                "--library",
            ])
            .arg(library)
            .output()
            .unwrap()
    };
    let out = route_with(&lib);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let plans = r["plans"].as_array().unwrap();
    let told = plans.iter().position(|p| p["why"] == "detection").unwrap();
    assert!(plans[..told].iter().all(|p| p["gaits"] == "healthy"));
    assert!(plans[told..].iter().all(|p| p["gaits"] == "library"));
    // A second file for 2:fix: both named, nothing walked.
    std::fs::write(
        lib.join("cross-2-fix-again.json"),
        with_failures("cross", "2:fix"),
    )
    .unwrap();
    let twice = route_with(&lib);
    assert_eq!(twice.status.code(), Some(2));
    let e = String::from_utf8_lossy(&twice.stderr);
    assert!(
        e.contains("cross-2-fix.json")
            && e.contains("cross-2-fix-again.json")
            && e.contains("two library gait files for 2:fix"),
        "{e}"
    );
    assert!(twice.stdout.is_empty());
    // A healthy file is no library entry.
    let healthy = dir.join("healthy.json");
    std::fs::write(&healthy, with_failures("cross", "")).unwrap();
    let e = String::from_utf8_lossy(&route_with(&healthy).stderr).into_owned();
    assert!(
        e.contains("healthy.json: a library gait file records its failures"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// docs/results.md's detector table is the files': each file walked the shipped gaits (its
/// fingerprint is theirs), its summary is its walks summed up, the table's row is that summary,
/// and a walk of the file played again gives its alarms.
#[test]
fn the_published_detection_figures_are_the_files() {
    use cosmo::route::{run_walk, summarise, DetectionStudy, DetectionSummary, WalkOutcome};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/results.md")).unwrap();
    for robot in ["cross", "dog"] {
        for suffix in ["", "-reference"] {
            let path = root.join(format!("docs/results/route/detection-{robot}{suffix}.json"));
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let walks: Vec<WalkOutcome> = serde_json::from_value(v["walks"].clone()).unwrap();
            let s: DetectionSummary = serde_json::from_value(v["summary"].clone()).unwrap();
            assert_eq!(summarise(&walks), s, "{}", path.display());
            let gaits = cosmo::assets::shipped_gaits(robot).unwrap().unwrap();
            assert_eq!(
                v["gaits"].as_str(),
                Some(gaits.fingerprint().as_str()),
                "{}: walked with other gaits than the shipped ones",
                path.display()
            );
            if !suffix.is_empty() {
                continue;
            }
            let row = format!(
                "| {robot} | {} | {} ({:.1} %) | {}/{} | {}/{} | {} | {} | {:.2} s | {:.2} s | {} of {} |",
                s.failure_walks,
                s.correct,
                100.0 * s.correct as f64 / s.failure_walks as f64,
                s.by_kind[0].0,
                s.by_kind[0].1,
                s.by_kind[1].0,
                s.by_kind[1].1,
                s.wrong,
                s.missed,
                s.median_delay_s,
                s.worst_delay_s,
                s.false_alarms,
                s.healthy_walks
            );
            assert!(doc.contains(&row), "docs/results.md needs the row {row}");
            // The first failure walk, played again.
            let study: DetectionStudy = serde_json::from_value(v["study"].clone()).unwrap();
            let r = cosmo::robot::builtin(robot).unwrap().unwrap();
            let first = &walks[0];
            let short = DetectionStudy {
                seconds: (first.alarms.first().map_or(6.0, |a| a.time_s) + 0.1).min(study.seconds),
                ..study
            };
            let again = run_walk(&r, &gaits, &short, &first.walk).unwrap();
            let until: Vec<_> = first
                .alarms
                .iter()
                .filter(|a| a.time_s <= short.seconds)
                .copied()
                .collect();
            assert!(!until.is_empty(), "{robot}: {:?}", first.walk);
            assert_eq!(again.alarms, until, "{robot}: {:?}", first.walk);
        }
    }
}

#[test]
fn a_named_failure_takes_library_gaits_or_is_relearned_once() {
    use cosmo::route::GaitSource;
    let (robot, gaits) = cross();
    let config = RouteConfig {
        world: World::parse("friction=0.8,servo-gain=0.9,noise=0.02").unwrap(),
        failures: FailureSet::parse("2:fix", &robot).unwrap(),
        fail_at_s: 2.0,
        max_primitives: 3,
        ..small()
    };
    // Re-learning at a token budget (the point is who is asked, and when).
    let mut calls = Vec::new();
    let mut relearn = |robot: &cosmo::robot::Robot,
                       failures: &FailureSet,
                       healthy: &cosmo::cpg::GaitFile|
     -> cosmo::Result<cosmo::cpg::GaitFile> {
        calls.push(failures.to_string());
        let mut lc = cosmo::learn::LearnConfig::new(robot);
        lc.iterations = 1;
        lc.optimizer = cosmo::learn::OptimizerChoice::Pso(cosmo::optimize::PsoParams {
            particles: 2,
            ..Default::default()
        });
        lc.seconds = 1.0;
        lc.guard = None;
        lc.warm_start = Some(healthy.clone());
        cosmo::learn::learn(
            robot,
            failures,
            &lc,
            &mut |p, batch| batch.iter().map(|x| p.evaluate(x)).collect(),
            &mut |_| {},
        )
    };
    let r = route(
        &robot,
        &gaits,
        &GaitLibrary::default(),
        &config,
        &sequential,
        None,
        Some(&mut relearn),
    )
    .unwrap();
    let told = r
        .plans
        .iter()
        .position(|p| p.why == Why::Detection)
        .unwrap();
    assert!(r.plans[..told]
        .iter()
        .all(|p| p.gaits == GaitSource::Healthy));
    assert!(r.plans[told..]
        .iter()
        .all(|p| p.gaits == GaitSource::Relearned));
    // Once, however many plans follow.
    assert_eq!(calls, vec!["2:fix".to_string()]);
    // With library gaits for that failure, they are taken and nothing is re-learned.
    let library = GaitLibrary {
        entries: vec![(FailureSet::parse("2:fix", &robot).unwrap(), gaits.clone())],
    };
    let mut never =
        |_: &cosmo::robot::Robot,
         _: &FailureSet,
         _: &cosmo::cpg::GaitFile|
         -> cosmo::Result<cosmo::cpg::GaitFile> { panic!("re-learned with library gaits") };
    let l = route(
        &robot,
        &gaits,
        &library,
        &RouteConfig {
            max_primitives: 1,
            ..config
        },
        &sequential,
        None,
        Some(&mut never),
    )
    .unwrap();
    let told = l
        .plans
        .iter()
        .position(|p| p.why == Why::Detection)
        .unwrap();
    assert!(l.plans[told..]
        .iter()
        .all(|p| p.gaits == GaitSource::Library));
}

#[test]
fn the_route_study_runs_a_shard_keeps_it_and_resumes() {
    let dir = std::env::temp_dir().join(format!("cosmo-route-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("study.json");
    let run = |shard: &str| {
        Command::new(env!("CARGO_BIN_EXE_cosmo"))
            .args([
                "route-study",
                "cross",
                "--goals",
                "5,0",
                "--iterations",
                "1",
                "--max-expansions",
                "1",
                "--seconds",
                "1",
                "--shard",
                shard,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let first = run("0/15");
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    // 1 healthy + 9 modules × 2 kinds × 2 modes = 37 routes; shard 0 of 15 holds 0, 15, 30.
    let indices: Vec<u64> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["case"]["index"].as_u64().unwrap())
        .collect();
    assert_eq!(indices, vec![0, 15, 30]);
    assert_eq!(v["routes"], 3);
    assert_eq!(v["summary"][0]["mode"], "healthy");
    // Run again: everything is there, nothing is redone, the file stays as it was.
    let again = run("0/15");
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("3 of 3 routes done"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // Another shard's settings into the same file: refused, the file kept.
    let other = run("1/15");
    assert_eq!(other.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&other.stderr).contains("results of another route study"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // The same study with other healthy gaits (one number of one gait changed): refused too,
    // so that no shard mixes routes of two gait files.
    let mut gaits = cosmo::assets::shipped_gaits("cross").unwrap().unwrap();
    gaits.primitives.values_mut().next().unwrap().params[0] *= 0.5;
    let other_gaits = dir.join("other-gaits.json");
    std::fs::write(&other_gaits, serde_json::to_string(&gaits).unwrap()).unwrap();
    let path = other_gaits.to_string_lossy().into_owned();
    let mixed = Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args([
            "route-study",
            "cross",
            "--goals",
            "5,0",
            "--iterations",
            "1",
        ])
        .args(["--max-expansions", "1", "--seconds", "1", "--shard", "0/15"])
        .args(["--gait", &path, "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(mixed.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&mixed.stderr).contains("the same study with other gaits"),
        "{}",
        String::from_utf8_lossy(&mixed.stderr)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    std::fs::remove_dir_all(&dir).ok();
}

/// The route studies in docs/results.md are their shards' (docs/results/route/study-ROBOT-*-of-2.json):
/// each walked the shipped gaits and the library (its fingerprint is theirs), each shard's
/// summary is its routes summed up, `cosmo route-summary` puts them together into the table's
/// rows and into the file results.html shows, and refuses shards that are not a whole study.
#[test]
fn the_published_route_studies_are_their_shards() {
    std::thread::scope(|scope| {
        for robot in ["cross", "dog"] {
            scope.spawn(move || published_route_study_is_its_shards(robot));
        }
    });
}

fn published_route_study_is_its_shards(name: &str) {
    use cosmo::route::{summarise_routes, GaitLibrary, ModeSummary, RouteCaseResult};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shard = |i: usize| {
        root.join(format!("docs/results/route/study-{name}-{i}-of-2.json"))
            .to_string_lossy()
            .into_owned()
    };
    // The library as `--library robots/gaits/library` loads it: the robot's files, by name.
    let robot = cosmo::robot::builtin(name).unwrap().unwrap();
    let gaits = cosmo::assets::shipped_gaits(name).unwrap().unwrap();
    let folder = root.join("robots/gaits/library");
    let mut names: Vec<_> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with(&format!("{name}-")) && n.ends_with(".json"))
        .collect();
    names.sort();
    let library = GaitLibrary {
        entries: names
            .iter()
            .map(|n| {
                let text = std::fs::read_to_string(folder.join(n)).unwrap();
                let g = GaitFile::from_json(&text, n).unwrap();
                (FailureSet::parse(&g.failures, &robot).unwrap(), g)
            })
            .collect(),
    };
    assert_eq!(library.entries.len(), 18);
    for i in 0..2 {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(shard(i)).unwrap()).unwrap();
        assert_eq!(
            v["gaits"].as_str(),
            Some(library.fingerprint_with(&gaits).as_str()),
            "{}: walked other gaits than the shipped ones and the library",
            shard(i)
        );
        let results: Vec<RouteCaseResult> = serde_json::from_value(v["results"].clone()).unwrap();
        let summary: Vec<ModeSummary> = serde_json::from_value(v["summary"].clone()).unwrap();
        assert_eq!(summarise_routes(&results), summary, "{}", shard(i));
    }
    let dir =
        std::env::temp_dir().join(format!("cosmo-route-summary-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let merged = dir.join(format!("study-{name}.json"));
    let summary = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_cosmo"))
            .arg("route-summary")
            .args(args)
            .output()
            .unwrap()
    };
    let out = summary(&[&shard(0), &shard(1), "--out", merged.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    let doc = std::fs::read_to_string(root.join("docs/results.md")).unwrap();
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(rows.len(), 3, "a header and a row per goal: {table}");
    for row in rows {
        assert!(doc.contains(row), "docs/results.md needs the row {row}");
    }
    assert_eq!(
        std::fs::read_to_string(&merged).unwrap(),
        std::fs::read_to_string(root.join(format!("docs/results/route/study-{name}.json")))
            .unwrap(),
        "docs/results/route/study-{name}.json is cosmo route-summary --out of the shards"
    );
    // Not a whole study: a shard twice, a shard missing.
    let twice = summary(&[&shard(0), &shard(0)]);
    assert!(!twice.status.success());
    let e = String::from_utf8_lossy(&twice.stderr);
    assert!(
        e.contains(&format!("study-{name}-0-of-2.json: shard 0 given twice")),
        "{e}"
    );
    let one = summary(&[&shard(1)]);
    let e = String::from_utf8_lossy(&one.stderr);
    assert!(e.contains("1 of the study's 2 shards given"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
