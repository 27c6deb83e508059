//! Planning through the CLI: the CoSMO RRT is deterministic per seed whatever the thread count,
//! its replayed paths end on their vertices bit for bit, a vertex costs what the bound says,
//! and the differential-drive planner and its maps behave.

#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn cosmo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cosmo"))
        .args(args)
        .output()
        .unwrap()
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The memory bound of a CoSMO tree vertex (its snapshot, k-d tree entry and memo): 100 KB.
/// A 300-iteration plan holds at most 300 × 10 + 1 vertices, so a tree of the cross stays
/// under 300 MB in the worst case, a tenth of a wasm32 tab's 4 GiB; measured trees are far
/// smaller (README).
const VERTEX_BYTES_BOUND: f64 = 100.0 * 1024.0;

fn tiny_plan(seed: &str, threads: &str, out: &std::path::Path) -> serde_json::Value {
    json(&cosmo(&[
        "plan",
        "cross",
        "--iterations",
        "3",
        "--max-expansions",
        "2",
        "--seconds",
        "2",
        "--seed",
        seed,
        "--threads",
        threads,
        "--goal",
        "3,-1",
        "--fail",
        "4:free",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]))
}

#[test]
fn the_cosmo_rrt_is_deterministic_and_its_paths_replay_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("cosmo-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut a = tiny_plan("4", "1", &dir.join("a.json"));
    let mut b = tiny_plan("4", "2", &dir.join("b.json"));
    let c = tiny_plan("5", "2", &dir.join("c.json"));
    let bytes = a["measured"]["bytes_per_vertex"].as_f64().unwrap();
    assert!(
        bytes > 1000.0 && bytes < VERTEX_BYTES_BOUND,
        "{bytes} bytes per vertex"
    );
    a.as_object_mut().unwrap().remove("measured");
    b.as_object_mut().unwrap().remove("measured");
    assert_eq!(a, b, "the thread count changed the tree");
    assert_ne!(a["vertices"], c["vertices"], "another seed, another tree");

    let vertices = a["vertices"].as_array().unwrap();
    let edges = a["edges"].as_array().unwrap();
    assert!(vertices.len() > 3, "{}", vertices.len());
    assert_eq!(edges.len(), vertices.len() - 1);
    assert_eq!(a["failures"], "4:free");
    let cov = a["coverage_percent"].as_f64().unwrap();
    let visited = a["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c == &&serde_json::Value::Bool(true))
        .count();
    assert_eq!(cov, 100.0 * visited as f64 / 400.0);
    assert!(visited >= 1);
    // The cells again, from the vertices' positions alone (method §6.4): 5-unit cells of the
    // 100 × 100 area at the file's origin, centred on the start, row-major.
    let origin = &a["area"]["origin"];
    let (ox, oy) = (origin[0].as_f64().unwrap(), origin[1].as_f64().unwrap());
    assert_eq!(
        (ox, oy),
        (
            vertices[0]["x"].as_f64().unwrap() - 50.0,
            vertices[0]["y"].as_f64().unwrap() - 50.0
        )
    );
    let mut cells = vec![false; 400];
    for v in vertices {
        let cell = |p: f64, o: f64| (((p - o) / 5.0).floor() as usize).min(19);
        let (c, r) = (
            cell(v["x"].as_f64().unwrap(), ox),
            cell(v["y"].as_f64().unwrap(), oy),
        );
        cells[r * 20 + c] = true;
    }
    let flags: Vec<bool> = a["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_bool().unwrap())
        .collect();
    assert_eq!(
        flags, cells,
        "the plan's cells are not those of its vertices"
    );
    assert_eq!(
        cov,
        100.0 * cells.iter().filter(|&&c| c).count() as f64 / 400.0
    );
    let path = &a["path"];
    let n = path["primitives"].as_array().unwrap().len();
    assert_eq!(path["vertices"].as_array().unwrap().len(), n + 1);
    assert!(n >= 1);

    // Replay the path, then the path to another vertex, from the start in one simulation.
    let plan_file = dir.join("a.json");
    for goal in [None, Some("-1,1")] {
        let mut args = vec!["replay", plan_file.to_str().unwrap(), "--json"];
        if let Some(g) = goal {
            args.extend(["--goal", g]);
        }
        let r = json(&cosmo(&args));
        assert_eq!(r["same_state"], true, "{r}");
        let v = r["vertex"].as_u64().unwrap() as usize;
        assert_eq!(r["replay"]["pose_hash"], vertices[v]["pose_hash"]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_tampered_plan_does_not_replay_to_its_vertex() {
    let dir = std::env::temp_dir().join(format!("cosmo-tamper-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.json");
    let plan = tiny_plan("1", "2", &path);
    let v = plan["path"]["vertex"].as_u64().unwrap() as usize;
    // Another T_prim, a valid value: the plan's digest no longer matches, and the file is
    // refused before anything is simulated (exit 2).
    let mut tampered = plan.clone();
    tampered["primitive_seconds"] = serde_json::json!(2.5);
    assert!(v > 0);
    std::fs::write(&path, tampered.to_string()).unwrap();
    let out = cosmo(&["replay", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("digest: ") && err.contains("a field was edited"),
        "{err}"
    );
    // Without its digest (as files written before plans carried one), replay still finds out:
    // the same primitives end elsewhere, and it says so (exit 1).
    tampered.as_object_mut().unwrap().remove("digest").unwrap();
    std::fs::write(&path, tampered.to_string()).unwrap();
    let out = cosmo(&["replay", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("DIFFERENT"));
    std::fs::remove_dir_all(&dir).ok();
}

/// A malformed plan file is refused before anything is simulated, with status 2 and a message
/// that names the file and the JSON path: no panic on an index out of range, no endless loop on
/// a parent cycle, no defaults for a missing or wrongly typed field.
#[test]
fn a_malformed_plan_file_is_refused_with_its_json_path() {
    let dir = std::env::temp_dir().join(format!("cosmo-malformed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.json");
    let plan = tiny_plan("1", "2", &path);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 12] = [
        (|p| p["path"]["vertex"] = 999.into(), "path.vertex: 999"),
        (
            |p| p["vertices"] = serde_json::json!([]),
            "vertices: 0 vertices",
        ),
        (
            |p| p["vertices"][1]["parent"] = 1.into(),
            "vertices[1].parent: 1",
        ),
        (
            |p| p["vertices"][0]["parent"] = 0.into(),
            "vertices[0].parent",
        ),
        (
            |p| p["primitive_seconds"] = 1e12.into(),
            "primitive_seconds",
        ),
        (
            |p| p["vertices"][1]["x"] = "a".into(),
            "vertices[1].x: invalid type",
        ),
        (|p| p["surprise"] = 1.into(), "surprise: unknown field"),
        (
            |p| drop(p.as_object_mut().unwrap().remove("primitive_seconds")),
            "missing field `primitive_seconds`",
        ),
        (|p| p["failures"] = 5.into(), "failures: invalid type"),
        (
            |p| p["physics"]["solver_iterations"] = (-1).into(),
            "physics.solver_iterations",
        ),
        (|p| p["robot"] = "snake".into(), "robot: 'snake'"),
        (|p| p["edges"][0]["to"] = 99.into(), "edges[0]"),
    ];
    for (edit, expected) in cases {
        let mut bad = plan.clone();
        edit(&mut bad);
        std::fs::write(&path, bad.to_string()).unwrap();
        let out = cosmo(&["replay", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{expected}: {err}");
        assert!(
            err.contains(path.to_str().unwrap()) && err.contains(expected),
            "expected '{expected}' in: {err}"
        );
    }
    // A byte-order mark is not malformed.
    let mut text = b"\xEF\xBB\xBF".to_vec();
    text.extend(plan.to_string().bytes());
    std::fs::write(&path, text).unwrap();
    assert_eq!(
        cosmo(&["replay", path.to_str().unwrap()]).status.code(),
        Some(0)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_diff_reaches_the_goal_of_every_shipped_map_and_draws_it() {
    let svg = std::env::temp_dir().join(format!("cosmo-diff-{}.svg", std::process::id()));
    for map in ["open", "wall", "maze", "forest"] {
        let v = json(&cosmo(&[
            "plan-diff",
            map,
            "--seed",
            "3",
            "--json",
            "--svg",
            svg.to_str().unwrap(),
        ]));
        assert_eq!(v["reached_goal"], true, "{map}");
        let path = v["path"].as_array().unwrap();
        let end = path.last().unwrap();
        let goal = &v["map"]["goal"];
        for k in 0..2 {
            let d = end[k].as_f64().unwrap() - goal[k].as_f64().unwrap();
            assert!(d.abs() <= 2.5, "{map}: end {end} goal {goal}");
        }
        assert_eq!(path.len(), v["path_controls"].as_array().unwrap().len() + 1);
        // Coverage: the 5-unit cells holding a vertex, of 400.
        let cells: std::collections::BTreeSet<(i64, i64)> = v["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let c = |k: usize| ((p[k].as_f64().unwrap() / 5.0).floor() as i64).min(19);
                (c(0), c(1))
            })
            .collect();
        assert_eq!(
            v["coverage_percent"],
            100.0 * cells.len() as f64 / 400.0,
            "{map}"
        );
        let drawing = std::fs::read_to_string(&svg).unwrap();
        assert!(
            drawing.starts_with("<svg") && drawing.contains("<polyline"),
            "{map}"
        );
    }
    std::fs::remove_file(&svg).ok();
}

#[test]
fn bad_map_files_and_arguments_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("cosmo-maps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.map");
    std::fs::write(
        &bad,
        "start 10 10\ngoal 90 90\nobstacle 0 0 10 10 10 0 0 10\n",
    )
    .unwrap();
    let out = cosmo(&["plan-diff", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.map:3:") && err.contains("intersects itself"),
        "{err}"
    );
    let blocked = dir.join("blocked.map");
    std::fs::write(
        &blocked,
        "start 50 50\ngoal 90 90\nobstacle 40 40 60 40 60 60 40 60\n",
    )
    .unwrap();
    let err = String::from_utf8_lossy(&cosmo(&["plan-diff", blocked.to_str().unwrap()]).stderr)
        .to_string();
    assert!(err.contains("does not fit at the start"), "{err}");
    let err =
        String::from_utf8_lossy(&cosmo(&["plan", "cross", "--goal", "1;2"]).stderr).to_string();
    assert!(
        err.contains("--goal") && err.contains("not a point"),
        "{err}"
    );
    let err =
        String::from_utf8_lossy(&cosmo(&["plan", "cross", "--seconds", "0"]).stderr).to_string();
    assert!(err.contains("primitive_seconds"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// At a small budget (2 iterations of at most 2 expansions of 3 s primitives): a vertex's
/// costs are measured and one thread and two grow the same tree. A budget out of range is
/// refused as `cosmo plan` refuses it.
#[test]
fn the_planning_benchmark_measures_a_vertex_and_compares_thread_counts() {
    let v = json(&cosmo(&[
        "bench",
        "cross",
        "--planning",
        "--iterations",
        "2",
        "--max-expansions",
        "2",
        "--seconds",
        "3",
        "--threads",
        "2",
        "--json",
    ]));
    assert_eq!(v["same_tree"], true);
    let bytes = v["snapshot"]["bytes"].as_f64().unwrap();
    assert!(bytes > 1000.0 && bytes < VERTEX_BYTES_BOUND, "{bytes}");
    let plans = v["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 2);
    assert!(plans.iter().all(|p| p["vertices"].as_u64().unwrap() >= 2));
    assert!(v["nearest_neighbour"]["kd_tree_us"].as_f64().unwrap() > 0.0);
    let err = String::from_utf8_lossy(&cosmo(&["bench", "--planning", "--seconds", "0"]).stderr)
        .to_string();
    assert!(err.contains("primitive_seconds"), "{err}");
}

/// Physics flags reach the plan: the plan file records the whole physics it ran with, its tree
/// differs from the default physics' tree, and `cosmo replay` replays with the recorded physics
/// (it ends on the planned vertex bit for bit; at the defaults it would not).
#[test]
fn plan_physics_flags_are_recorded_and_replayed() {
    let dir = std::env::temp_dir().join(format!("cosmo-plan-physics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("plan.json");
    let args = [
        "plan",
        "caterpillar",
        "--iterations",
        "3",
        "--max-expansions",
        "2",
        "--seconds",
        "1",
        "--seed",
        "2",
        "--goal",
        "5,0",
        "--json",
    ];
    let default = json(&cosmo(&args));
    let mut flagged_args = args.to_vec();
    flagged_args.extend(["--pgs-iterations", "2", "--out", file.to_str().unwrap()]);
    let flagged = json(&cosmo(&flagged_args));
    assert_eq!(flagged["physics"]["pgs_iterations"], 2);
    // Without flags the plan runs at the physics the shipped gaits record (the default of
    // their time), not today's default.
    assert_eq!(
        default["physics"]["pgs_iterations"],
        cosmo::sim::SimParams::converged_default_before_speed_study().pgs_iterations
    );
    assert_ne!(
        cosmo::sim::SimParams::converged_default_before_speed_study(),
        cosmo::sim::SimParams::default()
    );
    assert_ne!(
        flagged["vertices"], default["vertices"],
        "the flag changes the tree"
    );
    let replay = json(&cosmo(&["replay", file.to_str().unwrap(), "--json"]));
    assert_eq!(replay["same_state"], true, "{replay}");
    // The same plan file with its physics (and its digest, which came later) taken out
    // replays as a file from before the physics was recorded (its step and iterations, 1 PGS
    // pass) and misses.
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    plan.as_object_mut().unwrap().remove("physics");
    plan.as_object_mut().unwrap().remove("digest").unwrap();
    let stripped = dir.join("stripped.json");
    std::fs::write(&stripped, plan.to_string()).unwrap();
    let out = cosmo(&["replay", stripped.to_str().unwrap(), "--json"]);
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["same_state"], false);
    std::fs::remove_dir_all(&dir).ok();
}
