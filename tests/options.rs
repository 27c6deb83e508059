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

/// The default `cosmo COMMAND --help` shows for `--FLAG`.
fn cli_default(command: &str, flag: &str) -> f64 {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args([command, "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    let start = help
        .find(&format!("--{flag} <"))
        .unwrap_or_else(|| panic!("cosmo {command} has no --{flag}"));
    let block = &help[start..];
    let at = block.find("[default: ").unwrap() + "[default: ".len();
    let value = &block[at..at + block[at..].find(']').unwrap()];
    value.parse().unwrap()
}

/// The options refuse unknown fields, and the CLI's defaults are the core's: what each flag's
/// help shows as its default is the options type's `Default`, which the bindings (node, the
/// browser) deserialise into.
#[test]
fn options_refuse_unknown_fields_and_default_as_the_cli() {
    let e = serde_json::from_str::<LearnOptions>(r#"{"particels": 3}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `particels`"), "{e}");
    let d = LearnOptions::default();
    let p = PlanOptions::default();
    let r = RecoverOptions::default();
    let table: [(&str, &str, f64); 18] = [
        ("learn", "particles", d.particles as f64),
        ("learn", "iterations", d.iterations as f64),
        ("learn", "seed", d.seed as f64),
        ("learn", "seconds", d.seconds),
        (
            "learn",
            "max-hinge-separation-mm",
            d.max_hinge_separation_mm,
        ),
        ("plan", "iterations", p.iterations as f64),
        ("plan", "max-expansions", p.expansions as f64),
        ("plan", "seed", p.seed as f64),
        ("plan", "seconds", p.seconds),
        ("recover", "seed", r.seed as f64),
        ("recover", "iterations", r.plan_iterations as f64),
        ("recover", "max-expansions", r.expansions as f64),
        ("recover", "learn-iterations", r.learn_iterations as f64),
        ("recover", "particles", r.particles as f64),
        ("recover", "rounds", r.rounds as f64),
        ("recover", "healthy-runs", r.healthy_runs as f64),
        ("recover", "margin", r.margin_percent),
        ("recover", "seconds", r.seconds),
    ];
    for (command, flag, core) in table {
        assert_eq!(cli_default(command, flag), core, "cosmo {command} --{flag}");
    }
    // The method's budgets (method §5, §6, §8), whichever side states them.
    assert_eq!((d.particles, d.iterations, d.seconds), (20, 200, 15.0));
    assert_eq!((p.iterations, p.expansions, p.seconds), (300, 10, 15.0));
}
