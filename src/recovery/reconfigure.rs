//! Detaching broken modules (A5 step 3, method §8): the robot sheds its broken modules; where
//! shedding one would split the robot, a healthy module of the body takes its place
//! (self-reconfiguration), and where no healthy module can, the broken one is kept. The result
//! is a valid robot (connected, on the grid, every dock between facing docking faces), written
//! out and read back through the robot file format, and says what happened to every module.
//!
//! The rules, applied until nothing changes:
//! 1. A broken module whose removal leaves the rest connected is detached (lowest id first;
//!    detaching one can free another, as along a chain of broken modules).
//! 2. A broken module that holds the robot together is substituted: the healthy module of
//!    lowest id that the robot can spare (its own removal splits nothing, it has not moved
//!    already) moves into the broken module's cell with its orientation and docks, and the
//!    broken module leaves. The robot's shape is the same, one module shorter elsewhere.
//! 3. Otherwise it is kept, and stays broken. A robot never sheds its last module.

use crate::failure::{Failure, FailureSet};
use crate::robot::{parse_robot, Cell, ModuleId, Orientation, Robot};
use crate::Result;
use serde::Serialize;
use std::collections::BTreeSet;

/// What happened to a module of the original robot.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(tag = "fate", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModuleFate {
    /// Healthy and where it was.
    Stays,
    /// Broken, detached.
    Detached,
    /// Broken, replaced by a healthy module that moved into its cell.
    Substituted {
        /// The module (original id) that took its place.
        by: ModuleId,
    },
    /// Healthy, moved into a broken module's cell to replace it.
    Moved {
        /// The broken module it replaced.
        replaces: ModuleId,
        /// The cell it moved to.
        to: Cell,
    },
    /// Broken, kept: detaching it would split the robot and no healthy module could replace
    /// it (or it was the last module).
    KeptBroken,
}

/// A reconfigured robot.
#[derive(Debug, Clone, Serialize)]
pub struct Reconfiguration {
    /// The new robot (modules in the original order, labels kept).
    pub robot: Robot,
    /// The new robot's failures: the broken modules kept, renumbered.
    pub failures: FailureSet,
    /// Per original module, what happened to it.
    pub fates: Vec<ModuleFate>,
    /// Per original module, its id in the new robot (`None` once it left).
    pub new_id: Vec<Option<ModuleId>>,
}

impl Reconfiguration {
    /// Modules detached or substituted (they left the robot).
    pub fn removed(&self) -> usize {
        self.fates
            .iter()
            .filter(|f| matches!(f, ModuleFate::Detached | ModuleFate::Substituted { .. }))
            .count()
    }
}

/// Where each original module is now: its cell and orientation (a moved module takes the
/// replaced one's), or `None` once it left.
type Places = Vec<Option<(Cell, Orientation)>>;

/// Whether the present modules, with the docks among them, form one connected structure
/// (`docks` between original ids, rewritten as modules move).
fn connected(present: &BTreeSet<usize>, docks: &[(usize, usize)]) -> bool {
    let Some(&first) = present.iter().next() else {
        return true;
    };
    let mut seen = BTreeSet::from([first]);
    let mut stack = vec![first];
    while let Some(m) = stack.pop() {
        for &(a, b) in docks {
            let other = if a == m {
                b
            } else if b == m {
                a
            } else {
                continue;
            };
            if present.contains(&other) && seen.insert(other) {
                stack.push(other);
            }
        }
    }
    seen.len() == present.len()
}

