//! Hostile input through the CLI: one table of inputs a careless or hostile user gives (flags,
//! robot, map, experiment and gait files, encodings, paths), each with the exit status and the
//! message it must get (status 2 and a message naming what and where; never a panic, a hang or
//! a silent success). Edited plan files are tabled in tests/plan.rs, edited results files and
//! shards in tests/experiment.rs, output errors (closed pipe, full disk) in tests/cli.rs.
//!
//! Then the readers' fuzz bodies (`cosmo::fuzz`, the cargo-fuzz targets of fuzz/) run on
//! seeded mutations of every shipped file, so the test command fuzzes a little every time.

#![cfg(not(target_arch = "wasm32"))]

use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

struct Case {
    /// Arguments; `@NAME` is the file NAME of the case table's folder.
    args: &'static [&'static str],
    status: i32,
    /// The message must contain this (empty: anything).
    says: &'static str,
    /// ... and must not contain this (empty: no such check).
    not: &'static str,
}

const fn case(
    args: &'static [&'static str],
    status: i32,
    says: &'static str,
    not: &'static str,
) -> Case {
    Case {
        args,
        status,
        says,
        not,
    }
}

/// How long one case of the table may take before it counts as a hang (the slowest, a tiny
/// recovery of the cross, takes a few seconds in the test profile).
const HANG: std::time::Duration = std::time::Duration::from_secs(120);

/// Run `command` to its end and take its output, or kill it once `limit` has passed: a hang
/// fails its case instead of stalling the test command.
fn output_within(
    mut command: Command,
    limit: std::time::Duration,
) -> Result<std::process::Output, String> {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    // Each stream is read to its end on its own thread (a full pipe would block the child);
    // both end when the child exits.
    let (tx, rx) = std::sync::mpsc::channel();
    for (i, mut stream) in [
        Box::new(child.stdout.take().unwrap()) as Box<dyn Read + Send>,
        Box::new(child.stderr.take().unwrap()),
    ]
    .into_iter()
    .enumerate()
    {
        let tx = tx.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = stream.read_to_end(&mut bytes);
            let _ = tx.send((i, bytes));
        });
    }
    let deadline = std::time::Instant::now() + limit;
    let mut streams = [Vec::new(), Vec::new()];
    for _ in 0..2 {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        match rx.recv_timeout(left) {
            Ok((i, bytes)) => streams[i] = bytes,
            Err(_) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("still running after {} s: a hang", limit.as_secs()));
            }
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    let [stdout, stderr] = streams;
    Ok(std::process::Output {
        status,
        stdout,
        stderr,
    })
}

