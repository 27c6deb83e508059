//! The shipped gaits (robots/gaits/NAME.json): one per shipped robot, each primitive
//! re-simulated gives exactly the fitness recorded when it was learned, so a change to the
//! simulator that silently changes results is caught here.

#![cfg(not(target_arch = "wasm32"))]

use cosmo::cpg::{Gait, GaitFile, Primitive};
use cosmo::failure::FailureSet;
use cosmo::learn::{converged, recorded_physics, FitnessProblem, Guard};
use cosmo::robot::{builtin, builtin_names};
use cosmo::sim::{SimParams, ACCURACY_BAR_M};

fn shipped(name: &str) -> GaitFile {
    let path = format!("{}/robots/gaits/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    GaitFile::from_json(&text, &path).unwrap()
}

/// The shipped robots that have a gait file (all of them, checked below).
fn with_gaits() -> Vec<&'static str> {
    builtin_names()
        .filter(|n| {
            std::path::Path::new(&format!(
                "{}/robots/gaits/{n}.json",
                env!("CARGO_MANIFEST_DIR")
            ))
            .exists()
        })
        .collect()
}

#[test]
fn shipped_gaits_reproduce_their_fitness() {
    let names = with_gaits();
    assert_eq!(
        names,
        builtin_names().collect::<Vec<_>>(),
        "every shipped robot has its gaits"
    );
    // One thread per robot: twenty 15 s runs.
    std::thread::scope(|scope| {
        for name in names {
            scope.spawn(move || check_shipped(name));
        }
    });
}

/// `name`'s shipped gait file is whole, learned with the bar and the guard at the default of
/// its time, which its file records and which it plays at: today's (1/200 s × 11 × 3, the
/// gaits of the thesis's budget, docs/results/learning) or the one before the speed study
/// (1/200 s × 12 × 4, docs/physics.md); and each gait re-simulates to its recorded fitness bit
/// for bit.
fn check_shipped(name: &str) {
    let robot = builtin(name).unwrap().unwrap();
    let file = shipped(name);
    assert_eq!(file.robot, robot.name);
    let learning = file.learning.as_ref().expect("learned gait files say how");
    let failures = FailureSet::parse(&file.failures, &robot).unwrap();
    let params = recorded_physics(&file, name).unwrap();
    assert!(
        params == SimParams::default()
            || params == SimParams::converged_default_before_speed_study(),
        "{name}: learned at the default physics of its time, not {params:?}"
    );
    let have: Vec<Primitive> = file.primitives.keys().copied().collect();
    assert_eq!(
        have,
        Primitive::for_robot(&robot),
        "{name}: every primitive"
    );
    let bar = learning
        .max_hinge_separation_m
        .expect("shipped gaits were learned with the accuracy bar");
    assert!(bar <= ACCURACY_BAR_M, "{name}: bar {bar} m");
    assert!(
        learning.guard.is_some(),
        "{name}: shipped gaits are learned with the convergence guard"
    );
    for (&p, g) in &file.primitives {
        let problem = FitnessProblem::new(&robot, &failures, &params, p, learning.seconds)
            .with_max_hinge_separation(bar);
        let f = problem.evaluate(&g.params);
        assert!(!f.diverged && !f.inaccurate, "{name} {p}: {f:?}");
        let fitness = f.value;
        assert_eq!(
            fitness.to_bits(),
            g.fitness.unwrap().to_bits(),
            "{name} {p}: re-simulated {fitness}, recorded {:?}",
            g.fitness
        );
    }
}

#[test]
fn learned_cross_gaits_beat_the_default_wave_in_every_direction() {
    let robot = builtin("cross").unwrap().unwrap();
    let file = shipped("cross");
    // Like with like: the default wave at the physics the gaits were learned and recorded at.
    let params = recorded_physics(&file, "cross").unwrap();
    for p in Primitive::ALL {
        let learned = file.primitives[&p].fitness.unwrap();
        let problem = FitnessProblem::new(&robot, &FailureSet::healthy(), &params, p, 15.0);
        let default = problem
            .evaluate(Gait::travelling_wave(&robot, p).params())
            .value;
        assert!(
            learned > 0.0 && learned > default,
            "{p}: learned {learned}, default {default}"
        );
    }
}

