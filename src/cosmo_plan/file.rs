//! The plan file: a planned tree ([`PlanReport`]) with everything it was planned from (the
//! robot's text and its gait file), so that a plan written by `cosmo plan --out`, downloaded
//! in the browser or written from node can be replayed anywhere (`cosmo replay`). Reading one
//! checks it as strictly as the text formats are checked: unknown fields, wrong types, an index
//! outside the tree, a parent chain that does not lead to the root, a robot name that is not the
//! robot's, a number out of range; each error names the file and the JSON path
//! (`vertices[6].parent`). A plan file is sealed by a digest of everything in it but what its
//! writer measured, so a field edited by hand to another valid value (another failure set,
//! another T_prim) is refused too, not replayed as if it had been planned so.

use super::{replay, CosmoPlanConfig, PlanReport, ReplayReport};
use crate::cpg::{GaitFile, Primitive};
use crate::failure::FailureSet;
use crate::robot::{parse_robot, Robot};
use crate::sim::SimParams;
use serde::{Deserialize, Serialize};

/// What a plan was planned from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanInputs {
    /// The robot, in the robot format.
    pub robot_text: String,
    /// Its gaits.
    pub gait: GaitFile,
}

/// A plan as a file: the report, its inputs, their digest, and what the run that wrote it
/// measured (free form: wall time, threads; never read back).
#[derive(Debug, Clone, Serialize)]
pub struct PlanFile {
    /// The planned tree.
    #[serde(flatten)]
    pub report: PlanReport,
    /// What it was planned from.
    pub inputs: PlanInputs,
    /// The digest of the report and the inputs ([`PlanFile::digest_of`]): set by
    /// [`PlanFile::new`], checked on reading; empty in files written before plans carried one
    /// (read as they are, without that check).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub digest: String,
    /// What the writer measured, if anything.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<serde_json::Value>,
}

/// Why a plan file was refused: the file, where in it (a JSON path), and what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanFileError {
    /// Not JSON, or JSON of another shape (an unknown field, a wrong type, a missing field).
    #[error("{file}: {path}: {message}")]
    Shape {
        /// The file.
        file: String,
        /// Where (`vertices[6].parent`, or `.` for the whole document).
        path: String,
        /// serde's message.
        message: String,
    },
    /// Well-formed, but not a plan that can be (a parent after its child, an index out of
    /// range, a robot name that is not the robot's, ...).
    #[error("{file}: {path}: {problem}")]
    Invalid {
        /// The file.
        file: String,
        /// Where.
        path: String,
        /// What is wrong, and what was expected.
        problem: String,
    },
}

/// The vertices a plan file may hold at most: a plan is capped at 100 000 iterations of 10
/// expansions (`plan::CosmoPlanConfig` validation), and a file past that was not written by one.
pub const MAX_PLAN_VERTICES: usize = 1_000_001;

impl PlanFile {
    /// The file of a plan: `report` planned from `inputs`, sealed by their digest.
    pub fn new(
        report: PlanReport,
        inputs: PlanInputs,
        measured: Option<serde_json::Value>,
    ) -> PlanFile {
        let digest = PlanFile::digest_of(&report, &inputs);
        PlanFile {
            report,
            inputs,
            digest,
            measured,
        }
    }

