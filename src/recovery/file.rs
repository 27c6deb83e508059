//! The recovery file: a recovery's report ([`RecoveryRunReport`]) with everything it was run
//! from (the robot's text, its healthy gait file, the options and the physics), so that a
//! recovery written by `cosmo recover --out`, downloaded in the browser or written from node
//! can be read anywhere and run again (`cosmo recover --rerun`), which gives the same report bit
//! for bit. Reading one checks it as strictly as the other files: unknown fields, wrong types,
//! inputs that do not make a recovery, a report whose numbers do not agree with its own steps;
//! each error names the file and the JSON path (`steps[3].coverage_percent`).

use super::run::{RecoveryRunConfig, RecoveryRunReport};
use super::{RecoveryReport, RecoveryStep};
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::json::JsonError;
use crate::options::RecoverOptions;
use crate::robot::{parse_robot, Robot};
use crate::sim::SimParams;
use serde::{Deserialize, Serialize};

/// What a recovery was run from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecoveryInputs {
    /// The broken robot, in the robot format.
    pub robot_text: String,
    /// Its healthy gaits (A5 starts from them).
    pub gait: GaitFile,
    /// The recovery's options (failures, budgets, threshold, seed).
    pub options: RecoverOptions,
    /// The physics it planned and re-learned at.
    pub physics: SimParams,
}

/// A recovery as a file: the report, its inputs, and what the run that wrote it measured (free
/// form: wall time, threads; never read back).
#[derive(Debug, Clone, Serialize)]
pub struct RecoveryFile {
    /// The recovery.
    #[serde(flatten)]
    pub report: RecoveryRunReport,
    /// What it was run from.
    pub inputs: RecoveryInputs,
    /// What the writer measured, if anything.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<serde_json::Value>,
}

fn invalid(file: &str, path: impl Into<String>, problem: impl Into<String>) -> JsonError {
    JsonError::at(file, path, problem)
}

/// A percentage as a report holds it: finite, from 0 to 100.
fn percent(x: f64, file: &str, path: &str) -> Result<(), JsonError> {
    if x.is_finite() && (0.0..=100.0).contains(&x) {
        Ok(())
    } else {
        Err(invalid(
            file,
            path,
            format!("{x}, expected a percentage from 0 to 100"),
        ))
    }
}

impl RecoveryFile {
    /// Read and check a recovery file (`file` names it in errors).
    pub fn from_json(text: &str, file: &str) -> Result<RecoveryFile, JsonError> {
        let mut value: serde_json::Value = crate::json::read(text, file)?;
        let Some(object) = value.as_object_mut() else {
            return Err(invalid(
                file,
                ".",
                "expected a JSON object (a recovery file)",
            ));
        };
        let inputs = object.remove("inputs").ok_or_else(|| {
            invalid(
                file,
                "inputs",
                "missing: not a recovery file as cosmo recover --out, the browser or node write it",
            )
        })?;
        let measured = object.remove("measured");
        let healthy = object
            .remove("healthy_coverage_percent")
            .ok_or_else(|| invalid(file, "healthy_coverage_percent", "missing"))?;
        let healthy: Vec<f64> =
            crate::json::read_value(&healthy, file, "healthy_coverage_percent")?;
        let recovery: RecoveryReport = serde_path_to_error::deserialize(&value)
            .map_err(|e| invalid(file, e.path().to_string(), e.into_inner().to_string()))?;
        let inputs: RecoveryInputs = crate::json::read_value(&inputs, file, "inputs")?;
        let out = RecoveryFile {
            report: RecoveryRunReport {
                healthy_coverage_percent: healthy,
                recovery,
            },
            inputs,
            measured,
        };
        out.check(file)?;
        Ok(out)
    }

