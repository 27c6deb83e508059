//! The bindings' option types (`cosmo::options`) and the TypeScript that declares
//! them (node/index.d.ts, www/src): the same fields on both sides, so a field added on one side
//! only fails here.

#![cfg(not(target_arch = "wasm32"))]

use cosmo::options::{
    ExperimentOverrides, LearnOptions, PlanOptions, RecoverOptions, SimulateOptions,
};
use std::collections::BTreeSet;

/// The fields of `interface NAME { ... }` in a TypeScript file.
fn ts_fields(file: &str, name: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(format!("{}/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let start = text
        .find(&format!("interface {name} {{"))
        .unwrap_or_else(|| panic!("{file}: no interface {name}"));
    let body = &text[start..];
    let body = &body[body.find('{').unwrap() + 1..body.find("\n}").unwrap()];
    body.lines()
        .map(str::trim)
        .filter(|l| !l.starts_with("/*") && !l.starts_with('*') && !l.starts_with("//"))
        .filter_map(|l| {
            let key = l.split([':', '?']).next()?.trim();
            (!key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric()))
                .then(|| key.to_string())
        })
        .collect()
}

/// The fields of an options type, as it serialises (camelCase).
fn core_fields<T: serde::Serialize + Default>() -> BTreeSet<String> {
    match serde_json::to_value(T::default()).unwrap() {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        v => panic!("not an object: {v}"),
    }
}

fn with(mut s: BTreeSet<String>, extra: &[&str]) -> BTreeSet<String> {
    s.extend(extra.iter().map(|e| e.to_string()));
    s
}

#[test]
fn typescript_declares_the_cores_option_fields() {
    let cases: Vec<(&str, &str, BTreeSet<String>)> = vec![
        (
            "node/index.d.ts",
            "SimulateOptions",
            core_fields::<SimulateOptions>(),
        ),
        (
            "node/index.d.ts",
            "LearnOptions",
            core_fields::<LearnOptions>(),
        ),
        // node's plan() takes a goal too, applied to the finished tree.
        (
            "node/index.d.ts",
            "PlanOptions",
            with(core_fields::<PlanOptions>(), &["goal"]),
        ),
        (
            "node/index.d.ts",
            "RecoverOptions",
            core_fields::<RecoverOptions>(),
        ),
        (
            "www/src/learn.ts",
            "LearnOptions",
            core_fields::<LearnOptions>(),
        ),
        (
            "www/src/plan.ts",
            "PlanOptions",
            core_fields::<PlanOptions>(),
        ),
        (
            "www/src/recover.ts",
            "RecoverOptions",
            core_fields::<RecoverOptions>(),
        ),
        (
            "www/src/experiment.ts",
            "ExperimentOverrides",
            core_fields::<ExperimentOverrides>(),
        ),
    ];
    for (file, name, core) in cases {
        let ts = ts_fields(file, name);
        assert_eq!(ts, core, "{file}: interface {name} against the core's");
    }
}

#[test]
fn options_refuse_unknown_fields_and_default_as_the_cli() {
    let e = serde_json::from_str::<LearnOptions>(r#"{"particels": 3}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `particels`"), "{e}");
    let d = LearnOptions::default();
    assert_eq!((d.particles, d.iterations, d.seconds), (20, 200, 15.0));
    let p = PlanOptions::default();
    assert_eq!((p.iterations, p.expansions, p.seconds), (300, 10, 15.0));
    let r = RecoverOptions::default();
    assert_eq!(
        (
            r.plan_iterations,
            r.learn_iterations,
            r.rounds,
            r.healthy_runs
        ),
        (300, 200, 3, 3)
    );
}