    /// The digest of a report and its inputs: the first 16 bytes of SHA-256 over their JSON, in
    /// hex (as results units are sealed). Over the values as read, so the file's layout (white
    /// space, the order of its fields) does not change it; every value does.
    pub fn digest_of(report: &PlanReport, inputs: &PlanInputs) -> String {
        use sha2::Digest;
        #[derive(Serialize)]
        struct Sealed<'a> {
            format: &'static str,
            report: &'a PlanReport,
            inputs: &'a PlanInputs,
        }
        let sealed = Sealed {
            format: "cosmo-lab plan file 1",
            report,
            inputs,
        };
        // Plain data: serialising cannot fail.
        let json = serde_json::to_vec(&sealed).unwrap_or_default();
        sha2::Sha256::digest(&json)[..16]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// Read and check a plan file (`file` names it in errors). Files written before the whole
    /// physics was recorded (no `physics`) are read with the defaults of their time
    /// ([`SimParams::recorded_before_physics`]).
    pub fn from_json(text: &str, file: &str) -> Result<PlanFile, PlanFileError> {
        let shape = |path: String, message: String| PlanFileError::Shape {
            file: file.to_string(),
            path,
            message,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| shape(".".into(), e.to_string()))?;
        let Some(object) = value.as_object_mut() else {
            return Err(shape(
                ".".into(),
                "expected a JSON object (a plan file)".into(),
            ));
        };
        let inputs = object.remove("inputs").ok_or_else(|| {
            shape(
                "inputs".into(),
                "missing: not a plan file as cosmo plan --out, the browser or node write it".into(),
            )
        })?;
        let measured = object.remove("measured");
        let digest = match object.remove("digest") {
            None => String::new(),
            Some(serde_json::Value::String(d)) => d,
            Some(_) => return Err(shape("digest".into(), "expected a string".into())),
        };
        // `dt_s` and `solver_iterations` repeat the physics' (files written before the whole
        // physics was recorded have only them): each is checked against the physics' range
        // here and against the physics it repeats in `check`, so an edit names it.
        let invalid = |path: &str, problem: String| PlanFileError::Invalid {
            file: file.to_string(),
            path: path.to_string(),
            problem,
        };
        let dt = match object.get("dt_s") {
            None => None,
            Some(v) => Some(v.as_f64().ok_or_else(|| {
                shape("dt_s".into(), format!("{v}: expected a number of seconds"))
            })?),
        };
        let iterations = match object.get("solver_iterations") {
            None => None,
            Some(v) => Some(v.as_u64().ok_or_else(|| {
                shape(
                    "solver_iterations".into(),
                    format!("{v}: expected a whole number"),
                )
            })?),
        };
        let legacy = SimParams {
            dt_s: dt.unwrap_or(SimParams::default().dt_s),
            solver_iterations: iterations.map_or(SimParams::default().solver_iterations, |n| {
                usize::try_from(n).unwrap_or(usize::MAX)
            }),
            ..SimParams::default()
        };
        if let Err(crate::sim::BuildError::InvalidParam { name, expected, .. }) = legacy.validate()
        {
            return Err(invalid(
                name,
                format!("{}: expected {expected}", object[name]),
            ));
        }
        if !object.contains_key("physics") {
            if let (Some(dt), Some(n)) = (dt, iterations) {
                // Before the whole physics was recorded: the step and solver iterations only.
                let old = SimParams::recorded_before_physics(dt, n as usize);
                let old =
                    serde_json::to_value(old).map_err(|e| shape(".".into(), e.to_string()))?;
                object.insert("physics".into(), old);
            }
        }
        let report: PlanReport = serde_path_to_error::deserialize(value)
            .map_err(|e| shape(path_of(e.path()), e.inner().to_string()))?;
        let inputs: PlanInputs = serde_path_to_error::deserialize(inputs).map_err(|e| {
            shape(
                format!("inputs.{}", path_of(e.path())),
                e.inner().to_string(),
            )
        })?;
        let plan = PlanFile {
            report,
            inputs,
            digest,
            measured,
        };
        plan.check(file)?;
        // Last: a field out of range or out of the tree is named above; what passes every check
        // and still differs from what was planned is caught here.
        if !plan.digest.is_empty() && plan.digest != PlanFile::digest_of(&plan.report, &plan.inputs)
        {
            return Err(PlanFileError::Invalid {
                file: file.to_string(),
                path: "digest".into(),
                problem: format!(
                    "{}: not the digest of the plan's content: a field was edited after the plan \
                     was written (plan again rather than edit a plan)",
                    plan.digest
                ),
            });
        }
        Ok(plan)
    }

