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