    /// The file as JSON (what [`RecoveryFile::from_json`] reads back).
    pub fn to_json(&self) -> String {
        // Every field is plain data: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The robot, its healthy gaits, its failures and the recovery's configuration, as the
    /// inputs give them (checked as `cosmo recover` checks its flags).
    pub fn setup(&self) -> crate::Result<(Robot, GaitFile, FailureSet, RecoveryRunConfig)> {
        let robot = parse_robot(&self.inputs.robot_text, "inputs.robot_text")?;
        self.inputs.gait.check_for(&robot, "inputs.gait")?;
        self.inputs.physics.validate()?;
        let (failures, config) = self
            .inputs
            .options
            .config(&robot, self.inputs.physics.clone())?;
        Ok((robot, self.inputs.gait.clone(), failures, config))
    }

    /// Where `other` (a recovery run again from these inputs) differs from this file's report:
    /// the first JSON path that differs, or `None` when they are the same bit for bit.
    pub fn differs_from(&self, other: &RecoveryRunReport) -> Option<String> {
        let a = serde_json::to_value(&self.report).ok()?;
        let b = serde_json::to_value(other).ok()?;
        first_difference(&a, &b, String::new())
    }

    fn check(&self, file: &str) -> Result<(), JsonError> {
        self.setup()
            .map_err(|e| invalid(file, "inputs", e.to_string()))?;
        let o = &self.inputs.options;
        let r = &self.report.recovery;
        let healthy = &self.report.healthy_coverage_percent;
        let want = if o.threshold.is_some() {
            0
        } else {
            o.healthy_runs
        };
        if healthy.len() != want {
            return Err(invalid(
                file,
                "healthy_coverage_percent",
                format!("{} plans, but the options ask for {want}", healthy.len()),
            ));
        }
        for (i, &h) in healthy.iter().enumerate() {
            percent(h, file, &format!("healthy_coverage_percent[{i}]"))?;
        }
        percent(r.threshold_percent, file, "threshold_percent")?;
        if let Some(t) = o.threshold {
            if t != r.threshold_percent {
                return Err(invalid(
                    file,
                    "threshold_percent",
                    format!("{}, but the options give {t}", r.threshold_percent),
                ));
            }
        }
        let mut plans = [Vec::new(), Vec::new()];
        for (i, s) in r.steps.iter().enumerate() {
            if let RecoveryStep::Plan {
                detached,
                coverage_percent,
                ..
            } = s
            {
                percent(
                    *coverage_percent,
                    file,
                    &format!("steps[{i}].coverage_percent"),
                )?;
                plans[usize::from(*detached)].push(*coverage_percent);
            }
        }
        let Some(RecoveryStep::Plan {
            coverage_percent: first,
            ..
        }) = r.steps.first()
        else {
            return Err(invalid(
                file,
                "steps[0]",
                "a recovery starts with a plan (A5, step 1)",
            ));
        };
        let best = |v: &[f64]| {
            v.iter()
                .copied()
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
        };
        let agree = [
            (
                "initial_coverage_percent",
                Some(r.initial_coverage_percent),
                Some(*first),
            ),
            (
                "best_before_detaching_percent",
                Some(r.best_before_detaching_percent),
                best(&plans[0]),
            ),
            (
                "best_after_detaching_percent",
                r.best_after_detaching_percent,
                best(&plans[1]),
            ),
        ];
        for (path, said, steps) in agree {
            if said != steps {
                return Err(invalid(
                    file,
                    path,
                    format!("{said:?}, but the steps' plans give {steps:?}"),
                ));
            }
        }
        let robot = parse_robot(&r.robot.to_text(), "robot")
            .map_err(|e| invalid(file, "robot", format!("not a valid robot: {e}")))?;
        r.gaits
            .check_for(&robot, "gaits")
            .map_err(|e| invalid(file, e.path, e.message))?;
        FailureSet::parse(&r.failures, &robot)
            .map_err(|e| invalid(file, "failures", e.to_string()))?;
        Ok(())
    }
}

/// The first JSON path where `a` and `b` differ.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, at: String) -> Option<String> {
    use serde_json::Value;
    let here = || {
        if at.is_empty() {
            ".".to_string()
        } else {
            at.clone()
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(p), Some(q)) => {
                    let next = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    first_difference(p, q, next)
                }
                _ => Some(if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                }),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(p, q, format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => Some(here()),
    }
}

#[cfg(test)]
mod tests {
    use super::first_difference;
    use serde_json::json;

    #[test]
    fn the_first_difference_is_named_by_its_path() {
        let a = json!({"steps": [{"coverage_percent": 1.0}, {"step": "relearn"}], "outcome": "x"});
        assert_eq!(first_difference(&a, &a, String::new()), None);
        let mut b = a.clone();
        b["steps"][1]["step"] = json!("plan");
        assert_eq!(
            first_difference(&a, &b, String::new()).as_deref(),
            Some("steps[1].step")
        );
        b = a.clone();
        b["steps"].as_array_mut().unwrap().pop();
        assert_eq!(
            first_difference(&a, &b, String::new()).as_deref(),
            Some("steps")
        );
        b = a.clone();
        b["extra"] = json!(0);
        assert_eq!(
            first_difference(&a, &b, String::new()).as_deref(),
            Some("extra")
        );
        assert_eq!(
            first_difference(&json!(1.0), &json!(1.5), String::new()).as_deref(),
            Some(".")
        );
    }
}