    /// The file as JSON (what [`PlanFile::from_json`] reads back).
    pub fn to_json(&self) -> String {
        // Every field is plain data: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The robot it was planned for.
    pub fn robot(&self) -> Result<Robot, crate::Error> {
        Ok(parse_robot(&self.inputs.robot_text, "inputs.robot_text")?)
    }

    /// The vertex nearest `goal` (the first of equals).
    pub fn nearest(&self, goal: [f64; 2]) -> usize {
        let d = |v: &super::PlanVertex| (v.x - goal[0]).powi(2) + (v.y - goal[1]).powi(2);
        let mut best = 0;
        for (i, v) in self.report.vertices.iter().enumerate() {
            if d(v) < d(&self.report.vertices[best]) {
                best = i;
            }
        }
        best
    }

    /// The primitives from the root to `vertex`, in order (`None` outside the tree).
    pub fn primitives_to(&self, vertex: usize) -> Option<Vec<Primitive>> {
        let vertices = &self.report.vertices;
        vertices.get(vertex)?;
        let mut out = Vec::new();
        let mut v = vertex;
        // Checked on reading: every parent comes before its child, so this ends at the root.
        while let (Some(parent), Some(p)) = (vertices[v].parent, vertices[v].primitive) {
            out.push(p);
            v = parent;
        }
        out.reverse();
        Some(out)
    }

    /// Replay the path to `vertex` from the start, with the plan's robot, gaits, failures,
    /// T_prim and physics, and say whether it ends in the planned state, bit for bit.
    pub fn replay(&self, vertex: usize) -> Result<(ReplayReport, bool), crate::Error> {
        let r = &self.report;
        let Some(primitives) = self.primitives_to(vertex) else {
            return Err(crate::RequestError::NoSuch {
                what: "vertex",
                index: vertex,
                expected: "a vertex of the plan",
            }
            .into());
        };
        let robot = self.robot()?;
        let failures = FailureSet::parse(&r.failures, &robot)?;
        let config = CosmoPlanConfig {
            primitive_seconds: r.primitive_seconds,
            params: r.physics.clone(),
            ..CosmoPlanConfig::default()
        };
        let out = replay(&robot, &self.inputs.gait, &failures, &config, &primitives)?;
        let planned = &r.vertices[vertex];
        let same = out.pose_hash == planned.pose_hash
            && out.position[0].to_bits() == planned.x.to_bits()
            && out.position[1].to_bits() == planned.y.to_bits();
        Ok((out, same))
    }

    /// Everything serde cannot check: ranges, indices, the tree's shape, names.
    fn check(&self, file: &str) -> Result<(), PlanFileError> {
        let bad = |path: &str, problem: String| PlanFileError::Invalid {
            file: file.to_string(),
            path: path.to_string(),
            problem,
        };
        let r = &self.report;
        let robot = self
            .robot()
            .map_err(|e| bad("inputs.robot_text", e.to_string()))?;
        if r.robot != robot.name {
            return Err(bad(
                "robot",
                format!(
                    "'{}', but inputs.robot_text is the robot '{}'",
                    r.robot, robot.name
                ),
            ));
        }
        FailureSet::parse(&r.failures, &robot).map_err(|e| bad("failures", e.to_string()))?;
        use crate::limits::{GOAL_BIAS, MAX_EXPANSIONS, PLAN_ITERATIONS, PRIMITIVE_SECONDS};
        let range = |path: &str, e: crate::limits::OutOfRange| {
            bad(path, format!("{}: expected {}", e.value, e.expected))
        };
        PRIMITIVE_SECONDS
            .check("", r.primitive_seconds)
            .map_err(|e| range("primitive_seconds", e))?;
        PLAN_ITERATIONS
            .check_count("", r.rrt.max_iterations)
            .map_err(|e| range("rrt.max_iterations", e))?;
        MAX_EXPANSIONS
            .check_count("", r.rrt.max_expansions)
            .map_err(|e| range("rrt.max_expansions", e))?;
        GOAL_BIAS
            .check("", r.rrt.goal_bias)
            .map_err(|e| range("rrt.goal_bias", e))?;
        let area_ok = r.area.size.is_finite()
            && r.area.size > 0.0
            && r.area.origin.iter().all(|x| x.is_finite())
            && r.area.cells_per_side > 0;
        if !area_ok {
            return Err(bad(
                "area",
                "expected a finite origin, a size > 0 and at least one cell per side".into(),
            ));
        }
        r.physics
            .validate()
            .map_err(|e| bad("physics", e.to_string()))?;
        // The legacy fields repeat the physics' (range-checked on reading).
        if r.dt_s.to_bits() != r.physics.dt_s.to_bits() {
            return Err(bad(
                "dt_s",
                format!(
                    "{}: but the plan's physics.dt_s is {}",
                    r.dt_s, r.physics.dt_s
                ),
            ));
        }
        if r.solver_iterations != r.physics.solver_iterations {
            return Err(bad(
                "solver_iterations",
                format!(
                    "{}: but the plan's physics.solver_iterations is {}",
                    r.solver_iterations, r.physics.solver_iterations
                ),
            ));
        }
        for (i, p) in r.primitives.iter().enumerate() {
            if !Primitive::for_robot(&robot).contains(p) {
                return Err(bad(
                    &format!("primitives[{i}]"),
                    format!("{p} is not a primitive of {}", robot.name),
                ));
            }
            self.inputs
                .gait
                .gait(*p, robot.len())
                .map_err(|e| bad(&format!("primitives[{i}]"), e.to_string()))?;
        }
        let n = r.vertices.len();
        if n == 0 || n > MAX_PLAN_VERTICES {
            return Err(bad(
                "vertices",
                format!("{n} vertices: expected the root and at most {MAX_PLAN_VERTICES}"),
            ));
        }
        for (i, v) in r.vertices.iter().enumerate() {
            let at = |field: &str| format!("vertices[{i}].{field}");
            if !(v.x.is_finite() && v.y.is_finite()) {
                return Err(bad(&at("x"), "expected a finite position".into()));
            }
            if v.pose_hash.len() != 16 || !v.pose_hash.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(bad(
                    &at("pose_hash"),
                    format!("'{}': expected 16 hex digits", v.pose_hash),
                ));
            }
            match (i, v.parent, v.primitive) {
                (0, None, None) => {}
                (0, _, _) => {
                    return Err(bad(&at("parent"), "the root has no parent".into()));
                }
                (_, Some(parent), Some(p)) => {
                    // A tree grows by adding children to vertices it has: a parent at or after
                    // its child is a cycle or a hand edit.
                    if parent >= i {
                        return Err(bad(
                            &at("parent"),
                            format!("{parent}: expected a vertex before {i}"),
                        ));
                    }
                    if !r.primitives.contains(&p) {
                        return Err(bad(
                            &at("primitive"),
                            format!("{p} is not one of the plan's primitives"),
                        ));
                    }
                }
                (_, None, _) => {
                    return Err(bad(&at("parent"), "missing: only the root has none".into()));
                }
                (_, Some(_), None) => {
                    return Err(bad(
                        &at("primitive"),
                        "missing: expected the primitive from its parent".into(),
                    ));
                }
            }
        }
        for (i, e) in r.edges.iter().enumerate() {
            let consistent = e.to < n
                && e.from < n
                && r.vertices[e.to].parent == Some(e.from)
                && r.vertices[e.to].primitive == Some(e.primitive);
            if !consistent {
                return Err(bad(
                    &format!("edges[{i}]"),
                    format!(
                        "{} → {} by {}: not an edge of the vertices' tree",
                        e.from, e.to, e.primitive
                    ),
                ));
            }
        }
        if let Some(path) = &r.path {
            if path.vertex >= n {
                return Err(bad(
                    "path.vertex",
                    format!("{}: the plan has {n} vertices", path.vertex),
                ));
            }
        }
        let c = r.coverage_percent;
        if !(0.0..=100.0).contains(&c) {
            return Err(bad("coverage_percent", format!("{c}: expected 0–100")));
        }
        let side = r.area.cells_per_side;
        if r.cells.len() != side.saturating_mul(side) {
            return Err(bad(
                "cells",
                format!(
                    "{} cells: expected {side} × {side} (area.cells_per_side)",
                    r.cells.len()
                ),
            ));
        }
        Ok(())
    }
}

