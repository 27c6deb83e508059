//! The robot file format (method §3, documented in robots/README.md) and its parser.
//!
//! One statement per line, `#` starts a comment:
//!
//! ```text
//! name cross
//! module c  0 0 pitch-y        # label, cell x y [z], orientation
//! module e1 1 0 pitch-y
//! dock c e1                    # optional: without any dock line, adjacent faces dock
//! ```
//!
//! Every error names the file, the line and what is wrong; the parser never panics.

use super::{Cell, Dir, Dock, Module, ModuleId, Orientation, Robot};
use std::collections::{HashMap, HashSet, VecDeque};
use std::fmt;

/// The most modules a robot may have. A gait has 4 parameters per module, and learning a
/// 256-dimensional gait with PSO is already far beyond what the thesis studied (16 modules).
pub const MAX_MODULES: usize = 64;

/// The largest grid coordinate accepted, in units: well beyond any robot of 64 modules, and
/// small enough that no arithmetic on cells can overflow.
pub const MAX_COORDINATE: i32 = 1000;

/// What is wrong with a robot file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParseErrorKind {
    /// The first word of a statement is not `name`, `module` or `dock`.
    UnknownKeyword(String),
    /// A statement has the wrong number of words.
    WrongArity {
        /// The statement's keyword.
        statement: &'static str,
        /// The form it takes.
        usage: &'static str,
    },
    /// A coordinate is not an integer in range.
    BadNumber {
        /// What the number was for ("x of module c").
        what: String,
        /// The text found.
        value: String,
    },
    /// An orientation keyword that does not exist.
    UnknownOrientation(String),
    /// A second `name` statement.
    DuplicateName {
        /// Line of the first one.
        first_line: usize,
    },
    /// Two modules with the same label.
    DuplicateId {
        /// The label.
        label: String,
        /// Line of the first module with it.
        first_line: usize,
    },
    /// Two modules in one cell.
    CellTaken {
        /// The cell.
        cell: Cell,
        /// Label of the module already there.
        other: String,
        /// Its line.
        other_line: usize,
    },
    /// A dock names a module that was not declared (modules must come first).
    UnknownModule(String),
    /// A module docked to itself.
    SelfDock(String),
    /// A dock between modules whose cells do not share a face.
    NotAdjacent {
        /// First module.
        a: String,
        /// Second module.
        b: String,
    },
    /// A dock onto a face that carries no dock (top or bottom of a module).
    NoDockOnFace {
        /// The module.
        module: String,
        /// The face, in world directions.
        face: Dir,
        /// The module's orientation.
        orientation: Orientation,
    },
    /// The same dock twice.
    DuplicateDock {
        /// First module.
        a: String,
        /// Second module.
        b: String,
    },
    /// Some module is not connected to module 0 through docks.
    Disconnected {
        /// The first module (in file order) not connected to the first module.
        module: String,
    },
    /// The file declares no module.
    NoModules,
    /// More than [`MAX_MODULES`] modules.
    TooManyModules,
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ParseErrorKind::*;
        match self {
            UnknownKeyword(k) => write!(
                f,
                "unknown keyword '{k}' (expected 'name', 'module' or 'dock')"
            ),
            WrongArity { statement, usage } => {
                write!(f, "wrong number of words for '{statement}': expected '{usage}'")
            }
            BadNumber { what, value } => write!(
                f,
                "bad number '{value}' for {what}: expected an integer from -{MAX_COORDINATE} to {MAX_COORDINATE}"
            ),
            UnknownOrientation(o) => write!(
                f,
                "unknown orientation '{o}' (expected one of: {})",
                Orientation::KEYWORDS
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            DuplicateName { first_line } => {
                write!(f, "second 'name' statement (the first is on line {first_line})")
            }
            DuplicateId { label, first_line } => write!(
                f,
                "duplicate module id '{label}' (first declared on line {first_line})"
            ),
            CellTaken {
                cell,
                other,
                other_line,
            } => write!(
                f,
                "two modules in cell {cell}: '{other}' (line {other_line}) is already there"
            ),
            UnknownModule(m) => write!(f, "dock names unknown module '{m}' (declare modules before docks)"),
            SelfDock(m) => write!(f, "module '{m}' cannot dock to itself"),
            NotAdjacent { a, b } => write!(
                f,
                "dock between non-adjacent modules '{a}' and '{b}' (their cells must share a face)"
            ),
            NoDockOnFace {
                module,
                face,
                orientation,
            } => write!(
                f,
                "dock onto the {face} face of module '{module}' ({orientation}), which carries no dock"
            ),
            DuplicateDock { a, b } => write!(f, "duplicate dock between '{a}' and '{b}'"),
            Disconnected { module } => write!(
                f,
                "disconnected structure: module '{module}' is not docked, directly or through others, to the first module"
            ),
            NoModules => write!(f, "no modules: a robot needs at least one 'module' statement"),
            TooManyModules => write!(f, "too many modules: at most {MAX_MODULES} are allowed"),
        }
    }
}