/// Every shipped gait keeps its recorded fitness at the reference physics within the guard's
/// tolerance, max(0.5 units, 15 %): the gaits do not live in the solver's error
/// (docs/physics.md). The gaits learned before the convergence study failed it at the reference
/// 18 times in 20. (The guard also checks the reference at half its step while learning, and
/// `cosmo bench --convergence` checks the reference against half its step for every gait; here
/// the reference alone, which is a third of the cost.)
#[test]
fn shipped_gaits_hold_at_the_guards_physics() {
    let guard = Guard::default();
    assert_eq!(
        guard.params,
        [SimParams::reference(), SimParams::reference_half_step()]
    );
    let off = not_holding_at(&guard.params[0], "the reference");
    assert!(off.is_empty(), "gaits that do not hold: {off:#?}");
}

/// Every shipped gait keeps its recorded fitness (at the physics it was learned at,
/// 1/200 s × 12 × 4) at today's default, 1/200 s × 11 × 3, within the guard's tolerance: the
/// speed study's claim that the default changed nothing a shipped gait does (docs/physics.md).
#[test]
fn shipped_gaits_hold_at_todays_default() {
    let off = not_holding_at(&SimParams::default(), "the default");
    assert!(off.is_empty(), "gaits that do not hold: {off:#?}");
}

/// The shipped gaits whose 15 s progress at `params` is off their recorded fitness by more than
/// the guard's tolerance (or that diverge or tear a hinge there). Twenty 15 s runs, in parallel,
/// one thread per robot.
fn not_holding_at(params: &SimParams, what: &str) -> Vec<String> {
    use std::thread;
    let handles: Vec<_> = with_gaits()
        .into_iter()
        .map(|name| {
            let params = params.clone();
            let what = what.to_string();
            thread::spawn(move || {
                let robot = builtin(name).unwrap().unwrap();
                let file = shipped(name);
                let failures = FailureSet::parse(&file.failures, &robot).unwrap();
                let mut off = Vec::new();
                for (&p, g) in &file.primitives {
                    let recorded = g.fitness.unwrap();
                    let problem = FitnessProblem::new(&robot, &failures, &params, p, 15.0);
                    let f = problem.evaluate(&g.params);
                    if f.diverged || f.inaccurate || !converged(recorded, f.value) {
                        off.push(format!(
                            "{name} {p}: recorded {recorded:.3}, {:.3} at {what} ({f:?})",
                            f.value
                        ));
                    }
                }
                off
            })
        })
        .collect();
    handles
        .into_iter()
        .flat_map(|h| h.join().unwrap())
        .collect()
}

/// The offline library (robots/gaits/library, method §11.4): for the cross and the dog, one gait
/// file per failure the route study breaks, each named ROBOT-MODULE-KIND.json after the failure it
/// records, learned with the bar and the guard at its healthy gaits' physics (which a route's
/// model plays it at), with every primitive; and one primitive of each (file k: primitive
/// k mod 4) re-simulates to its recorded fitness bit for bit.
#[test]
fn the_library_has_every_single_failure_of_the_route_study() {
    use cosmo::route::{RouteMode, RouteStudy};
    let dir = format!("{}/robots/gaits/library", env!("CARGO_MANIFEST_DIR"));
    let names = json_files(&dir);
    for name in ["cross", "dog"] {
        let robot = builtin(name).unwrap().unwrap();
        let study = RouteStudy {
            params: recorded_physics(&shipped(name), name).unwrap(),
            ..RouteStudy::default()
        };
        let mut wanted: Vec<String> = study
            .cases(&robot)
            .unwrap()
            .into_iter()
            .filter(|c| c.mode == RouteMode::Recover)
            .map(|c| format!("{name}-{}.json", c.failure.replace(':', "-")))
            .collect();
        wanted.sort();
        wanted.dedup();
        let have: Vec<&String> = names
            .iter()
            .filter(|n| n.starts_with(&format!("{name}-")))
            .collect();
        assert_eq!(have, wanted.iter().collect::<Vec<_>>(), "{name}");
    }
    let files: Vec<(String, GaitFile)> = names
        .iter()
        .map(|n| {
            let path = format!("{dir}/{n}");
            let text = std::fs::read_to_string(&path).unwrap();
            (n.clone(), GaitFile::from_json(&text, &path).unwrap())
        })
        .collect();
    let check = |k: usize, (name, file): &(String, GaitFile)| {
        let robot = builtin(&file.robot).unwrap().unwrap();
        let failures = FailureSet::parse(&file.failures, &robot).unwrap();
        assert_eq!(
            format!(
                "{}-{}.json",
                file.robot,
                failures.to_string().replace(':', "-")
            ),
            *name
        );
        let learning = file.learning.as_ref().unwrap();
        let params = recorded_physics(file, name).unwrap();
        assert_eq!(
            params,
            recorded_physics(&shipped(&file.robot), name).unwrap(),
            "{name}: learned at its healthy gaits' physics"
        );
        assert!(learning.guard.is_some(), "{name}: learned with the guard");
        let bar = learning.max_hinge_separation_m.unwrap();
        let have: Vec<Primitive> = file.primitives.keys().copied().collect();
        assert_eq!(
            have,
            Primitive::for_robot(&robot),
            "{name}: every primitive"
        );
        let p = have[k % have.len()];
        let g = &file.primitives[&p];
        let f = FitnessProblem::new(&robot, &failures, &params, p, learning.seconds)
            .with_max_hinge_separation(bar)
            .evaluate(&g.params);
        assert_eq!(
            f.value.to_bits(),
            g.fitness.unwrap().to_bits(),
            "{name} {p}: re-simulated {f:?}, recorded {:?}",
            g.fitness
        );
    };
    // Two threads, files alternating.
    std::thread::scope(|scope| {
        for half in 0..2 {
            let (files, check) = (&files, &check);
            scope.spawn(move || {
                for (k, f) in files.iter().enumerate().filter(|(k, _)| k % 2 == half) {
                    check(k, f);
                }
            });
        }
    });
}

