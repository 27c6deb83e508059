//! Failure experiments through the CLI: the tiny shipped experiment runs whole and in shards,
//! and the merged shards are the whole run, bit for bit; outputs and errors.

#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn cosmo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(args)
        .output()
        .unwrap()
}

const TINY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/experiments/tiny.experiment"
);

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn merged_shards_are_the_unsharded_run_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("cosmo-exp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let (whole, csv, svg) = (p("whole.json"), p("whole.csv"), p("whole.svg"));
    ok(&cosmo(&[
        "experiment",
        TINY,
        "--out",
        &whole,
        "--csv",
        &csv,
        "--svg",
        &svg,
    ]));
    for i in 0..3 {
        let shard = format!("{i}/3");
        ok(&cosmo(&[
            "experiment",
            TINY,
            "--shard",
            &shard,
            "--threads",
            "1",
            "--out",
            &p(&format!("s{i}.json")),
        ]));
    }
    let merged = p("merged.json");
    ok(&cosmo(&[
        "merge",
        &p("s2.json"),
        &p("s0.json"),
        &p("s1.json"),
        "--out",
        &merged,
    ]));
    let a = std::fs::read_to_string(&whole).unwrap();
    assert_eq!(a, std::fs::read_to_string(&merged).unwrap());

    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(v["healthy"].as_array().unwrap().len(), 2);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        let runs = c["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 2);
        for r in runs {
            // The threshold (50 %) is out of reach: every run detaches, re-learns, fails.
            assert_eq!(r["outcome"], "not_recovered");
            assert_eq!(r["modules_after_detaching"], 5);
            assert!(r["after_detaching_percent"].as_f64().is_some());
        }
    }
    let shard0: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("s0.json")).unwrap()).unwrap();
    assert_eq!(shard0["shard"]["count"], 3);
    let csv = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2 + 4,
        "header, healthy runs, case runs"
    );
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("threshold 50 %"));

    // A missing or repeated shard is an error, not a partial result.
    let o = cosmo(&["merge", &p("s0.json"), &p("s1.json")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 2/3 is missing"));
    let o = cosmo(&["merge", &p("s0.json"), &p("s0.json"), &p("s1.json")]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("given twice"));

    // A tampered shard is refused, naming the file and the unit (shard 0 of 3 holds run 0 of
    // the first case and run 1 of the second).
    type Edit = fn(&mut serde_json::Value);
    let tampered: [(Edit, &str); 17] = [
        (
            |s| s["cases"][0]["runs"] = serde_json::json!([]),
            "case 'middle-free': runs [], expected [0]",
        ),
        (
            |s| {
                let r = s["cases"][1]["runs"][0].clone();
                s["cases"][1]["runs"].as_array_mut().unwrap().push(r)
            },
            "extra or repeated",
        ),
        (
            |s| s["cases"][0]["runs"][0]["run"] = 99.into(),
            "runs [99], expected [0]",
        ),
        (
            |s| s["cases"][0]["name"] = "renamed".into(),
            "case 0: 'renamed'",
        ),
        (
            |s| s["cases"][0]["failures"] = "1:fix".into(),
            "case 0: 'middle-free' (1:fix)",
        ),
        (
            |s| s["cases"][0]["runs"][0]["modules_after_detaching"] = 99.into(),
            "modules_after_detaching 99",
        ),
        (
            |s| s["cases"][0]["runs"][0]["initial_percent"] = (-50.0).into(),
            "initial_percent: -50 %",
        ),
        (
            |s| s["cases"][1]["runs"][0]["before_detaching_percent"] = 1000.0.into(),
            "before_detaching_percent: 1000 %",
        ),
        (
            |s| s["shard"] = serde_json::json!({"index": 5, "count": 2}),
            "shard 5/2",
        ),
        (
            |s| s["shard"] = serde_json::json!({"index": 0, "count": 0}),
            "shard 0/0",
        ),
        (
            |s| s["shard"]["count"] = u64::MAX.into(),
            "shard 0/18446744073709551615",
        ),
        (|s| s["modules"] = 99.into(), "healthy run 0: digest"),
        // A number edited by hand within its range: the unit's digest no longer matches.
        (
            |s| {
                let x = s["cases"][0]["runs"][0]["initial_percent"]
                    .as_f64()
                    .unwrap();
                s["cases"][0]["runs"][0]["initial_percent"] = (x + 1.0).into()
            },
            "case 'middle-free' run 0: digest",
        ),
        (
            |s| s["threshold_percent"] = 40.0.into(),
            "threshold_percent: 40 %, but the experiment and its healthy runs give 50 %",
        ),
        (
            |s| {
                s["cases"][1]["runs"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("digest");
            },
            "case 'end-fix' run 1: no digest",
        ),
        (|s| s["extra"] = 1.into(), "unknown field `extra`"),
        (
            |s| s["healthy"][0]["coverage_percent"] = "x".into(),
            "healthy[0].coverage_percent: invalid type",
        ),
    ];
    for (edit, expected) in tampered {
        let mut bad = shard0.clone();
        edit(&mut bad);
        std::fs::write(p("bad.json"), bad.to_string()).unwrap();
        let o = cosmo(&["merge", &p("bad.json"), &p("s1.json"), &p("s2.json")]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{expected}: {err}");
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
        assert!(err.contains(&p("bad.json")), "{err}");
    }
    // Runs swapped between cases (same run index and seed): only the digests can tell.
    let mut swapped: serde_json::Value = serde_json::from_str(&a).unwrap();
    let first = swapped["cases"][0]["runs"][0].take();
    let second = std::mem::replace(&mut swapped["cases"][1]["runs"][0], first);
    swapped["cases"][0]["runs"][0] = second;
    std::fs::write(p("swapped.json"), swapped.to_string()).unwrap();
    let o = cosmo(&["merge", &p("swapped.json")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("case 'middle-free' run 0: digest"), "{err}");
    // A file written before digests (none anywhere) is read, with a warning that says so.
    let mut old: serde_json::Value = serde_json::from_str(&a).unwrap();
    for h in old["healthy"].as_array_mut().unwrap() {
        h.as_object_mut().unwrap().remove("digest");
    }
    for c in old["cases"].as_array_mut().unwrap() {
        for r in c["runs"].as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove("digest");
        }
    }
    std::fs::write(p("old.json"), old.to_string()).unwrap();
    let o = cosmo(&["merge", &p("old.json")]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("written before results carried digests"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_experiment_files_say_where() {
    let dir = std::env::temp_dir().join(format!("cosmo-badexp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.experiment");
    std::fs::write(&f, "robot cross\ncase a 0:fix\ncase b 9:fix\n").unwrap();
    let o = cosmo(&["experiment", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.experiment:3: case b"), "{err}");
    std::fs::write(&f, "robot cross\ncase a 0:fix\n").unwrap();
    let o = cosmo(&["experiment", f.to_str().unwrap(), "--shard", "2/2"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_shipped_experiments_parse_with_the_cases_spec_9_asks_for() {
    for (name, cases) in [("cross", 14), ("dog", 10), ("s-shape", 4)] {
        let path = format!(
            "{}/robots/experiments/{name}.experiment",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let e = cosmo::study::parse_experiment(&text, &path).unwrap();
        assert_eq!(e.cases.len(), cases, "{name}");
        let robot = cosmo::robot::builtin(&e.robot).unwrap().unwrap();
        let sets = e.check_cases(&robot, &path).unwrap();
        assert!(sets.iter().all(|s| !s.is_empty()));
        assert_eq!(e.runs, 10);
    }
}

#[test]
fn work_two_runs_share_is_done_once_and_changes_nothing() {
    // Fix and free on the same end module detach into the same robot; with no re-learning
    // before detaching (rounds 0) both carry the healthy gaits onto it, so the plan after
    // detaching is the same work, done once.
    let dir = std::env::temp_dir().join(format!("cosmo-memo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("pair.experiment");
    std::fs::write(
        &f,
        "robot snake\nruns 1\nseed 3\nplan-iterations 2\nmax-expansions 1\nprimitive-seconds 1\n\
         learn-iterations 1\nparticles 2\nrounds 0\nthreshold 100\ncase end-fix 0:fix\ncase end-free 0:free\n",
    )
    .unwrap();
    let f = f.to_str().unwrap();
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    // Two threads: by default (auto) one run at a time, so the shared work is reused.
    let o = cosmo(&["experiment", f, "--threads", "2", "--out", &p("whole.json")]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("3 computed, 1 reused"), "{err}");
    assert!(!err.contains("side by side"), "{err}");
    // More threads than a plan's four primitives use: by default the runs go side by side.
    let o = cosmo(&["experiment", f, "--threads", "5", "--out", &p("auto.json")]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("runs side by side on 5 threads"), "{err}");
    let o = cosmo(&["experiment", f, "--threads", "5", "--parallel-runs=never"]);
    ok(&o);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("side by side"));
    // The same runs apart (each shard its own process, nothing shared) and side by side.
    for i in 0..2 {
        let shard = format!("{i}/2");
        ok(&cosmo(&[
            "experiment",
            f,
            "--shard",
            &shard,
            "--out",
            &p(&format!("s{i}.json")),
        ]));
    }
    ok(&cosmo(&[
        "merge",
        &p("s0.json"),
        &p("s1.json"),
        "--out",
        &p("merged.json"),
    ]));
    // Apart, the second shard told what the first did (its checkpoint): the plan after
    // detaching is reused, and the results are the same.
    ok(&cosmo(&[
        "experiment",
        f,
        "--shard",
        "0/2",
        "--checkpoint",
        &p("c0.json"),
    ]));
    let o = cosmo(&[
        "experiment",
        f,
        "--shard",
        "1/2",
        "--memo-from",
        &p("c0.json"),
        "--out",
        &p("s1-memo.json"),
    ]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("2 plans and 0 re-learnings remembered from"),
        "{err}"
    );
    assert!(err.contains("1 computed, 1 reused"), "{err}");
    assert_eq!(
        std::fs::read_to_string(p("s1.json")).unwrap(),
        std::fs::read_to_string(p("s1-memo.json")).unwrap()
    );
    // Results are not a checkpoint: refused, naming the file.
    let o = cosmo(&["experiment", f, "--memo-from", &p("s0.json")]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("s0.json") && err.contains("--checkpoint"),
        "{err}"
    );
    ok(&cosmo(&[
        "experiment",
        f,
        "--parallel-runs",
        "--out",
        &p("side.json"),
    ]));
    let whole = std::fs::read_to_string(p("whole.json")).unwrap();
    assert_eq!(whole, std::fs::read_to_string(p("merged.json")).unwrap());
    assert_eq!(whole, std::fs::read_to_string(p("side.json")).unwrap());
    assert_eq!(whole, std::fs::read_to_string(p("auto.json")).unwrap());
    let v: serde_json::Value = serde_json::from_str(&whole).unwrap();
    let after: Vec<f64> = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["runs"][0]["after_detaching_percent"].as_f64().unwrap())
        .collect();
    assert_eq!(after[0].to_bits(), after[1].to_bits());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_killed_shard_resumes_from_its_checkpoint_to_the_same_results() {
    let dir = std::env::temp_dir().join(format!("cosmo-exp-cp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let (first, again, cp) = (p("first.json"), p("again.json"), p("cp.json"));
    let shard = ["--shard", "1/2"];
    let run = |out: &str| {
        let mut args = vec!["experiment", TINY, "--checkpoint", &cp, "--out", out];
        args.extend(shard);
        cosmo(&args)
    };
    ok(&run(&first));
    // The checkpoint holds every unit of the shard: both healthy runs and its two recoveries.
    let mut c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cp).unwrap()).unwrap();
    assert_eq!(c["healthy"].as_array().unwrap().len(), 2);
    assert_eq!(c["runs"].as_object().unwrap().len(), 2);
    // As if killed during its last recovery run: that run is not in the checkpoint.
    let last = c["runs"].as_object().unwrap().keys().max().unwrap().clone();
    c["runs"].as_object_mut().unwrap().remove(&last);
    std::fs::write(&cp, c.to_string()).unwrap();
    let o = run(&again);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("2 healthy and 1 recovery runs already done"),
        "{err}"
    );
    assert!(
        err.contains("1/4 runs done") || err.contains("3/4 runs done"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&first).unwrap(),
        std::fs::read_to_string(&again).unwrap(),
        "a resumed run ends with the uninterrupted run's results, byte for byte"
    );
    // Another shard's checkpoint is refused, naming what differs.
    let o = cosmo(&["experiment", TINY, "--checkpoint", &cp, "--shard", "0/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard: 1/2, but this run is shard 0/2"));
    let o = cosmo(&[
        "experiment",
        TINY,
        "--checkpoint",
        &cp,
        "--shard",
        "1/2",
        "--seed",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another experiment's"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The shipped findings are what their shards merge into: `cosmo merge` of docs/results/shards
/// gives docs/results/*.json, and its CSV and box plot, byte for byte (no simulation: the
/// shards hold the runs), so a hand edit of a published number, or a CSV that no longer says
/// what its JSON says, fails here.
#[test]
fn the_shipped_results_are_the_merge_of_their_shards_byte_for_byte() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results");
    let dir = std::env::temp_dir().join(format!("cosmo-shipped-merge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, shards) in [("cross", 8), ("dog", 4), ("s-shape", 2)] {
        let inputs: Vec<String> = (0..shards)
            .map(|i| {
                let p = root.join(format!("shards/{name}-{i}-of-{shards}.json"));
                p.to_string_lossy().into_owned()
            })
            .collect();
        let out = |ext: &str| {
            dir.join(format!("{name}.{ext}"))
                .to_string_lossy()
                .into_owned()
        };
        let mut args = vec!["merge"];
        args.extend(inputs.iter().map(String::as_str));
        let (json, csv, svg) = (out("json"), out("csv"), out("svg"));
        args.extend(["--out", &json, "--csv", &csv, "--svg", &svg]);
        ok(&cosmo(&args));
        for ext in ["json", "csv", "svg"] {
            let shipped = std::fs::read(root.join(format!("{name}.{ext}"))).unwrap();
            assert!(
                std::fs::read(out(ext)).unwrap() == shipped,
                "docs/results/{name}.{ext} is not the merge of its {shards} shards"
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn healthy_only_runs_the_healthy_plans_of_the_whole_experiment_and_nothing_else() {
    let dir = std::env::temp_dir().join(format!("cosmo-exp-healthy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let budget = ["--plan-iterations", "6", "--primitive-seconds", "2"];
    let (whole, healthy, csv, svg) = (
        p("whole.json"),
        p("healthy.json"),
        p("healthy.csv"),
        p("healthy.svg"),
    );
    ok(&cosmo(
        &[&["experiment", TINY], &budget[..], &["--out", &whole]].concat(),
    ));
    let o = cosmo(
        &[
            &["experiment", TINY, "--healthy-only"],
            &budget[..],
            &["--out", &healthy, "--csv", &csv, "--svg", &svg],
        ]
        .concat(),
    );
    ok(&o);
    // Its box plot is of healthy runs: no legend for broken modules kept or detached.
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.contains("2 healthy runs") && drawing.contains("healthy runs"));
    assert!(!drawing.contains("broken modules") && !drawing.contains("detaching"));
    // No recovery ran: no plan of a broken robot, no re-learning.
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("0 computed, 0 reused"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap()
    };
    let (w, h) = (read(&whole), read(&healthy));
    let coverages = |v: &serde_json::Value| -> Vec<(u64, f64)> {
        v["healthy"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                (
                    r["seed"].as_u64().unwrap(),
                    r["coverage_percent"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(coverages(&h), coverages(&w));
    assert_eq!(coverages(&h).len(), 2);
    assert_eq!(h["threshold_percent"], w["threshold_percent"]);
    // The file says what ran: the experiment without its cases, and no case results.
    assert_eq!(h["experiment"]["cases"].as_array().unwrap().len(), 0);
    assert_eq!(h["cases"].as_array().unwrap().len(), 0);
    assert_eq!(w["cases"].as_array().unwrap().len(), 2);
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 3, "{rows}");
    assert!(rows.lines().skip(1).all(|l| l.contains(",healthy,")));
    // It merges with itself only as the whole it is, and a shard of it is refused.
    ok(&cosmo(&["merge", &healthy, "--out", &p("merged.json")]));
    assert_eq!(
        std::fs::read_to_string(p("merged.json")).unwrap(),
        std::fs::read_to_string(&healthy).unwrap()
    );
    let o = cosmo(&["experiment", TINY, "--healthy-only", "--shard", "0/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to shard"));

    // The whole experiment with its healthy runs taken from them plans none of them again,
    // and writes the whole run's results byte for byte.
    let taken = p("taken.json");
    let o = cosmo(
        &[
            &["experiment", TINY, "--healthy-from", &healthy],
            &budget[..],
            &["--out", &taken],
        ]
        .concat(),
    );
    ok(&o);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(log.contains("2 healthy runs taken from"), "{log}");
    assert!(!log.contains("healthy plan"), "{log}");
    assert_eq!(
        std::fs::read_to_string(&taken).unwrap(),
        std::fs::read_to_string(&whole).unwrap()
    );
    // Healthy runs of another planning budget are refused, before anything runs.
    let o = cosmo(&["experiment", TINY, "--healthy-from", &healthy]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("healthy plans are not this experiment's"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// scripts/thesis.sh, the steps the thesis-budget runs are made of (docs/results/thesis), on the
/// tiny experiment: the healthy runs alone, then the cases in two shards taking them, merged,
/// are the unsharded run with no re-learning, byte for byte.
#[test]
fn the_thesis_script_s_steps_merge_to_the_unsharded_run() {
    let dir = std::env::temp_dir().join(format!("cosmo-thesis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/thesis.sh");
    let step = |args: &[&str]| {
        let o = Command::new("bash")
            .arg(script)
            .args(args)
            .env("OUT", &dir)
            .env("COSMO", env!("CARGO_BIN_EXE_cosmo"))
            .output()
            .unwrap();
        ok(&o);
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    step(&["healthy", "tiny"]);
    for shard in ["0/2", "1/2"] {
        let log = step(&["initial", "tiny", shard, "2"]);
        assert!(log.contains("2 healthy runs taken from"), "{log}");
        // Each shard is handed what the ones before it did.
        assert_eq!(
            log.contains("remembered from") && log.contains("tiny-initial-0-of-2.checkpoint"),
            shard == "1/2",
            "{log}"
        );
    }
    step(&["merge", "tiny", "2"]);
    let whole = dir.join("whole.json");
    ok(&cosmo(&[
        "experiment",
        TINY,
        "--rounds",
        "0",
        "--out",
        whole.to_str().unwrap(),
    ]));
    let merged = std::fs::read_to_string(dir.join("tiny-initial.json")).unwrap();
    assert_eq!(merged, std::fs::read_to_string(&whole).unwrap());
    let v: serde_json::Value = serde_json::from_str(&merged).unwrap();
    for c in v["cases"].as_array().unwrap() {
        for r in c["runs"].as_array().unwrap() {
            // No re-learning: one plan keeping the broken modules, one after detaching them.
            assert_eq!(r["step_coverages"].as_array().unwrap().len(), 2, "{r}");
        }
    }
    // The full recovery, in shards handed what `initial` did: each run's first plan is its
    // plan there, reused; merged, the file's own unsharded experiment.
    for shard in ["0/2", "1/2"] {
        let log = step(&["recover", "tiny", shard, "2"]);
        assert!(log.contains("tiny-initial-1-of-2.checkpoint"), "{log}");
        let reused = log.lines().find_map(|l| {
            l.strip_suffix(" reused")?
                .rsplit(' ')
                .next()?
                .parse::<usize>()
                .ok()
        });
        assert!(reused >= Some(2), "{log}");
    }
    step(&["merge", "tiny", "2", "recover"]);
    ok(&cosmo(&[
        "experiment",
        TINY,
        "--out",
        whole.to_str().unwrap(),
    ]));
    assert_eq!(
        std::fs::read_to_string(dir.join("tiny-recover.json")).unwrap(),
        std::fs::read_to_string(&whole).unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The results at the thesis's budget (docs/results/thesis, scripts/thesis.sh), and beside them
/// the healthy runs of today's gaits at the reduced budget (docs/results/thesis/reduced): each
/// file whole and sealed, at its experiment file's seed, at the thesis's planning budget (the
/// file's) or the reduced one (scripts/reduced-budget.sh's), of the robot's shipped gaits and their
/// physics; a healthy file holds every healthy run it was asked for; each CSV and SVG beside a
/// file is what `cosmo merge` writes from it (a lone shard, which merge will not take, is checked
/// for the rest).
#[test]
fn the_thesis_budget_results_are_of_their_files_budgets_and_the_shipped_gaits() {
    use cosmo::study::{parse_experiment, ExperimentResults, Sealed};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = std::env::temp_dir().join(format!("cosmo-thesis-files-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // (folder, plan iterations, expansions, primitive seconds and runs: None for the
    // experiment file's own)
    type Budget = Option<(usize, usize, f64, usize)>;
    let folders: [(&str, Budget); 2] = [
        ("docs/results/thesis", None),
        ("docs/results/thesis/reduced", Some((60, 3, 5.0, 3))),
    ];
    for (folder, reduced) in folders {
        let dir = root.join(folder);
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json") && !n.ends_with(".checkpoint.json"))
            .collect();
        names.sort();
        assert!(!names.is_empty(), "{} holds no results", dir.display());
        for name in &names {
            let path = dir.join(name);
            let text = std::fs::read_to_string(&path).unwrap();
            let (r, sealed) = ExperimentResults::from_json(&text, name).unwrap();
            assert_eq!(sealed, Sealed::Yes, "{name}");
            let exp_file = root.join(format!("robots/experiments/{}.experiment", r.robot));
            let exp = parse_experiment(&std::fs::read_to_string(&exp_file).unwrap(), "e").unwrap();
            assert!(name.starts_with(&format!("{}-", r.robot)), "{name}");
            assert_eq!(r.experiment.seed, exp.seed, "{name}");
            let b = &r.experiment.budget;
            let (iterations, expansions, seconds, runs) = reduced.unwrap_or((
                exp.budget.plan_iterations,
                exp.budget.max_expansions,
                exp.budget.primitive_seconds,
                exp.runs,
            ));
            assert_eq!(b.plan_iterations, iterations, "{folder}/{name}");
            assert_eq!(b.max_expansions, expansions, "{folder}/{name}");
            assert_eq!(b.primitive_seconds, seconds, "{folder}/{name}");
            let gaits = cosmo::assets::shipped_gaits(&r.robot).unwrap().unwrap();
            assert_eq!(
                r.gaits,
                Some(gaits.fingerprint()),
                "{name}: not the shipped gaits"
            );
            assert_eq!(
                r.physics,
                Some(cosmo::learn::recorded_physics(&gaits, name).unwrap()),
                "{name}"
            );
            if name.ends_with("-healthy.json") {
                assert!(r.cases.is_empty(), "{name}");
                assert_eq!((r.experiment.runs, r.healthy.len()), (runs, runs), "{name}");
            }
            // One shard of several is checked whole when they are merged (`cosmo merge` will not
            // take it alone); a shard file is kept so the merge can be made from it.
            if r.shard.is_some_and(|s| s.count > 1) {
                continue;
            }
            let stem = name.trim_end_matches(".json");
            let (csv, svg) = (
                tmp.join(format!("{stem}.csv")),
                tmp.join(format!("{stem}.svg")),
            );
            let (csv, svg) = (csv.to_str().unwrap(), svg.to_str().unwrap());
            let again = tmp.join(name);
            let o = cosmo(&[
                "merge",
                path.to_str().unwrap(),
                "--out",
                again.to_str().unwrap(),
                "--csv",
                csv,
                "--svg",
                svg,
            ]);
            ok(&o);
            assert_eq!(std::fs::read_to_string(&again).unwrap(), text, "{name}");
            for (ext, made) in [("csv", csv), ("svg", svg)] {
                let beside = dir.join(format!("{stem}.{ext}"));
                if beside.exists() {
                    assert!(
                        std::fs::read(&beside).unwrap() == std::fs::read(made).unwrap(),
                        "{folder}/{stem}.{ext} is not what cosmo merge writes from {name}"
                    );
                }
            }
        }
    }
    std::fs::remove_dir_all(&tmp).ok();
}