/// A robot file that is not a valid robot: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {kind}")]
pub struct ParseError {
    /// The file (or source name) being parsed.
    pub file: String,
    /// 1-based line of the problem.
    pub line: usize,
    /// What is wrong.
    pub kind: ParseErrorKind,
}

/// The keyword and words of a statement, with the comment cut: the one tokeniser of the
/// format, shared by [`parse_robot`] and the editor's [`super::edit::scan_modules`].
pub(super) fn statement(raw: &str) -> Option<(&str, Vec<&str>)> {
    let content = raw.split('#').next().unwrap_or("");
    let mut words = content.split_whitespace();
    let keyword = words.next()?;
    Some((keyword, words.collect()))
}

/// A `module` statement's label, cell and orientation, read on its own (what it says about
/// other modules, such as a taken cell, is [`parse_robot`]'s to check).
pub(super) fn module_statement<'a>(
    args: &[&'a str],
) -> Result<(&'a str, Cell, Orientation), ParseErrorKind> {
    if args.len() != 4 && args.len() != 5 {
        return Err(ParseErrorKind::WrongArity {
            statement: "module",
            usage: "module ID X Y [Z] ORIENTATION",
        });
    }
    let label = args[0];
    let number = |axis: &str, value: &str| {
        value
            .parse::<i32>()
            .ok()
            .filter(|v| v.abs() <= MAX_COORDINATE)
            .ok_or_else(|| ParseErrorKind::BadNumber {
                what: format!("{axis} of module '{label}'"),
                value: value.to_string(),
            })
    };
    let x = number("x", args[1])?;
    let y = number("y", args[2])?;
    let z = if args.len() == 5 {
        number("z", args[3])?
    } else {
        0
    };
    let o = args[args.len() - 1];
    let orientation = Orientation::KEYWORDS
        .iter()
        .find(|(k, _)| *k == o)
        .map(|(_, o)| *o)
        .ok_or_else(|| ParseErrorKind::UnknownOrientation(o.to_string()))?;
    Ok((label, Cell { x, y, z }, orientation))
}

