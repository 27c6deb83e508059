//! Joint failures (method §7): fix-joint (the hinge locks where it is) and free-joint (the motor
//! gives no torque), for any set of modules, from the start or injected at a given time; and
//! the space of all failure states of a robot ([`space`], E2.2).

pub mod space;

pub use space::FailureSpace;

use crate::robot::{ModuleId, Robot};
use serde::{Deserialize, Serialize};
use std::fmt;

/// How a module's hinge is broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FailureKind {
    /// The hinge locks at the angle it has when the failure happens.
    Fix,
    /// The motor gives no torque: the hinge swings freely within its mechanical range.
    Free,
}

impl FailureKind {
    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::Fix => "fix",
            FailureKind::Free => "free",
        }
    }
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One broken module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Failure {
    /// The module whose hinge is broken.
    pub module: ModuleId,
    /// How.
    pub kind: FailureKind,
}

/// What is wrong with a failure specification.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FailureError {
    /// An item is not of the form MODULE:KIND.
    #[error("bad failure '{0}': expected MODULE:KIND with KIND fix or free, e.g. 3:fix")]
    Malformed(String),
    /// A module number the robot does not have.
    #[error("failure names module {module}, but the robot has modules 0 to {last}")]
    NoSuchModule {
        /// The module asked for.
        module: usize,
        /// The robot's last module.
        last: usize,
    },
    /// The same module twice.
    #[error("module {0} is listed twice in the failures")]
    Duplicate(usize),
    /// A failure space that cannot be built (method §7): its kinds, size or bound.
    #[error("{0}")]
    Space(String),
}

/// A failure state: a set of broken modules, sorted by module, each at most once.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FailureSet(Vec<Failure>);

impl FailureSet {
    /// The healthy robot.
    pub fn healthy() -> FailureSet {
        FailureSet(Vec::new())
    }

    /// The healthy set, borrowed for as long as needed.
    pub fn healthy_ref() -> &'static FailureSet {
        static HEALTHY: FailureSet = FailureSet(Vec::new());
        &HEALTHY
    }

    /// A failure set for `robot`, checked: every module exists, none twice.
    pub fn new(mut failures: Vec<Failure>, robot: &Robot) -> Result<FailureSet, FailureError> {
        failures.sort();
        for w in failures.windows(2) {
            if w[0].module == w[1].module {
                return Err(FailureError::Duplicate(w[0].module.0));
            }
        }
        if let Some(f) = failures.iter().find(|f| f.module.0 >= robot.len()) {
            return Err(FailureError::NoSuchModule {
                module: f.module.0,
                last: robot.len().saturating_sub(1),
            });
        }
        Ok(FailureSet(failures))
    }

    /// Parse "3:fix,5:free" (an empty string is the healthy robot).
    pub fn parse(spec: &str, robot: &Robot) -> Result<FailureSet, FailureError> {
        let mut v = Vec::new();
        if spec.trim().is_empty() {
            return FailureSet::new(v, robot);
        }
        // Every item counts: "3:fix," or "," is a mistake, not the healthy robot.
        for item in spec.split(',').map(str::trim) {
            let bad = || FailureError::Malformed(item.to_string());
            let (m, k) = item.split_once(':').ok_or_else(bad)?;
            let module = m.trim().parse::<usize>().map_err(|_| bad())?;
            let kind = match k.trim() {
                "fix" => FailureKind::Fix,
                "free" => FailureKind::Free,
                _ => return Err(bad()),
            };
            v.push(Failure {
                module: ModuleId(module),
                kind,
            });
        }
        FailureSet::new(v, robot)
    }

    /// The broken modules.
    pub fn iter(&self) -> impl Iterator<Item = &Failure> {
        self.0.iter()
    }

    /// True for the healthy robot.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// How module `m` is broken, if it is.
    pub fn kind_of(&self, m: ModuleId) -> Option<FailureKind> {
        self.0.iter().find(|f| f.module == m).map(|f| f.kind)
    }
}

impl fmt::Display for FailureSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let items: Vec<String> = self
            .0
            .iter()
            .map(|x| format!("{}:{}", x.module, x.kind))
            .collect();
        f.write_str(&items.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_checks_failure_specs() {
        let r = crate::robot::builtin("cross").unwrap().unwrap();
        let f = FailureSet::parse("5:free, 3:fix", &r).unwrap();
        assert_eq!(f.to_string(), "3:fix,5:free");
        assert_eq!(f.kind_of(ModuleId(5)), Some(FailureKind::Free));
        assert!(FailureSet::parse("", &r).unwrap().is_empty());
        assert_eq!(
            FailureSet::parse("9:fix", &r),
            Err(FailureError::NoSuchModule { module: 9, last: 8 })
        );
        assert_eq!(
            FailureSet::parse("1:fix,1:free", &r),
            Err(FailureError::Duplicate(1))
        );
        assert!(matches!(
            FailureSet::parse("1:stuck", &r),
            Err(FailureError::Malformed(_))
        ));
        // An empty item is a mistake, not the healthy robot.
        for spec in [",", "1:fix,", ",1:fix", "1:fix,,2:free"] {
            assert_eq!(
                FailureSet::parse(spec, &r),
                Err(FailureError::Malformed(String::new())),
                "{spec}"
            );
        }
        assert!(FailureSet::parse("  ", &r).unwrap().is_empty());
    }
}