/// Files the table refers to, written into `dir`.
fn write_files(dir: &Path) {
    let cross = cosmo::robot::builtin("cross").unwrap().unwrap().to_text();
    let wave = cosmo::cpg::Gait::travelling_wave(
        &cosmo::robot::builtin("cross").unwrap().unwrap(),
        cosmo::cpg::Primitive::Forward,
    );
    let params: Vec<String> = wave.params().iter().map(|x| x.to_string()).collect();
    let gait = |robot: &str, extra: &str| {
        format!(
            r#"{{"robot":"{robot}",{extra}"primitives":{{"forward":{{"params":[{}]}}}}}}"#,
            params.join(",")
        )
    };
    let mut bad_utf8 = cross.clone().into_bytes();
    let second = bad_utf8.iter().position(|&b| b == b'\n').unwrap() + 1;
    bad_utf8.insert(second + 2, 0xff);
    let files: Vec<(&str, Vec<u8>)> = vec![
        ("bad-utf8.robot", bad_utf8),
        ("bom.robot", format!("\u{feff}{cross}").into_bytes()),
        ("dup-name.map", b"name a\nname b\nstart 10 10 0\ngoal 90 90\n".to_vec()),
        (
            "commas.map",
            b"name c\nstart 10,10,0\ngoal 90,10\nobstacle 45,0,55,0,55,70,45,70\n".to_vec(),
        ),
        (
            "blocked.map",
            b"name b\n\nstart 50 50\ngoal 90 90\nobstacle 40 40 60 40 60 60 40 60\n".to_vec(),
        ),
        (
            "bom.map",
            "\u{feff}name b\nstart 10 10 0\ngoal 90 90\n".as_bytes().to_vec(),
        ),
        (
            "dup-robot.experiment",
            b"name x\nrobot cross\nrobot dog\ncase a 0:fix\n".to_vec(),
        ),
        (
            "dup-name.experiment",
            b"name x\nrobot cross\nname y\ncase a 0:fix\n".to_vec(),
        ),
        (
            "dup-runs.experiment",
            b"runs 2\nrobot cross\nruns 3\ncase a 0:fix\n".to_vec(),
        ),
        (
            "unknown-robot.experiment",
            b"name x\n\nrobot nosuch\ncase a 0:fix\n".to_vec(),
        ),
        (
            "empty-failure.experiment",
            b"name x\nrobot cross\ncase bad ,\n".to_vec(),
        ),
        (
            "passwd.experiment",
            b"robot ../../../../etc/passwd\ncase a 0:fix\n".to_vec(),
        ),
        (
            "absolute.experiment",
            b"robot /etc/passwd\ncase a 0:fix\n".to_vec(),
        ),
        // A byte-order mark is read past: the error is the case's, on its line.
        (
            "bom.experiment",
            "\u{feff}name x\nrobot cross\ncase a 99:fix\n".as_bytes().to_vec(),
        ),
        ("snake-gait.json", gait("snake", "").into_bytes()),
        ("unnamed-gait.json", gait("", "").into_bytes()),
        ("extra-gait.json", gait("cross", r#""surprise":1,"#).into_bytes()),
        (
            "seconds-gait.json",
            gait(
                "cross",
                r#""learning":{"optimizer":"pso","settings":{},"iterations":1,"seed":0,"seconds":-1,"dt_s":0.005,"solver_iterations":12},"#,
            )
            .into_bytes(),
        ),
        (
            "failures-gait.json",
            gait("cross", r#""failures":"12:fix","#).into_bytes(),
        ),
        (
            "short-gait.json",
            br#"{"robot":"cross","primitives":{"forward":{"params":[0.1,0.5,0,0]}}}"#.to_vec(),
        ),
        (
            "huge-number-gait.json",
            br#"{"robot":"cross","primitives":{"forward":{"params":[1e999]}}}"#.to_vec(),
        ),
        (
            "no-primitive-gait.json",
            br#"{"robot":"cross","primitives":{}}"#.to_vec(),
        ),
        (
            "bom-gait.json",
            format!("\u{feff}{}", gait("cross", "")).into_bytes(),
        ),
    ];
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    plan_files(dir);
}

/// A small plan of the cross and copies of it edited by hand: the legacy physics fields, the
/// failures, the tree, the path (`plan-NAME.json`; `plan.json` as written).
fn plan_files(dir: &Path) {
    let plan = dir.join("plan.json");
    write_plan(&plan);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert!(written["vertices"].as_array().unwrap().len() >= 3);
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 14] = [
        ("dt-0", |p| p["dt_s"] = 0.into()),
        ("dt-negative", |p| p["dt_s"] = (-1).into()),
        ("dt-tiny", |p| p["dt_s"] = 1e-9.into()),
        ("dt-1e-300", |p| p["dt_s"] = 1e-300.into()),
        // In range, but not the step the plan's physics records.
        ("dt-0.05", |p| p["dt_s"] = 0.05.into()),
        ("iterations-0", |p| p["solver_iterations"] = 0.into()),
        ("iterations-million", |p| {
            p["solver_iterations"] = 1_000_000.into()
        }),
        ("iterations-u64", |p| {
            p["solver_iterations"] = u64::MAX.into()
        }),
        // Another valid failure set: nothing but the digest can tell.
        ("failures", |p| p["failures"] = "3:fix".into()),
        ("parent-forward", |p| p["vertices"][1]["parent"] = 2.into()),
        ("null-primitive", |p| {
            p["vertices"][2]["primitive"] = serde_json::Value::Null
        }),
        ("path-negative", |p| {
            p["path"] = path_to(serde_json::json!(-1))
        }),
        ("path-fraction", |p| {
            p["path"] = path_to(serde_json::json!(1.5))
        }),
        ("path-string", |p| {
            p["path"] = path_to(serde_json::json!("x"))
        }),
    ];
    for (name, edit) in edits {
        let mut p = written.clone();
        edit(&mut p);
        std::fs::write(dir.join(format!("plan-{name}.json")), p.to_string()).unwrap();
    }
}

/// A small plan of the cross (3 iterations of 2 expansions of 1 s primitives) into `path`.
fn write_plan(path: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args([
            "plan",
            "cross",
            "--iterations",
            "3",
            "--max-expansions",
            "2",
        ])
        .args(["--seconds", "1", "--out"])
        .arg(path)
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A plan's path to the root, with `vertex` as given.
fn path_to(vertex: serde_json::Value) -> serde_json::Value {
    serde_json::json!({"goal": [0.0, 0.0], "vertex": vertex, "end": [0.0, 0.0], "distance": 0.0,
                       "primitives": [], "vertices": [0]})
}

/// Every case of the hostile-input issue that is not an edited plan or results file: flags
/// out of range, files malformed, repeated, mis-encoded or reaching out of their folder. Each
/// exits with its status and says what is wrong (and where), before any work starts.
#[test]
fn every_hostile_input_is_refused_with_a_clear_message() {
    let cases = [
        // Physics flags: a huge length unit or a NaN contact distance panicked inside the
        // collision library; a step of 1e-9 s never ended.
        case(&["simulate", "cross", "--length-unit=1e300"], 2, "length_unit_m", ""),
        case(&["simulate", "cross", "--length-unit=1e-300"], 2, "length_unit_m", ""),
        case(&["simulate", "cross", "--contact-prediction=nan"], 2, "contact_prediction_m", ""),
        case(&["simulate", "cross", "--contact-prediction=-1"], 2, "contact_prediction_m", ""),
        case(&["simulate", "cross", "--contact-prediction=inf"], 2, "contact_prediction_m", ""),
        case(&["simulate", "cross", "--dt=1e-9"], 2, "dt_s", ""),
        case(&["simulate", "cross", "--dt", "-0.01"], 2, "dt_s = -0.01", "'-- -"),
        case(
            &["simulate", "cross", "--stabilization-iterations=1000000"],
            2,
            "stabilization_iterations",
            "",
        ),
        case(&["simulate", "cross", "--solver-iterations=0"], 2, "solver_iterations", ""),
        case(&["simulate", "cross", "--pgs-iterations=1000"], 2, "pgs_iterations", ""),
        // Negative values reach the range check (clap's "use '-- -1'" hint was wrong).
        case(&["simulate", "cross", "--seconds", "-1"], 2, "seconds = -1", "'-- -1'"),
        // Learning's seconds: nan and inf wrote "seconds": null, the others scored every
        // evaluation the worst, all with exit 0.
        case(&["learn", "cross", "--seconds", "nan"], 2, "seconds", ""),
        case(&["learn", "cross", "--seconds", "inf"], 2, "seconds", ""),
        case(&["learn", "cross", "--seconds", "-5"], 2, "seconds = -5", "'-- -5'"),
        case(&["learn", "cross", "--seconds", "0"], 2, "seconds", ""),
        case(&["learn", "cross", "--seconds", "1e12"], 2, "seconds", ""),
        // The core's limits (crate::limits), the same in node (node/test) and the browser.
        case(&["learn", "cross", "--iterations", "200000"], 2, "iterations = 200000 is out of range: expected 1 to 100 000", ""),
        case(&["learn", "cross", "--particles", "0"], 2, "particles = 0 is out of range: expected 1 to 10 000", ""),
        case(&["learn", "cross", "--max-hinge-separation-mm", "20"], 2, "max_hinge_separation_mm = 20 is out of range", ""),
        case(&["plan", "cross", "--iterations", "0"], 2, "iterations = 0 is out of range: expected 1 to 100 000", ""),
        case(&["plan", "cross", "--seconds", "0"], 2, "primitive_seconds = 0 is out of range: expected more than 0 and at most 600 s", ""),
        case(&["recover", "cross", "--fail", "0:fix", "--particles", "20000"], 2, "particles = 20000 is out of range", ""),
        case(&["recover", "cross", "--fail", "0:fix", "--margin", "nan"], 2, "margin_percent = NaN is out of range", ""),
        case(&["recover", "cross", "--fail", "0:fix", "--max-expansions", "101"], 2, "max_expansions = 101 is out of range", ""),
        case(&["experiment", "robots/experiments/tiny.experiment", "--runs", "20000"], 2, "--runs = 20000 is out of range: expected 1 to 10 000", ""),
        case(&["experiment", "robots/experiments/tiny.experiment", "--rounds", "1000"], 2, "--rounds = 1000 is out of range", ""),
        case(&["experiment", "robots/experiments/tiny.experiment", "--primitive-seconds", "0.05"], 0, "", ""),
        case(&["experiment", "robots/experiments/tiny.experiment", "--shard", "3/200000"], 2, "--shard '3/200000'", ""),
        case(&["simulate", "cross", "--seconds", "1", "--fail", "0:fix", "--fail-at", "2"], 2, "--fail-at 2: after the end", ""),
        case(&["bench", "cross", "--repeats", "0"], 2, "--repeats 0: expected at least 1", ""),
        // Two bad flags: the physics is checked first, and names its flag.
        case(&["bench", "cross", "--repeats", "0", "--dt", "1e-9"], 2, "--dt: simulation parameter dt_s = 0.000000001 is out of range", ""),
        case(&["simulate", "cross", "--servo-gains", "-1,1"], 2, "--servo-gains: simulation parameter servo.stiffness_nm_per_rad = -1", ""),
        case(&["plan", "cross", "--pgs-iterations", "0"], 2, "--pgs-iterations: simulation parameter pgs_iterations = 0", ""),
        case(&["optimize-bench", "--dim", "0"], 2, "--dim 0", ""),
        case(&["failures", "lizard", "--max-broken", "16", "--list"], 2, "more than 1000000 to list", ""),
        // Threads beyond the OS's, iterations without a cap, allocations of terabytes.
        case(&["learn", "cross", "--threads", "100000"], 2, "--threads 100000", ""),
        case(&["plan", "cross", "--threads", "100000"], 2, "--threads 100000", ""),
        case(
            &["experiment", "robots/experiments/tiny.experiment", "--threads", "100000"],
            2,
            "--threads 100000",
            "",
        ),
        case(
            &["plan-diff", "open", "--iterations", "1000000000"],
            2,
            "iterations = 1000000000 is out of range: expected 1 to 100 000",
            "",
        ),
        case(&["optimize-bench", "--dim", "1000000"], 2, "--dim 1000000", ""),
        case(&["optimize-bench", "--evaluations", "0"], 2, "--evaluations 0", "-inf"),
        // Messages that named the wrong thing.
        case(
            &["plan", "cross", "--max-expansions", "0"],
            2,
            "max_expansions = 0",
            "iterations / max_expansions",
        ),
        case(
            &["failures", "lizard", "--max-broken", "1000"],
            2,
            "--max-broken/--kinds: at most 1000 broken",
            "expected MODULE:KIND",
        ),
        case(&["simulate", "cross", "--fail", ","], 2, "fail", ""),
        // Inputs without end, and encodings.
        case(&["check", "/dev/zero"], 2, "larger than 256 MiB", ""),
        case(&["check", "@bad-utf8.robot"], 2, "bad-utf8.robot:2:3: robot file is not UTF-8", ""),
        case(&["check", "@bom.robot"], 0, "", ""),
        // Maps: a repeated statement, commas between coordinates, a start in an obstacle.
        case(&["plan-diff", "@dup-name.map"], 2, "dup-name.map:2: name is given twice (first on line 1)", ""),
        case(&["plan-diff", "@commas.map"], 0, "", ""),
        case(&["plan-diff", "@blocked.map"], 2, "blocked.map:3: the robot does not fit at the start", ""),
        case(&["plan-diff", "@bom.map", "--iterations", "20"], 0, "", ""),
        // Experiments: repeated statements (the last one won), an unknown robot (no line), an
        // empty failure item (a "broken" case with no failures), a path out of the folder
        // (which read the file and echoed its first line).
        case(&["experiment", "@dup-robot.experiment"], 2, "dup-robot.experiment:3: robot is given twice (first on line 2)", ""),
        case(&["experiment", "@dup-name.experiment"], 2, "dup-name.experiment:3: name is given twice", ""),
        case(&["experiment", "@dup-runs.experiment"], 2, "dup-runs.experiment:3: runs is given twice", ""),
        case(&["experiment", "@unknown-robot.experiment"], 2, "unknown-robot.experiment:3: robot 'nosuch'", ""),
        case(&["experiment", "@empty-failure.experiment"], 2, "empty-failure.experiment:3: case bad", ""),
        case(&["experiment", "@passwd.experiment"], 2, "no absolute path, no '..'", "root:"),
        case(&["experiment", "@absolute.experiment"], 2, "no absolute path, no '..'", "root:"),
        case(&["experiment", "@bom.experiment"], 2, "bom.experiment:3: case a", "unknown statement"),
        // Gait files: another robot's (or none named) ran on the cross; fields are checked.
        case(&["simulate", "cross", "--gait", "@snake-gait.json"], 2, "snake-gait.json: robot: 'snake', but the gaits are to drive the robot 'cross'", ""),
        case(&["simulate", "cross", "--gait", "@unnamed-gait.json"], 2, "unnamed-gait.json: robot: empty", ""),
        case(&["simulate", "cross", "--gait", "@extra-gait.json"], 2, "extra-gait.json: surprise: unknown field", ""),
        case(&["simulate", "cross", "--gait", "@seconds-gait.json"], 2, "seconds-gait.json: learning.seconds: -1", ""),
        case(&["simulate", "cross", "--gait", "@failures-gait.json"], 2, "failures-gait.json: failures: failure names module 12", ""),
        case(&["simulate", "cross", "--gait", "@huge-number-gait.json"], 2, "huge-number-gait.json: primitives.forward.params[0]: number out of range", ""),
        case(&["simulate", "cross", "--gait", "@no-primitive-gait.json"], 2, "no-primitive-gait.json: primitives: no primitive", ""),
        case(&["simulate", "cross", "--gait", "@bom-gait.json", "--seconds", "0.1"], 0, "", ""),
        // A warm start of the wrong length named no file.
        case(&["learn", "cross", "--warm-start", "@short-gait.json"], 2, "short-gait.json: primitives.forward.params: gait has 4 parameters but the robot's 9 modules need 36", ""),
        // Every module broken was "healthy enough" against a threshold of 0 %.
        case(
            &["recover", "cross", "--fail", "0:fix,1:fix,2:fix,3:fix,4:fix,5:fix,6:fix,7:fix,8:fix",
              "--iterations", "2", "--learn-iterations", "1", "--particles", "2",
              "--seconds", "0.5", "--healthy-runs", "1", "--rounds", "1"],
            2,
            "--fail: every module of the cross is broken (9 of 9): a recovery needs at least one healthy module",
            "threshold",
        ),
        case(&["recover", "cross", "--fail", "9:fix"], 2, "--fail: failure names module 9, but the robot has modules 0 to 8", ""),
        // Plan files edited by hand, replayed to the root (vertex 0), which simulates nothing:
        // every field is checked all the same. The legacy step and solver iterations repeat
        // the physics' and are checked against it; a valid edit is caught by the digest.
        case(&["replay", "@plan.json", "--goal", "0,0"], 0, "", ""),
        case(&["replay", "@plan-dt-0.json", "--goal", "0,0"], 2, "plan-dt-0.json: dt_s: 0: expected a step in [0.0001, 0.05] s", ""),
        case(&["replay", "@plan-dt-negative.json", "--goal", "0,0"], 2, "plan-dt-negative.json: dt_s: -1: expected a step", ""),
        case(&["replay", "@plan-dt-tiny.json", "--goal", "0,0"], 2, "plan-dt-tiny.json: dt_s: 1e-9: expected a step", ""),
        case(&["replay", "@plan-dt-1e-300.json", "--goal", "0,0"], 2, "plan-dt-1e-300.json: dt_s: 1e-300: expected a step", ""),
        case(&["replay", "@plan-dt-0.05.json", "--goal", "0,0"], 2, "plan-dt-0.05.json: dt_s: 0.05: but the plan's physics.dt_s is 0.005", ""),
        case(&["replay", "@plan-iterations-0.json", "--goal", "0,0"], 2, "plan-iterations-0.json: solver_iterations: 0: expected 1 to 100 iterations", ""),
        case(&["replay", "@plan-iterations-million.json", "--goal", "0,0"], 2, "plan-iterations-million.json: solver_iterations: 1000000: expected 1 to 100", ""),
        case(&["replay", "@plan-iterations-u64.json", "--goal", "0,0"], 2, "plan-iterations-u64.json: solver_iterations: 18446744073709551615: expected 1 to 100", ""),
        case(&["replay", "@plan-failures.json", "--goal", "0,0"], 2, "plan-failures.json: digest: ", ""),
        case(&["replay", "@plan-parent-forward.json", "--goal", "0,0"], 2, "plan-parent-forward.json: vertices[1].parent: 2: expected a vertex before 1", ""),
        case(&["replay", "@plan-null-primitive.json", "--goal", "0,0"], 2, "plan-null-primitive.json: vertices[2].primitive: missing", ""),
        case(&["replay", "@plan-path-negative.json"], 2, "plan-path-negative.json: path.vertex: invalid value: integer `-1`", "no path"),
        case(&["replay", "@plan-path-fraction.json"], 2, "plan-path-fraction.json: path.vertex: invalid type: floating point `1.5`", "no path"),
        case(&["replay", "@plan-path-string.json"], 2, "plan-path-string.json: path.vertex: invalid type: string", "no path"),
    ];
    let dir = std::env::temp_dir().join(format!("cosmo-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_files(&dir);
    let mut failed = Vec::new();
    for c in &cases {
        let args: Vec<String> = c
            .args
            .iter()
            .map(|a| match a.strip_prefix('@') {
                Some(f) => dir.join(f).to_string_lossy().into_owned(),
                None => a.to_string(),
            })
            .collect();
        let mut command = Command::new(env!("CARGO_BIN_EXE_cosmo"));
        command.args(&args).current_dir(ROOT);
        let out = match output_within(command, HANG) {
            Ok(out) => out,
            Err(hung) => {
                failed.push(format!("{:?}: {hung}", c.args));
                continue;
            }
        };
        let err = String::from_utf8_lossy(&out.stderr);
        let ok = out.status.code() == Some(c.status)
            && err.contains(c.says)
            && (c.not.is_empty() || !err.contains(c.not))
            && !err.contains("panicked");
        if !ok {
            failed.push(format!(
                "{:?}: status {:?}, expected {} with '{}': {err}",
                c.args,
                out.status.code(),
                c.status,
                c.says
            ));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// One mutation of `seed`: bytes flipped, inserted, deleted or repeated, lines repeated or
/// cut, numbers swapped for extremes (NaN, huge, negative, zero, wrong types).
fn mutate(seed: &[u8], rng: &mut impl Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let n = b.len().max(1);
        let at = rng.random_range(0..n);
        match rng.random_range(0..7) {
            0 if !b.is_empty() => b[at] ^= 1 << rng.random_range(0..8),
            1 => b.insert(at.min(b.len()), rng.random()),
            2 if !b.is_empty() => {
                let end = (at + rng.random_range(1..64)).min(b.len());
                b.drain(at..end);
            }
            3 if !b.is_empty() => {
                let end = (at + rng.random_range(1..256)).min(b.len());
                let piece = b[at..end].to_vec();
                b.splice(at..at, piece);
            }
            4 => b.truncate(at),
            _ => {
                // A number (a run of digits) replaced by an extreme or a wrong type.
                const EXTREMES: [&str; 12] = [
                    "NaN",
                    "1e308",
                    "1e999",
                    "-1",
                    "0",
                    "1e-300",
                    "18446744073709551616",
                    "-0",
                    "\"x\"",
                    "null",
                    "[]",
                    "4294967296",
                ];
                let digits: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii_digit()).collect();
                if let Some(&start) = digits.get(rng.random_range(0..digits.len().max(1))) {
                    let end = (start..b.len())
                        .find(|&i| !(b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e'))
                        .unwrap_or(b.len());
                    let with = EXTREMES[rng.random_range(0..EXTREMES.len())].as_bytes();
                    b.splice(start..end, with.iter().copied());
                }
            }
        }
    }
    b
}

fn files(folder: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

/// The fuzz targets' bodies on seeded mutations of every shipped robot, map, experiment, gait
/// file and results file, and of a small plan: no reader panics, and what one accepts writes
/// and reads back (`cosmo::fuzz`). A panic names the target, the seed file and the mutation's
/// index; its bytes are written beside the test's temporary files.
#[test]
fn readers_hold_on_seeded_mutations_of_the_shipped_files() {
    let dir = std::env::temp_dir().join(format!("cosmo-mutations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.json");
    write_plan(&plan);
    type Target = fn(&[u8]) -> bool;
    let targets: [(&str, Target, Vec<PathBuf>, usize); 6] = [
        ("robot", cosmo::fuzz::robot, files("robots", "robot"), 400),
        ("map", cosmo::fuzz::map, files("maps", "map"), 400),
        (
            "experiment",
            cosmo::fuzz::experiment,
            files("robots/experiments", "experiment"),
            400,
        ),
        (
            "gait_file",
            cosmo::fuzz::gait_file,
            files("robots/gaits", "json"),
            150,
        ),
        (
            "results",
            cosmo::fuzz::results,
            files("docs/results", "json"),
            40,
        ),
        ("plan_file", cosmo::fuzz::plan_file, vec![plan.clone()], 150),
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2016);
    let mut inputs = 0;
    for (name, target, seeds, per_seed) in targets {
        assert!(!seeds.is_empty(), "{name}: no seed files");
        for seed in &seeds {
            let bytes = std::fs::read(seed).unwrap();
            // The file itself: what the project ships, its readers accept.
            assert!(
                target(&bytes),
                "{name}: the shipped file {} is refused by its reader",
                seed.display()
            );
            for i in 0..per_seed {
                let m = mutate(&bytes, &mut rng);
                let held = std::panic::catch_unwind(|| target(&m));
                if held.is_err() {
                    let keep = dir.join(format!("{name}-{i}.bin"));
                    std::fs::write(&keep, &m).unwrap();
                    panic!(
                        "{name}: mutation {i} of {} broke the reader (input kept in {})",
                        seed.display(),
                        keep.display()
                    );
                }
                inputs += 1;
            }
        }
    }
    assert!(inputs > 5000, "{inputs} inputs");
    std::fs::remove_dir_all(&dir).ok();
}
