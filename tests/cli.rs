//! The `cosmo` binary: exit codes, error format, JSON output.

#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

use cosmo::sim::SimParams;

fn cosmo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn check_prints_a_summary() {
    let out = cosmo(&["check", "cross", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["name"], "cross");
    assert_eq!(v["modules"], 9);
    assert_eq!(v["docks"], 8);
    assert_eq!(v["bodies"], 10);
}

#[test]
fn check_reports_file_and_line_and_exits_2() {
    let dir = std::env::temp_dir().join(format!("cosmo-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.robot");
    std::fs::write(
        &path,
        "name bad\nmodule a 0 0 pitch-y\nmodule b 0 0 pitch-x\n",
    )
    .unwrap();
    let out = cosmo(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err.trim(),
        format!(
            "{}:3: two modules in cell (0, 0, 0): 'a' (line 2) is already there",
            path.display()
        )
    );
    let out = cosmo(&["check", "no/such/file.robot"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn simulate_json_has_the_documented_fields() {
    let out = cosmo(&[
        "simulate",
        "cross",
        "--seconds",
        "2",
        "--fail",
        "3:fix",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["steps"], (2.0 / SimParams::default().dt_s).round() as u64);
    assert_eq!(v["diverged"], false);
    assert_eq!(v["failures"], "3:fix");
    assert_eq!(v["displacement"].as_array().unwrap().len(), 2);
    assert_eq!(v["position"].as_array().unwrap().len(), 2);
}

#[test]
fn simulate_rejects_bad_failures_and_gaits_clearly() {
    let out = cosmo(&["simulate", "cross", "--fail", "12:fix"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("module 12") && err.contains("0 to 8"), "{err}");

    let dir = std::env::temp_dir().join(format!("cosmo-cli-gait-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gait = dir.join("g.json");
    std::fs::write(
        &gait,
        r#"{"robot":"cross","primitives":{"forward":{"params":[0.1]}}}"#,
    )
    .unwrap();
    let out = cosmo(&["simulate", "cross", "--gait", gait.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("g.json: primitives.forward.params: 1 numbers, expected 4 per module"),
        "{err}"
    );
    // A gait of the cross's length but another robot's (or none named) does not drive it.
    let wave = cosmo::cpg::Gait::travelling_wave(
        &cosmo::robot::builtin("cross").unwrap().unwrap(),
        cosmo::cpg::Primitive::Forward,
    );
    let params: Vec<String> = wave.params().iter().map(|x| x.to_string()).collect();
    let file = |robot: &str| {
        std::fs::write(
            &gait,
            format!(
                r#"{{"robot":"{robot}","primitives":{{"forward":{{"params":[{}]}}}}}}"#,
                params.join(",")
            ),
        )
        .unwrap();
    };
    file("cross");
    let out = cosmo(&[
        "simulate",
        "cross",
        "--gait",
        gait.to_str().unwrap(),
        "--primitive",
        "left",
    ]);
    assert!(String::from_utf8(out.stderr)
        .unwrap()
        .contains("no 'left' primitive"));
    for (other, expected) in [
        (
            "snake",
            "robot: 'snake', but the gaits are to drive the robot 'cross'",
        ),
        ("", "robot: empty"),
    ] {
        file(other);
        let out = cosmo(&["simulate", "cross", "--gait", gait.to_str().unwrap()]);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expected), "{err}");
    }
}

#[test]
fn a_gait_file_drives_the_simulation() {
    // The shipped cross gaits, left: the report plays the file's gait, and its progress is the
    // fitness the file records for it (15 s at the physics it was learned with, the default),
    // not the default wave's.
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/gaits/cross.json");
    let gaits: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let left = &gaits["primitives"]["left"];
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["simulate", "cross", "--primitive", "left", "--json"];
        args.extend(extra);
        let out = cosmo(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let with = run(&["--gait", file]);
    assert_eq!(with["default_gait"], false);
    assert_eq!(with["gait"], left["params"]);
    assert_eq!(
        with["progress"].as_f64().unwrap().to_bits(),
        left["fitness"].as_f64().unwrap().to_bits(),
        "the recorded fitness, bit for bit"
    );
    let without = run(&[]);
    assert_eq!(without["default_gait"], true);
    assert_ne!(without["progress"], with["progress"]);
    assert_ne!(without["gait"], with["gait"]);
}

#[test]
fn failures_counts_lists_and_samples_the_failure_space() {
    let v: serde_json::Value = serde_json::from_slice(
        &cosmo(&["failures", "cross", "--max-broken", "4", "--json"]).stdout,
    )
    .unwrap();
    assert_eq!(v["count"], "2851");
    assert_eq!(v["count_by_broken"][4], "2016");
    let list = cosmo(&[
        "failures",
        "snake",
        "--max-broken",
        "2",
        "--kinds",
        "fix",
        "--list",
    ]);
    let text = String::from_utf8_lossy(&list.stdout).to_string();
    let lines: Vec<&str> = text.lines().collect();
    // 6 modules: 1 + 6 + 15 states.
    assert_eq!(lines.len(), 22);
    assert_eq!(lines[0], "0\thealthy");
    assert_eq!(lines[7], "7\t0:fix,1:fix");
    let sample = |seed: &str| cosmo(&["failures", "dog", "--sample", "5", "--seed", seed]).stdout;
    assert_eq!(sample("1"), sample("1"));
    assert_ne!(sample("1"), sample("2"));
    assert_eq!(String::from_utf8_lossy(&sample("1")).lines().count(), 5);
    let bad = cosmo(&["failures", "snake", "--max-broken", "7"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("the robot has 6"));
}

#[test]
fn detach_writes_a_valid_robot_and_says_what_happened_to_each_module() {
    let out = std::env::temp_dir().join(format!("cosmo-detach-{}.robot", std::process::id()));
    let o = cosmo(&[
        "detach",
        "cross",
        "--fail",
        "0:fix,8:free",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["modules"], 7);
    assert_eq!(v["fates"][0]["fate"], "substituted");
    assert_eq!(v["fates"][8]["fate"], "detached");
    let moved = v["fates"][0]["by"].as_u64().unwrap() as usize;
    assert_eq!(v["fates"][moved]["fate"], "moved");
    let check = cosmo(&["check", out.to_str().unwrap(), "--json"]);
    assert!(check.status.success());
    let c: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    assert_eq!(c["modules"], 7);
    std::fs::remove_file(&out).ok();
}

#[test]
fn recover_reports_every_step_with_progress_on_stderr() {
    let o = cosmo(&[
        "recover",
        "snake",
        "--fail",
        "0:free",
        "--threshold",
        "100",
        "--iterations",
        "2",
        "--learn-iterations",
        "1",
        "--particles",
        "2",
        "--rounds",
        "1",
        "--seconds",
        "1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "not_recovered");
    assert_eq!(v["threshold_percent"], 100.0);
    let steps: Vec<&str> = v["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["step"].as_str().unwrap())
        .collect();
    assert_eq!(
        steps,
        ["plan", "relearn", "plan", "detach", "plan", "relearn", "plan"]
    );
    assert_eq!(v["robot"]["modules"].as_array().unwrap().len(), 5);
    assert!(String::from_utf8_lossy(&o.stderr).contains("re-learning"));
    let bad = cosmo(&["recover", "snake", "--fail", "0:free", "--threshold", "120"]);
    assert_eq!(bad.status.code(), Some(2));

    // The JSON is the recovery file: run again from its inputs alone, the same report.
    assert_eq!(v["inputs"]["options"]["failures"], "0:free");
    let dir = std::env::temp_dir().join(format!("cosmo-cli-recover-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("recovery.json");
    std::fs::write(&file, &o.stdout).unwrap();
    let again = cosmo(&["recover", "--rerun", file.to_str().unwrap(), "--json"]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    assert!(err.contains("the same report bit for bit"), "{err}");
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(w["steps"], v["steps"]);
    assert_eq!(w["inputs"], v["inputs"]);
    // A report edited out of agreement with its own steps is refused at its path; one edited
    // consistently is read, run again, and found to differ.
    let mut edited = v.clone();
    edited["steps"][0]["coverage_percent"] = serde_json::json!(42.0);
    std::fs::write(&file, edited.to_string()).unwrap();
    let refused = cosmo(&["recover", "--rerun", file.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("initial_coverage_percent"));
    edited["initial_coverage_percent"] = serde_json::json!(42.0);
    edited["best_before_detaching_percent"] = serde_json::json!(42.0);
    std::fs::write(&file, edited.to_string()).unwrap();
    let differs = cosmo(&["recover", "--rerun", file.to_str().unwrap()]);
    assert!(!differs.status.success());
    let err = String::from_utf8_lossy(&differs.stderr);
    assert!(
        err.contains("differs from the file's at best_before_detaching_percent"),
        "{err}"
    );
    // The inputs must still make a recovery.
    let mut unknown = v.clone();
    unknown["inputs"]["options"]["particels"] = serde_json::json!(3);
    std::fs::write(&file, unknown.to_string()).unwrap();
    let refused = cosmo(&["recover", "--rerun", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("inputs.options") && err.contains("particels"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_writes_a_mujoco_model_or_says_why_not() {
    let dir = std::env::temp_dir().join(format!("cosmo-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cross.xml");
    let o = cosmo(&[
        "export",
        "cross",
        "--mjcf",
        "--dt",
        "0.01",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let xml = std::fs::read_to_string(&path).unwrap();
    assert!(xml.starts_with("<mujoco model=\"cross\">"), "{xml}");
    assert_eq!(xml.matches("<body ").count(), 10);
    assert_eq!(xml.matches("<position ").count(), 9);
    assert!(xml.contains("timestep=\"0.01\""));
    let o = cosmo(&["export", "snake", "--mjcf"]);
    assert!(o.status.success());
    let xml = String::from_utf8_lossy(&o.stdout);
    assert_eq!(xml.matches("<position ").count(), 6);
    // A loop of hinges (a 2×2 square) has no MJCF body tree: exit 2 and the reason.
    let square = dir.join("square.robot");
    std::fs::write(
        &square,
        "name square\nmodule a 0 0 pitch-y\nmodule b 1 0 pitch-y\nmodule c 0 1 pitch-y\nmodule d 1 1 pitch-y\n",
    )
    .unwrap();
    let o = cosmo(&["export", square.to_str().unwrap(), "--mjcf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("do not form a tree"));
    // No format: a usage error.
    assert_eq!(cosmo(&["export", "cross"]).status.code(), Some(2));
}

/// Output errors: a closed pipe ends quietly with status 0, a full disk is a message and status
/// 1 (never a panic), and an output file that cannot be written whole is not left behind.
#[test]
fn a_closed_pipe_is_quiet_and_a_full_disk_is_an_error() {
    use std::io::Read;
    use std::process::Stdio;
    // The reader takes a few bytes of a long listing and closes the pipe.
    let mut child = Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(["failures", "lizard", "--list"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_cosmo"))
            .args(["check", "cross"])
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("cannot write the output") && !err.contains("panicked"),
            "{err}"
        );
    }
    // An output into a folder that does not exist: an error, and no file.
    let dir = std::env::temp_dir().join(format!("cosmo-out-{}", std::process::id()));
    let target = dir.join("missing").join("x.xml");
    let out = cosmo(&[
        "export",
        "cross",
        "--mjcf",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!target.exists());
    // Written whole, with no temporary file left beside it.
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("x.xml");
    let out = cosmo(&[
        "export",
        "cross",
        "--mjcf",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names, ["x.xml"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// Run `cosmo ARGS` and read its standard output as JSON (it must succeed).
fn json_of(args: &[&str]) -> serde_json::Value {
    let out = cosmo(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Every physics flag reaches the physics: each one given sets its field in the physics a plan
/// records (the file the replay, recovery and experiment read back), and the flags that change
/// the cross's motion change its trajectory. (Measured: `--length-unit`, `--contact-recycling`
/// and `--contact-hz` leave the shipped robots' 15 s runs bit for bit as they are: their
/// modules never touch each other, and rapier's length unit and contact recycling change none
/// of their contacts; so for those the recorded physics is what is checked.)
#[test]
fn every_physics_flag_reaches_the_physics() {
    // One second of the cross with `flags`: the simulate report.
    let simulated = |flags: &[&str]| {
        let mut args = vec!["simulate", "cross", "--seconds", "1", "--json"];
        args.extend(flags);
        json_of(&args)
    };
    let hash = |flags: &[&str]| simulated(flags)["trajectory_hash"].clone();
    let base = hash(&[]);
    let flags: [(&str, &str, &str, bool); 11] = [
        ("--dt", "0.004", "dt_s", true),
        ("--solver-iterations", "8", "solver_iterations", true),
        ("--pgs-iterations", "2", "pgs_iterations", true),
        (
            "--stabilization-iterations",
            "2",
            "stabilization_iterations",
            true,
        ),
        ("--warmstart-joints", "true", "warmstart_joints", true),
        ("--contact-prediction", "0.02", "contact_prediction_m", true),
        (
            "--ground-contact-hz",
            "40",
            "ground_contact_natural_frequency_hz",
            true,
        ),
        ("--servo-gains", "20,0.5", "servo", true),
        ("--length-unit", "0.5", "length_unit_m", false),
        ("--contact-recycling", "false", "contact_recycling", false),
        ("--contact-hz", "20", "contact_natural_frequency_hz", false),
    ];
    let dir = std::env::temp_dir().join(format!("cosmo-cli-flags-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("p.json");
    let out = out.to_str().unwrap();
    for (flag, value, field, moves) in flags {
        let given = format!("{flag}={value}");
        if moves {
            assert_ne!(hash(&[&given]), base, "{flag} changed nothing");
        }
        let plan = json_of(&[
            "plan",
            "cross",
            "--iterations",
            "1",
            "--max-expansions",
            "1",
            "--seconds",
            "0.2",
            &given,
            "--out",
            out,
            "--json",
        ]);
        let recorded = &plan["physics"][field];
        let expected: serde_json::Value = match field {
            "servo" => serde_json::json!([20.0, 0.5]),
            _ => serde_json::from_str(value).unwrap(),
        };
        let got = match field {
            "servo" => serde_json::json!([
                recorded["stiffness_nm_per_rad"],
                recorded["damping_nms_per_rad"]
            ]),
            _ => recorded.clone(),
        };
        let same = match (got.as_f64(), expected.as_f64()) {
            (Some(a), Some(b)) => a == b,
            _ => got == expected,
        };
        assert!(
            same,
            "{flag}: the plan's physics.{field} is {got}, not {expected}"
        );
        assert_ne!(
            serde_json::to_value(SimParams::default()).unwrap()[field],
            plan["physics"][field],
            "{flag}: {value} is the default, so this checks nothing"
        );
        assert_eq!(
            json_of(&["replay", out, "--goal", "1,1", "--json"])["same_state"],
            true,
            "{flag}"
        );
    }
    // --penetration measures the ground penetration, which is otherwise not tracked.
    let accuracy = |flags: &[&str]| {
        simulated(flags)["accuracy"]["max_penetration_m"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(accuracy(&[]), 0.0);
    let p = accuracy(&["--penetration"]);
    assert!(p > 0.0 && p < 0.01, "{p} m");
    std::fs::remove_dir_all(&dir).ok();
}

/// The physics flags of recover and experiment are recorded in what they write, so a rerun is
/// at the same physics.
#[test]
fn recover_and_experiment_record_their_physics_flags() {
    let rec = json_of(&[
        "recover",
        "snake",
        "--fail",
        "2:fix",
        "--threshold",
        "99",
        "--iterations",
        "1",
        "--seconds",
        "0.5",
        "--learn-iterations",
        "1",
        "--particles",
        "2",
        "--rounds",
        "1",
        "--pgs-iterations",
        "2",
        "--json",
    ]);
    assert_eq!(rec["inputs"]["physics"]["pgs_iterations"], 2);
    let dir = std::env::temp_dir().join(format!("cosmo-cli-exp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("r.json");
    let tiny = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/experiments/tiny.experiment"
    );
    let o = cosmo(&[
        "experiment",
        tiny,
        "--primitive-seconds",
        "0.05",
        "--solver-iterations",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(results["physics"]["solver_iterations"], 8);
    std::fs::remove_dir_all(&dir).ok();
}

/// `cosmo scene` prints the scene the simulator builds; `failures --count` the size of the
/// failure space (E2.2); `plan --svg` draws the tree; `bench --accuracy` every robot and
/// primitive.
#[test]
fn scene_failure_counts_plan_drawings_and_the_accuracy_matrix() {
    let scene = json_of(&["scene", "cross"]);
    assert_eq!(scene["robot"], "cross");
    assert_eq!(scene["bodies"].as_array().unwrap().len(), 10);
    assert_eq!(scene["hinges"].as_array().unwrap().len(), 9);
    let boxes: usize = scene["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["boxes"].as_array().unwrap().len())
        .sum();
    assert_eq!(boxes, 9 * 2 * 2, "two boxes per half");
    let count = cosmo(&["failures", "cross", "--max-broken", "2", "--count"]);
    let text = String::from_utf8_lossy(&count.stdout);
    // 1 + 9·2 + 36·4 states.
    assert!(
        text.contains("at most 2 broken: 163 failure states"),
        "{text}"
    );

    let dir = std::env::temp_dir().join(format!("cosmo-cli-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("p.svg");
    let plan = json_of(&[
        "plan",
        "cross",
        "--iterations",
        "2",
        "--max-expansions",
        "2",
        "--seconds",
        "0.5",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg") && drawing.trim_end().ends_with("</svg>"));
    let edges = plan["edges"].as_array().unwrap().len();
    assert!(edges >= 1);
    assert!(
        drawing.matches("<polyline").count() >= edges && drawing.contains("<circle"),
        "a line per edge and the start"
    );
    std::fs::remove_dir_all(&dir).ok();

    let m = cosmo(&[
        "bench",
        "--accuracy",
        "--dt",
        "0.02",
        "--solver-iterations",
        "2",
        "--json",
    ]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    let v: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    let text = v.to_string();
    for robot in ["cross", "dog", "s-shape", "snake", "caterpillar", "lizard"] {
        assert!(
            text.contains(robot),
            "{robot} missing from the accuracy matrix"
        );
    }
}

/// `cosmo bench --convergence` on a tiny ladder of one robot: its table, and `--reuse` resuming
/// it: the same table without playing anything again, only a new setting played, and another
/// study's file refused.
#[test]
fn the_convergence_study_runs_a_tiny_ladder_and_resumes_it() {
    let dir = std::env::temp_dir().join(format!("cosmo-cli-conv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("study.json");
    let study = study.to_str().unwrap();
    let run = |ladder: &str, random: &str, more: &[&str]| {
        let mut args = vec![
            "bench",
            "--convergence",
            "--robots",
            "snake",
            "--random",
            random,
            "--ladder",
            ladder,
            "--reference",
            "60,4,1,1",
            "--skip-reference-check",
        ];
        args.extend(more);
        let out = cosmo(&args);
        let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
        (out.status.code(), text(&out.stdout), text(&out.stderr))
    };
    let (status, first, played) = run("60,2,1,1", "1", &["--out", study]);
    assert_eq!(status, Some(0), "{played}");
    // 2 default waves, 2 shipped gaits, 1 random gait; both settings played.
    assert!(first.contains("Convergence study: 5 runs"), "{first}");
    assert!(
        first.contains("1/60 s × 2 × 1 pgs × 1 stab        1/2     0/2      0/1"),
        "{first}"
    );
    assert!(
        first.contains("1/60 s × 4 × 1 pgs × 1 stab        2/2     2/2      1/1"),
        "{first}"
    );
    assert_eq!(played.matches("5 runs in").count(), 2, "{played}");
    let (status, again, replayed) = run("60,2,1,1", "1", &["--reuse", study, "--out", study]);
    assert_eq!(
        (status, again.as_str(), replayed.as_str()),
        (Some(0), first.as_str(), "")
    );
    let (status, more, replayed) = run("60,2,1,1;60,3,1,1", "1", &["--reuse", study]);
    assert_eq!(status, Some(0));
    assert_eq!(replayed.matches("runs in").count(), 1, "{replayed}");
    assert!(replayed.contains("1/60 s × 3 × 1 pgs"), "{replayed}");
    for line in first
        .lines()
        .filter(|l| l.contains("1/60 s × 2 × 1 pgs × 1 stab  "))
    {
        assert!(more.contains(line), "{line} changed on resuming");
    }
    let (status, _, refused) = run("60,2,1,1", "2", &["--reuse", study]);
    assert_eq!(status, Some(2), "{refused}");
    assert!(refused.contains("another study"), "{refused}");
    std::fs::remove_dir_all(&dir).ok();
}