/// The three experiment robots (issue 27, method §5) ship gaits of the thesis's budget: PSO of 20 particles × 200 iterations per primitive,
/// seed 2016, at today's default physics, with the guard at the reference and at half its step.
#[test]
fn experiment_robots_ship_gaits_of_the_thesis_budget() {
    let robots: &[&str] = &["cross", "dog", "s-shape"];
    for &name in robots {
        let file = shipped(name);
        let learning = file.learning.as_ref().unwrap();
        assert_eq!(learning.optimizer, "pso", "{name}");
        assert_eq!(learning.settings["particles"], 20, "{name}");
        assert_eq!((learning.iterations, learning.seed), (200, 2016), "{name}");
        assert_eq!(
            recorded_physics(&file, name).unwrap(),
            SimParams::default(),
            "{name}"
        );
        let guard: Guard = serde_json::from_value(learning.guard.clone().unwrap()).unwrap();
        assert_eq!(guard.params, Guard::default().params, "{name}");
    }
}

/// The gaits learned at the thesis's budget and not shipped (docs/results/learning, issue 27:
/// the cross learned with CMA-ES, beside its shipped PSO gaits): each file's primitives
/// re-simulate to their recorded fitness bit for bit, at the physics they record.
#[test]
fn the_thesis_budget_gaits_reproduce_their_fitness() {
    let dir = format!("{}/docs/results/learning", env!("CARGO_MANIFEST_DIR"));
    let names = json_files(&dir);
    assert!(!names.is_empty(), "{dir} has no gait file");
    std::thread::scope(|scope| {
        for name in &names {
            let dir = &dir;
            scope.spawn(move || {
                let path = format!("{dir}/{name}");
                let file =
                    GaitFile::from_json(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
                let robot = builtin(&file.robot).unwrap().unwrap();
                let learning = file.learning.as_ref().unwrap();
                assert_eq!(learning.iterations, 200, "{name}");
                let params = recorded_physics(&file, name).unwrap();
                let bar = learning.max_hinge_separation_m.unwrap();
                for (p, g) in &file.primitives {
                    let f = FitnessProblem::new(
                        &robot,
                        &FailureSet::healthy(),
                        &params,
                        *p,
                        learning.seconds,
                    )
                    .with_max_hinge_separation(bar)
                    .evaluate(&g.params);
                    assert_eq!(
                        f.value.to_bits(),
                        g.fitness.unwrap().to_bits(),
                        "{name} {p}: re-simulated {f:?}, recorded {:?}",
                        g.fitness
                    );
                }
            });
        }
    });
}

/// The .json files of a folder, by name in order.
fn json_files(dir: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    names
}