/// Parse a robot file. `file` names the source in error messages; without a `name` statement
/// the robot is named after the file's stem.
pub fn parse_robot(text: &str, file: &str) -> Result<Robot, ParseError> {
    let err = |line: usize, kind| ParseError {
        file: file.to_string(),
        line,
        kind,
    };
    let mut name: Option<(String, usize)> = None;
    let mut modules: Vec<Module> = Vec::new();
    let mut by_label: HashMap<String, usize> = HashMap::new();
    let mut by_cell: HashMap<Cell, usize> = HashMap::new();
    let mut docks: Vec<(Dock, usize)> = Vec::new();
    let mut last_line = 1;

    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        let Some((keyword, args)) = statement(raw) else {
            continue;
        };
        match keyword {
            "name" => {
                if let Some((_, first_line)) = name {
                    return Err(err(line, ParseErrorKind::DuplicateName { first_line }));
                }
                if args.is_empty() {
                    return Err(err(
                        line,
                        ParseErrorKind::WrongArity {
                            statement: "name",
                            usage: "name NAME",
                        },
                    ));
                }
                name = Some((args.join(" "), line));
            }
            "module" => {
                let (label, cell, orientation) =
                    module_statement(&args).map_err(|k| err(line, k))?;
                if let Some(&j) = by_label.get(label) {
                    return Err(err(
                        line,
                        ParseErrorKind::DuplicateId {
                            label: label.to_string(),
                            first_line: modules[j].line,
                        },
                    ));
                }
                if let Some(&j) = by_cell.get(&cell) {
                    return Err(err(
                        line,
                        ParseErrorKind::CellTaken {
                            cell,
                            other: modules[j].label.clone(),
                            other_line: modules[j].line,
                        },
                    ));
                }
                if modules.len() == MAX_MODULES {
                    return Err(err(line, ParseErrorKind::TooManyModules));
                }
                by_label.insert(label.to_string(), modules.len());
                by_cell.insert(cell, modules.len());
                modules.push(Module {
                    label: label.to_string(),
                    cell,
                    orientation,
                    line,
                });
            }
            "dock" => {
                if args.len() != 2 {
                    return Err(err(
                        line,
                        ParseErrorKind::WrongArity {
                            statement: "dock",
                            usage: "dock ID ID",
                        },
                    ));
                }
                let find = |l: &str| {
                    by_label
                        .get(l)
                        .copied()
                        .ok_or_else(|| err(line, ParseErrorKind::UnknownModule(l.to_string())))
                };
                let (a, b) = (find(args[0])?, find(args[1])?);
                if a == b {
                    return Err(err(line, ParseErrorKind::SelfDock(args[0].to_string())));
                }
                let (a, b) = (a.min(b), a.max(b));
                let dock = check_dock(&modules, a, b).map_err(|k| err(line, k))?;
                if docks.iter().any(|(d, _)| d.a == dock.a && d.b == dock.b) {
                    return Err(err(
                        line,
                        ParseErrorKind::DuplicateDock {
                            a: modules[a].label.clone(),
                            b: modules[b].label.clone(),
                        },
                    ));
                }
                docks.push((dock, line));
            }
            other => {
                return Err(err(line, ParseErrorKind::UnknownKeyword(other.to_string())));
            }
        }
    }

    if modules.is_empty() {
        return Err(err(last_line, ParseErrorKind::NoModules));
    }
    let mut docks: Vec<Dock> = if docks.is_empty() {
        auto_docks(&modules, &by_cell)
    } else {
        docks.into_iter().map(|(d, _)| d).collect()
    };
    docks.sort_by_key(|d| (d.a, d.b));

    // Connectivity: breadth-first from module 0 over docks.
    let mut seen = vec![false; modules.len()];
    let mut queue = VecDeque::from([0usize]);
    seen[0] = true;
    while let Some(m) = queue.pop_front() {
        for d in &docks {
            let other = if d.a.0 == m {
                d.b.0
            } else if d.b.0 == m {
                d.a.0
            } else {
                continue;
            };
            if !seen[other] {
                seen[other] = true;
                queue.push_back(other);
            }
        }
    }
    if let Some(j) = seen.iter().position(|s| !s) {
        return Err(err(
            modules[j].line,
            ParseErrorKind::Disconnected {
                module: modules[j].label.clone(),
            },
        ));
    }

    let name = name.map(|(n, _)| n).unwrap_or_else(|| stem(file));
    Ok(Robot {
        name,
        modules,
        docks,
    })
}

/// Check that modules `a` < `b` may dock: adjacent cells, both facing faces carry a dock.
fn check_dock(modules: &[Module], a: usize, b: usize) -> Result<Dock, ParseErrorKind> {
    let (ma, mb) = (&modules[a], &modules[b]);
    let dir = ma
        .cell
        .direction_to(mb.cell)
        .ok_or_else(|| ParseErrorKind::NotAdjacent {
            a: ma.label.clone(),
            b: mb.label.clone(),
        })?;
    for (m, face) in [(ma, dir), (mb, dir.opposite())] {
        if m.orientation.face_half(face).is_none() {
            return Err(ParseErrorKind::NoDockOnFace {
                module: m.label.clone(),
                face,
                orientation: m.orientation,
            });
        }
    }
    Ok(Dock {
        a: ModuleId(a),
        b: ModuleId(b),
        dir,
    })
}

/// The default docks: every pair of face-adjacent modules whose facing faces both carry a dock.
fn auto_docks(modules: &[Module], by_cell: &HashMap<Cell, usize>) -> Vec<Dock> {
    let mut seen = HashSet::new();
    let mut docks = Vec::new();
    for (a, m) in modules.iter().enumerate() {
        for dir in Dir::ALL {
            let Some(&b) = by_cell.get(&m.cell.neighbour(dir)) else {
                continue;
            };
            let (lo, hi) = (a.min(b), a.max(b));
            if seen.insert((lo, hi)) {
                if let Ok(d) = check_dock(modules, lo, hi) {
                    docks.push(d);
                }
            }
        }
    }
    docks
}

