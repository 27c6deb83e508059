//! What every reader of outside input must hold on any bytes: no panic, no hang, and a value
//! it accepts that survives being written and read again. These are the bodies of the fuzz
//! targets (fuzz/, run with cargo-fuzz) and of the test that runs them on seeded mutations of
//! the shipped files (tests/hostile.rs), so both check the same thing. Each takes the bytes a
//! user could hand the program and panics only if a reader broke its promise; each says whether
//! the reader accepted the bytes (the test checks that every shipped file is accepted).

use crate::cosmo_plan::PlanFile;
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::plan::polygon::parse_map;
use crate::robot::parse_robot;
use crate::study::{parse_experiment, to_csv, ExperimentResults, Shard};

fn text(bytes: &[u8]) -> Option<&str> {
    std::str::from_utf8(bytes).ok()
}

/// A robot file: parsed, and if accepted, written and read back to the same robot.
pub fn robot(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let Ok(r) = parse_robot(t, "fuzz.robot") else {
        return false;
    };
    let again = parse_robot(&r.to_text(), "again.robot").expect("a written robot reads back");
    assert_eq!(again.len(), r.len());
    // Failure specifications against it.
    let _ = FailureSet::parse(t.lines().next().unwrap_or(""), &r);
    true
}

/// An obstacle map: parsed; an accepted map's points are inside its space.
pub fn map(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let Ok(m) = parse_map(t, "fuzz.map") else {
        return false;
    };
    let inside = |p: [f64; 2]| p[0] >= 0.0 && p[0] <= m.size[0] && p[1] >= 0.0 && p[1] <= m.size[1];
    assert!(inside([m.start[0], m.start[1]]) && inside(m.goal));
    assert!(m
        .obstacles
        .iter()
        .all(|o| o.vertices.len() >= 3 && o.vertices.iter().all(|&v| inside(v))));
    true
}

/// An experiment file: parsed; an accepted one has a robot and cases, checked against the
/// shipped robot it names (if it names one).
pub fn experiment(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let Ok(e) = parse_experiment(t, "fuzz.experiment") else {
        return false;
    };
    assert!(!e.robot.is_empty() && !e.cases.is_empty() && e.runs >= 1);
    match crate::robot::builtin(&e.robot) {
        Some(Ok(r)) => e.check_cases(&r, "fuzz.experiment").is_ok(),
        _ => true,
    }
}

/// A gait file: read strictly; an accepted one writes and reads back equal, and is checked
/// against a shipped robot of its name.
pub fn gait_file(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let Ok(g) = GaitFile::from_json(t, "fuzz.json") else {
        return false;
    };
    let back = GaitFile::from_json(&serde_json::to_string(&g).expect("serialises"), "again")
        .expect("a written gait file reads back");
    assert_eq!(back, g);
    match crate::robot::builtin(&g.robot) {
        Some(Ok(r)) => g.check_for(&r, "fuzz.json").is_ok(),
        _ => true,
    }
}

/// A plan file: read strictly; an accepted one writes and reads back, and the path to any of
/// its vertices ends (its parents come before it).
pub fn plan_file(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let Ok(p) = PlanFile::from_json(t, "fuzz.json") else {
        return false;
    };
    let back = PlanFile::from_json(&p.to_json(), "again").expect("a written plan reads back");
    assert_eq!(back.to_json(), p.to_json());
    let n = p.nearest([0.0, 0.0]);
    let _ = p.primitives_to(n);
    p.robot().is_ok()
}

/// A results file (or shard): read and checked whole; an accepted one turns into CSV and
/// merges with itself alone if it is one whole experiment.
pub fn results(bytes: &[u8]) -> bool {
    let Some(t) = text(bytes) else { return false };
    let _ = Shard::parse(t);
    let Ok((r, _)) = ExperimentResults::from_json(t, "fuzz.json") else {
        return false;
    };
    let _ = to_csv(&r);
    if r.shard.is_none() {
        let merged =
            crate::study::merge(std::slice::from_ref(&r)).expect("a whole file merges alone");
        assert_eq!(merged, r);
    }
    true
}