/// A serde_path_to_error path as `vertices[6].parent` (`.` for the document itself).
fn path_of(path: &serde_path_to_error::Path) -> String {
    let s = path.to_string();
    if s.is_empty() {
        ".".into()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::super::{plan_cosmo, sequential, CosmoPlanConfig};
    use super::*;
    use crate::plan::{RrtParams, Termination};

    fn tiny() -> PlanFile {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let gaits = crate::assets::shipped_gaits("cross").unwrap().unwrap();
        let config = CosmoPlanConfig {
            rrt: RrtParams {
                max_iterations: 2,
                max_expansions: 2,
                seed: 3,
                ..RrtParams::default()
            },
            primitive_seconds: 1.0,
            goal: Some([1.0, 0.0]),
            ..CosmoPlanConfig::default()
        };
        let failures = FailureSet::parse("1:fix", &robot).unwrap();
        let plan = plan_cosmo(
            &robot,
            &gaits,
            &failures,
            &config,
            &sequential,
            Termination::default(),
            &mut |_| {},
        )
        .unwrap();
        PlanFile::new(
            plan.report,
            PlanInputs {
                robot_text: robot.to_text(),
                gait: gaits,
            },
            None,
        )
    }

    #[test]
    fn a_plan_file_reads_back_and_replays_every_vertex_bit_for_bit() {
        let file = tiny();
        let back = PlanFile::from_json(&file.to_json(), "p.json").unwrap();
        assert_eq!(back.to_json(), file.to_json());
        let n = back.report.vertices.len();
        assert!(n > 1);
        for v in 0..n {
            let (r, same) = back.replay(v).unwrap();
            assert!(same, "vertex {v}: {r:?}");
            assert_eq!(Some(r.primitives), back.primitives_to(v));
        }
        let last = &back.report.vertices[n - 1];
        assert_eq!(back.nearest([last.x, last.y]), n - 1);
        assert!(back.replay(n).is_err() && back.primitives_to(n).is_none());
    }

    #[test]
    fn a_parent_cycle_or_a_foreign_robot_is_refused_with_its_path() {
        let file = tiny();
        let json: serde_json::Value = serde_json::from_str(&file.to_json()).unwrap();
        let refuse = |edit: &dyn Fn(&mut serde_json::Value), path: &str| {
            let mut bad = json.clone();
            edit(&mut bad);
            match PlanFile::from_json(&bad.to_string(), "p.json") {
                Err(PlanFileError::Invalid { path: p, file, .. })
                | Err(PlanFileError::Shape { path: p, file, .. }) => {
                    assert_eq!((p.as_str(), file.as_str()), (path, "p.json"));
                }
                Ok(_) => panic!("accepted a plan with a bad {path}"),
            }
        };
        // Two vertices each other's parent: never a tree.
        refuse(
            &|p| {
                p["vertices"][1]["parent"] = 1.into();
            },
            "vertices[1].parent",
        );
        refuse(&|p| p["robot"] = "snake".into(), "robot");
        refuse(
            &|p| p["coverage_percent"] = 1000.0.into(),
            "coverage_percent",
        );
        refuse(&|p| p["cells"] = serde_json::json!([true]), "cells");
        refuse(
            &|p| p["vertices"][1]["pose_hash"] = "xyz".into(),
            "vertices[1].pose_hash",
        );
        refuse(
            &|p| drop(p.as_object_mut().unwrap().remove("inputs")),
            "inputs",
        );
        refuse(
            &|p| p["inputs"]["gait"]["primitives"] = serde_json::json!({}),
            "primitives[0]",
        );
    }
}
