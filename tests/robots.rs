//! Every shipped robot file parses and builds into a simulation.

#![cfg(not(target_arch = "wasm32"))]

use cosmo::failure::FailureSet;
use cosmo::robot::{builtin, builtin_names, parse_robot};
use cosmo::sim::{SimParams, Simulation};

#[test]
fn every_robot_file_on_disk_is_shipped_and_parses() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
    let mut on_disk = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "robot") {
            let text = std::fs::read_to_string(&path).unwrap();
            let r =
                parse_robot(&text, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
            on_disk.push(r.name);
        }
    }
    on_disk.sort();
    let mut shipped: Vec<String> = builtin_names().map(String::from).collect();
    shipped.sort();
    assert_eq!(on_disk, shipped);
}

#[test]
fn every_shipped_robot_builds_with_spec_sizes() {
    let expected = [
        ("cross", 9),
        ("dog", 9),
        ("s-shape", 9),
        ("snake", 6),
        ("caterpillar", 6),
        ("lizard", 16),
    ];
    for (name, modules) in expected {
        let r = builtin(name).unwrap().unwrap();
        assert_eq!(r.len(), modules, "{name}");
        assert_eq!(r.docks.len(), modules - 1, "{name}: a tree of docks");
        let sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
        assert_eq!(sim.hinge_count(), modules, "{name}: every hinge can move");
        // Merging docked halves: a tree of n modules with n − 1 docks has n + 1 bodies.
        assert_eq!(sim.body_count(), modules + 1, "{name}");
    }
    let snake = builtin("snake").unwrap().unwrap();
    assert!(snake.is_line());
    assert!(!builtin("cross").unwrap().unwrap().is_line());
}

#[test]
fn cross_is_ten_bodies_and_nine_hinges() {
    let r = builtin("cross").unwrap().unwrap();
    let sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
    assert_eq!((sim.body_count(), sim.hinge_count()), (10, 9));
}
