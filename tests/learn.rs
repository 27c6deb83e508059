//! `cosmo learn`: reproducible whatever the thread count, and its recorded fitness is what
//! `cosmo simulate` gives for the learned gait, bit for bit.

#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn cosmo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(args)
        .output()
        .unwrap()
}

fn learn(optimizer: &str, threads: &str, out: &std::path::Path) -> String {
    let o = cosmo(&[
        "learn",
        "dog",
        "--primitive",
        "left",
        "--particles",
        "4",
        "--iterations",
        "2",
        "--seconds",
        "2",
        "--seed",
        "5",
        "--fail",
        "2:fix",
        "--threads",
        threads,
        "--optimizer",
        optimizer,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn learning_is_reproducible_and_simulate_gives_the_recorded_fitness() {
    let dir = std::env::temp_dir().join(format!("cosmo-learn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let one = learn("pso", "1", &dir.join("one.json"));
    let two = learn("pso", "2", &dir.join("two.json"));
    assert_eq!(one, two, "the thread count changed the gait file");
    let es1 = learn("cmaes", "1", &dir.join("es1.json"));
    assert_eq!(es1, learn("cmaes", "2", &dir.join("es2.json")));
    assert_ne!(es1, one);
    let es: serde_json::Value = serde_json::from_str(&es1).unwrap();
    assert_eq!(es["learning"]["optimizer"], "cmaes");

    let file: serde_json::Value = serde_json::from_str(&one).unwrap();
    assert_eq!(file["failures"], "2:fix");
    assert_eq!(file["learning"]["seed"], 5);
    let left = &file["primitives"]["left"];
    assert_eq!(left["history"].as_array().unwrap().len(), 2);
    let recorded = left["fitness"].as_f64().unwrap();

    let o = cosmo(&[
        "simulate",
        "dog",
        "--gait",
        dir.join("one.json").to_str().unwrap(),
        "--primitive",
        "left",
        "--seconds",
        "2",
        "--fail",
        "2:fix",
        "--json",
    ]);
    assert!(o.status.success());
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        report["progress"].as_f64().unwrap().to_bits(),
        recorded.to_bits()
    );
}

#[test]
fn line_shaped_robots_have_no_sideways_primitives() {
    let o = cosmo(&["learn", "snake", "--primitive", "left", "--iterations", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("forward and backward primitives only"));
}

#[test]
fn runs_past_the_accuracy_bar_score_the_worst_and_are_counted() {
    let dir = std::env::temp_dir().join(format!("cosmo-bar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("strict.json");
    // A bar of 1 µm: no run of the iterative joint solver keeps it, so every evaluation is
    // rejected, counted, and the best is the documented worst score.
    let o = cosmo(&[
        "learn",
        "snake",
        "--primitive",
        "forward",
        "--particles",
        "3",
        "--iterations",
        "1",
        "--seconds",
        "1",
        "--max-hinge-separation-mm",
        "0.001",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let g = &file["primitives"]["forward"];
    assert_eq!(g["inaccurate"], 3, "{g}");
    assert_eq!(g["fitness"], -1000.0);
    assert_eq!(file["learning"]["max_hinge_separation_m"], 1e-6);

    let bad = cosmo(&["learn", "snake", "--max-hinge-separation-mm", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("max_hinge_separation_mm = 0 is out of range"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// At a small budget (6 particles of 4 s): the budget flags reach the run, and one thread and
/// two give the same gait file. A budget out of range is refused as `cosmo learn` refuses it.
#[test]
fn the_learning_benchmark_compares_thread_counts_on_the_same_run() {
    let o = cosmo(&[
        "bench",
        "caterpillar",
        "--learning",
        "--iterations",
        "1",
        "--particles",
        "6",
        "--seconds",
        "4",
        "--threads",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["same_gait_file"], true);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["threads"], 1);
    assert_eq!(runs[1]["threads"], 2);
    assert!(runs.iter().all(|r| r["evaluations"] == 6));
    assert!(v["speedup"].as_f64().unwrap() > 0.0);
    let bad = cosmo(&["bench", "--learning", "--particles", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("particles"), "{err}");
}

/// The dog's forward gait shipped before the convergence study: 11.89 units at the physics it was
/// learned with (1/60 s × 9 × 1, the old default), −0.07 at the reference. Learning there from it
/// must not keep it: the guard re-simulates
/// the warm start and every new best at the reference and scores those that do not hold as the
/// worst; without the guard it stays the best.
#[test]
fn the_guard_catches_a_gait_that_lives_in_solver_error() {
    use cosmo::cpg::{GaitFile, Primitive};
    use cosmo::failure::FailureSet;
    use cosmo::learn::{learn, LearnConfig, OptimizerChoice};
    let robot = cosmo::robot::builtin("dog").unwrap().unwrap();
    let file = GaitFile::from_json(
        include_str!("data/unconverged-dog-forward.json"),
        "unconverged-dog-forward.json",
    )
    .unwrap();
    let run = |guard: bool| {
        let mut config = LearnConfig::new(&robot);
        config.primitives = vec![Primitive::Forward];
        config.params = cosmo::sim::SimParams::recorded_before_physics(1.0 / 60.0, 9);
        config.optimizer = OptimizerChoice::Pso(cosmo::optimize::PsoParams {
            particles: 2,
            ..Default::default()
        });
        config.iterations = 1;
        config.seed = 3;
        config.warm_start = Some(file.clone());
        if !guard {
            config.guard = None;
        }
        learn(
            &robot,
            &FailureSet::healthy(),
            &config,
            &mut |p, b| p.evaluate_all(b),
            &mut |_| {},
        )
        .unwrap()
        .primitives[&Primitive::Forward]
            .clone()
    };
    let unguarded = run(false);
    assert_eq!(
        unguarded.params,
        file.primitives[&Primitive::Forward].params
    );
    assert!(unguarded.fitness.unwrap() > 11.0, "{:?}", unguarded.fitness);
    let guarded = run(true);
    // The warm start and particle 0 (which starts on it) are rejected at least.
    assert!(guarded.unconverged >= 2, "{guarded:?}");
    assert!(guarded.checks >= guarded.unconverged);
    assert!(guarded.fitness.unwrap() < 11.0, "{:?}", guarded.fitness);
}

/// `cosmo learn` takes the physics flags and records the whole physics in the gait file; a plan
/// from that file runs at it without flags.
#[test]
fn learning_physics_is_recorded_and_planned_with() {
    let dir = std::env::temp_dir().join(format!("cosmo-learn-physics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("gait.json");
    let f = file.to_str().unwrap();
    let o = cosmo(&[
        "learn",
        "caterpillar",
        "--primitive",
        "forward",
        "--particles",
        "2",
        "--iterations",
        "1",
        "--seconds",
        "1",
        "--no-guard",
        "--pgs-iterations",
        "2",
        "--out",
        f,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let gait: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(gait["learning"]["physics"]["pgs_iterations"], 2);
    assert!(gait["learning"].get("guard").is_none());
    let sim = cosmo(&[
        "simulate",
        "caterpillar",
        "--gait",
        f,
        "--seconds",
        "1",
        "--json",
    ]);
    // Played at the physics the file records (2 PGS passes), without a flag saying so.
    let sim: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
    assert_eq!(
        sim["progress"].as_f64().unwrap().to_bits(),
        gait["primitives"]["forward"]["fitness"]
            .as_f64()
            .unwrap()
            .to_bits()
    );
    let plan = cosmo(&[
        "plan",
        "caterpillar",
        "--gait",
        f,
        "--iterations",
        "1",
        "--max-expansions",
        "1",
        "--seconds",
        "1",
        "--json",
    ]);
    assert!(
        plan.status.success(),
        "{}",
        String::from_utf8_lossy(&plan.stderr)
    );
    let plan: serde_json::Value = serde_json::from_slice(&plan.stdout).unwrap();
    assert_eq!(plan["physics"]["pgs_iterations"], 2);
    std::fs::remove_dir_all(&dir).ok();
}