/// Detach the broken modules of `robot` under `failures` (A5 step 3).
pub fn detach(robot: &Robot, failures: &FailureSet) -> Result<Reconfiguration> {
    let n = robot.len();
    let broken: Vec<usize> = failures.iter().map(|f| f.module.0).collect();
    let mut fates: Vec<ModuleFate> = (0..n)
        .map(|m| {
            if broken.contains(&m) {
                ModuleFate::KeptBroken
            } else {
                ModuleFate::Stays
            }
        })
        .collect();
    let mut places: Places = robot
        .modules
        .iter()
        .map(|m| Some((m.cell, m.orientation)))
        .collect();
    // Docks by the place they join: (module, module) of original ids, rewritten as modules move.
    let mut docks: Vec<(usize, usize)> = robot.docks.iter().map(|d| (d.a.0, d.b.0)).collect();
    let mut present: BTreeSet<usize> = (0..n).collect();
    let without = |present: &BTreeSet<usize>, m: usize| {
        let mut p = present.clone();
        p.remove(&m);
        p
    };
    loop {
        let mut changed = false;
        // Rule 1: detach what can go.
        for &b in &broken {
            if fates[b] != ModuleFate::KeptBroken || present.len() == 1 {
                continue;
            }
            let rest = without(&present, b);
            if connected(&rest, &docks) {
                present = rest;
                places[b] = None;
                fates[b] = ModuleFate::Detached;
                changed = true;
            }
        }
        if changed {
            continue;
        }
        // Rule 2: substitute one module that holds the robot together, then start over.
        for &b in &broken {
            if fates[b] != ModuleFate::KeptBroken {
                continue;
            }
            let spare = present.iter().copied().find(|&h| {
                fates[h] == ModuleFate::Stays && connected(&without(&present, h), &docks)
            });
            let Some(h) = spare else { continue };
            // h leaves its place (its docks go) and takes b's (b's docks become h's).
            docks.retain(|&(x, y)| x != h && y != h);
            for d in &mut docks {
                if d.0 == b {
                    d.0 = h;
                }
                if d.1 == b {
                    d.1 = h;
                }
            }
            present.remove(&b);
            let to = places[b].take();
            places[h] = to;
            fates[b] = ModuleFate::Substituted { by: ModuleId(h) };
            fates[h] = ModuleFate::Moved {
                replaces: ModuleId(b),
                to: to.map_or(robot.modules[b].cell, |p| p.0),
            };
            changed = true;
            break;
        }
        if !changed {
            break;
        }
    }
    // Write the new robot out and read it back: the parser validates it.
    let mut new_id = vec![None; n];
    let mut text = format!("name {}-detached\n", robot.name);
    let mut count = 0;
    for (m, place) in places.iter().enumerate() {
        if let Some((cell, o)) = place {
            text.push_str(&format!(
                "module {} {} {} {} {}\n",
                robot.modules[m].label, cell.x, cell.y, cell.z, o
            ));
            new_id[m] = Some(ModuleId(count));
            count += 1;
        }
    }
    for &(a, b) in &docks {
        if present.contains(&a) && present.contains(&b) {
            text.push_str(&format!(
                "dock {} {}\n",
                robot.modules[a].label, robot.modules[b].label
            ));
        }
    }
    let new_robot = parse_robot(&text, &format!("{} (detached)", robot.name))?;
    let kept: Vec<Failure> = failures
        .iter()
        .filter_map(|f| {
            new_id[f.module.0].map(|id| Failure {
                module: id,
                kind: f.kind,
            })
        })
        .collect();
    let failures = FailureSet::new(kept, &new_robot)?;
    Ok(Reconfiguration {
        robot: new_robot,
        failures,
        fates,
        new_id,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    fn run(name: &str, fail: &str) -> Reconfiguration {
        let r = builtin(name).unwrap().unwrap();
        let f = FailureSet::parse(fail, &r).unwrap();
        detach(&r, &f).unwrap()
    }

    #[test]
    fn leaves_and_chains_of_broken_modules_are_detached() {
        // The dog's head (4) and tail (0) are leaves of its spine.
        let d = run("dog", "0:fix,4:free");
        assert_eq!(d.fates[0], ModuleFate::Detached);
        assert_eq!(d.fates[4], ModuleFate::Detached);
        assert_eq!(d.robot.len(), 7);
        assert!(d.failures.is_empty());
        // A cross arm broken at both modules: the tip goes, then the module that held it.
        let c = run("cross", "1:fix,2:fix");
        assert_eq!(c.removed(), 2);
        assert_eq!(c.robot.len(), 7);
        // The result reads back as a robot file.
        let again = parse_robot(&c.robot.to_text(), "x.robot").unwrap();
        assert_eq!(again, c.robot);
    }

    #[test]
    fn a_module_that_holds_the_robot_together_is_substituted() {
        // The cross's centre joins four arms: a healthy tip takes its place.
        let c = run("cross", "0:fix");
        let ModuleFate::Substituted { by } = c.fates[0] else {
            panic!("{:?}", c.fates)
        };
        assert!(matches!(
            c.fates[by.0],
            ModuleFate::Moved {
                replaces: ModuleId(0),
                ..
            }
        ));
        assert_eq!(c.robot.len(), 8);
        let new = c.new_id[by.0].unwrap();
        assert_eq!(c.robot.modules[new.0].cell, Cell { x: 0, y: 0, z: 0 });
        assert_eq!(
            c.robot.neighbours(new).count(),
            4,
            "the new centre holds four arms"
        );
        assert!(c.failures.is_empty());
        // The snake broken in the middle: an end module moves in.
        let s = run("snake", "2:free");
        assert!(matches!(s.fates[2], ModuleFate::Substituted { .. }));
        assert_eq!(s.robot.len(), 5);
        assert!(s.robot.is_line());
    }

    #[test]
    fn with_no_healthy_module_to_spare_the_broken_one_is_kept() {
        // Every module of the snake broken: the ends go one by one, the last stays.
        let s = run("snake", "0:fix,1:fix,2:fix,3:fix,4:fix,5:fix");
        assert_eq!(s.robot.len(), 1);
        assert_eq!(
            s.fates
                .iter()
                .filter(|f| **f == ModuleFate::KeptBroken)
                .count(),
            1
        );
        assert_eq!(s.failures.iter().count(), 1);
        // The cross's centre and every tip broken: the tips go; the inner arm modules are
        // healthy leaves then, and one replaces the centre.
        let c = run("cross", "0:fix,2:fix,4:fix,6:fix,8:fix");
        assert_eq!(c.removed(), 5);
        assert_eq!(c.robot.len(), 4);
        assert!(c.failures.is_empty());
        // Healthy: nothing changes.
        let h = run("lizard", "");
        assert!(h.fates.iter().all(|f| *f == ModuleFate::Stays));
        let lizard = builtin("lizard").unwrap().unwrap();
        let shape = |r: &Robot| {
            r.modules
                .iter()
                .map(|m| (m.label.clone(), m.cell, m.orientation))
                .collect::<Vec<_>>()
        };
        assert_eq!(shape(&h.robot), shape(&lizard));
        assert_eq!(h.robot.docks, lizard.docks);
    }
}