fn stem(file: &str) -> String {
    let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
    base.strip_suffix(".robot").unwrap_or(base).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(text: &str) -> (usize, ParseErrorKind) {
        let e = parse_robot(text, "t.robot").unwrap_err();
        (e.line, e.kind)
    }

    #[test]
    fn parses_a_small_chain_with_auto_docks() {
        let r = parse_robot(
            "# a chain\nname two\nmodule a 0 0 pitch-y\nmodule b 1 0 pitch-y # second\n",
            "x",
        )
        .unwrap();
        assert_eq!(r.name, "two");
        assert_eq!(r.len(), 2);
        assert_eq!(r.docks.len(), 1);
        assert_eq!(r.docks[0].dir, Dir::PosX);
    }

    #[test]
    fn name_defaults_to_file_stem() {
        let r = parse_robot("module a 0 0 pitch-y", "robots/foo.robot").unwrap();
        assert_eq!(r.name, "foo");
    }

    #[test]
    fn each_malformed_input_names_its_line() {
        use ParseErrorKind::*;
        assert!(matches!(kind("name a\nwalk 1 2"), (2, UnknownKeyword(k)) if k == "walk"));
        assert!(matches!(
            kind("module a x 0 pitch-y"),
            (1, BadNumber { .. })
        ));
        assert!(matches!(
            kind("module a 0 99999 pitch-y"),
            (1, BadNumber { .. })
        ));
        assert!(matches!(kind("module a 0 0"), (1, WrongArity { .. })));
        assert!(matches!(
            kind("module a 0 0 sideways"),
            (1, UnknownOrientation(_))
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\n\nmodule b 0 0 pitch-x"),
            (3, CellTaken { other_line: 1, .. })
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\nmodule a 1 0 pitch-y"),
            (2, DuplicateId { first_line: 1, .. })
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\nmodule b 2 0 pitch-y\ndock a b"),
            (3, NotAdjacent { .. })
        ));
        // Stacking onto the top of a flat module: the top carries no dock.
        assert!(matches!(
            kind("module a 0 0 pitch-y\nmodule b 0 0 1 pitch-y\ndock a b"),
            (
                3,
                NoDockOnFace {
                    face: Dir::PosZ,
                    ..
                }
            )
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\nmodule b 1 0 pitch-y\ndock a b\ndock b a"),
            (4, DuplicateDock { .. })
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\ndock a zz"),
            (2, UnknownModule(_))
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\ndock a a"),
            (2, SelfDock(_))
        ));
        assert!(matches!(
            kind("module a 0 0 pitch-y\nmodule b 5 0 pitch-y"),
            (2, Disconnected { .. })
        ));
        assert!(matches!(kind("# nothing\nname empty\n"), (2, NoModules)));
        assert!(matches!(
            kind("name a\nname b"),
            (2, DuplicateName { first_line: 1 })
        ));
        let many: String = (0..=MAX_MODULES)
            .map(|i| format!("module m{i} {i} 0 pitch-y\n"))
            .collect();
        assert!(matches!(kind(&many), (l, TooManyModules) if l == MAX_MODULES + 1));
    }

    #[test]
    fn error_message_has_file_and_line() {
        let e = parse_robot("name a\nmodule a 0 0 pitch-z", "robots/bad.robot").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("robots/bad.robot:2: unknown orientation 'pitch-z'"),
            "{msg}"
        );
    }

    #[test]
    fn text_round_trip() {
        let r = parse_robot(
            "name l\nmodule a 0 0 pitch-y\nmodule b 1 0 pitch-y\nmodule c 1 1 pitch-x\n",
            "l",
        )
        .unwrap();
        let again = parse_robot(&r.to_text(), "l2").unwrap();
        assert_eq!(again.modules.len(), r.modules.len());
        assert_eq!(again.docks, r.docks);
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn never_panics_on_arbitrary_text(s in "\\PC{0,300}") {
            let _ = parse_robot(&s, "fuzz");
        }

        #[test]
        fn never_panics_on_statement_soup(
            lines in proptest::collection::vec(
                (0..4usize, "[a-c]", -3..4i32, -3..4i32, 0..2i32, 0..5usize), 0..20)
        ) {
            let text: String = lines.iter().map(|(k, l, x, y, z, o)| {
                let orient = ["pitch-y", "pitch-x", "rolled", "rolled-y", "bogus"][*o];
                match k {
                    0 => format!("module {l}{x} {x} {y} {z} {orient}\n"),
                    1 => format!("dock {l}{x} {l}{y}\n"),
                    2 => format!("name {l}\n"),
                    _ => format!("module {l} {x} {y} {orient}\n"),
                }
            }).collect();
            if let Ok(r) = parse_robot(&text, "soup") {
                // A robot that parses is valid and survives a round trip.
                prop_assert!(!r.modules.is_empty());
                let again = parse_robot(&r.to_text(), "again").unwrap();
                prop_assert_eq!(again.docks, r.docks);
            }
        }
    }
}
