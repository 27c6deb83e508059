//! The robot file as text an editor changes: the modules a (possibly still invalid) file
//! declares, and the edits the grid editor makes (add, remove, turn a module). Every edit is
//! an edit of the text, line by line, so comments and the rest of the file stay; the parser
//! ([`super::parse_robot`]) stays the judge of validity. Each module line is read by the
//! parser's own statement reader, so a format change is made in one place.

use super::parse::{module_statement, statement};
use super::{Cell, Orientation};
use serde::Serialize;

/// A `module` statement that reads on its own.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ModuleLine {
    /// Its 1-based line in the text.
    pub line: usize,
    /// Its label.
    pub id: String,
    /// Its cell.
    pub x: i32,
    /// Its cell.
    pub y: i32,
    /// Its cell (0: the ground layer).
    pub z: i32,
    /// Its orientation's keyword.
    pub orientation: &'static str,
}

/// The text's lines, split on `\n` only so that joining them gives the text back.
fn lines(text: &str) -> Vec<&str> {
    text.split('\n').collect()
}

/// Every `module` statement of `text` that reads on its own, in file order, whether or not
/// the file as a whole is a valid robot (the grid draws what the user is typing).
pub fn scan_modules(text: &str) -> Vec<ModuleLine> {
    lines(text)
        .iter()
        .enumerate()
        .filter_map(|(i, raw)| {
            let (keyword, args) = statement(raw)?;
            if keyword != "module" {
                return None;
            }
            let (label, Cell { x, y, z }, o) = module_statement(&args).ok()?;
            Some(ModuleLine {
                line: i + 1,
                id: label.to_string(),
                x,
                y,
                z,
                orientation: o.keyword(),
            })
        })
        .collect()
}

/// `text` with a module added in cell (x, y) of the ground layer, hinge pitch-y, on the line
/// after the last module; its label is the first free `m<n>` from the number of modules on.
pub fn add_module(text: &str, x: i32, y: i32) -> String {
    let modules = scan_modules(text);
    let mut n = modules.len();
    while modules.iter().any(|m| m.id == format!("m{n}")) {
        n += 1;
    }
    let mut lines = lines(text);
    let at = modules.last().map_or(lines.len(), |m| m.line);
    let new = format!("module m{n} {x} {y} {}", Orientation::PitchY.keyword());
    lines.insert(at, &new);
    lines.join("\n")
}

/// `text` without module `id`: its line and the dock lines naming it.
pub fn remove_module(text: &str, id: &str) -> String {
    lines(text)
        .into_iter()
        .filter(|raw| match statement(raw) {
            Some(("module", args)) => args.first() != Some(&id),
            Some(("dock", args)) => !args.contains(&id),
            _ => true,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `text` with module `id`'s hinge turned to the next orientation (in the order of
/// [`Orientation::KEYWORDS`]); its comment stays.
pub fn rotate_module(text: &str, id: &str) -> String {
    let Some(m) = scan_modules(text).into_iter().find(|m| m.id == id) else {
        return text.to_string();
    };
    let keywords = Orientation::KEYWORDS;
    let i = keywords
        .iter()
        .position(|(k, _)| *k == m.orientation)
        .unwrap_or(0);
    let next = keywords[(i + 1) % keywords.len()].0;
    let mut lines: Vec<String> = lines(text).into_iter().map(str::to_string).collect();
    let raw = &lines[m.line - 1];
    let (code, comment) = raw
        .split_once('#')
        .map_or((raw.as_str(), None), |(c, r)| (c, Some(r)));
    let mut words: Vec<&str> = code.split_whitespace().collect();
    if let Some(last) = words.last_mut() {
        *last = next;
    }
    let mut turned = words.join(" ");
    if let Some(comment) = comment {
        turned.push_str("  #");
        turned.push_str(comment);
    }
    lines[m.line - 1] = turned;
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{parse_robot, BUILTIN_ROBOTS};

    const TEXT: &str = "name three\nmodule a 0 0 pitch-y  # the middle\n\nmodule b 1 0 rolled\nmodule c -1 0 1 pitch-x\ndock a b\n";

    #[test]
    fn scans_what_the_parser_reads_line_by_line() {
        let m = scan_modules(TEXT);
        let ids: Vec<_> = m
            .iter()
            .map(|m| (m.id.as_str(), m.line, m.x, m.z, m.orientation))
            .collect();
        assert_eq!(
            ids,
            [
                ("a", 2, 0, 0, "pitch-y"),
                ("b", 4, 1, 0, "rolled"),
                ("c", 5, -1, 1, "pitch-x")
            ]
        );
        // A line the parser rejects on its own is not drawn; a file invalid as a whole (two
        // modules in one cell, a disconnected module) still shows every readable line.
        let m = scan_modules("module a 0 0 sideways\nmodule b 0 0 pitch-y\nmodule c 0 0 pitch-y\nmodule d 9 9 pitch-y");
        assert_eq!(
            m.iter().map(|m| m.id.as_str()).collect::<Vec<_>>(),
            ["b", "c", "d"]
        );
        assert_eq!(scan_modules(BUILTIN_ROBOTS[0].1).len(), 9);
    }

    #[test]
    fn edits_keep_the_rest_of_the_text_and_parse() {
        let added = add_module(TEXT, 2, 0);
        assert_eq!(added.lines().nth(5), Some("module m3 2 0 pitch-y"));
        assert!(added.ends_with("dock a b\n"));
        // On a robot that docks by adjacency, an added neighbour joins it.
        let cross = BUILTIN_ROBOTS[0].1;
        let grown = add_module(cross, 3, 0);
        assert_eq!(parse_robot(&grown, "c.robot").unwrap().modules.len(), 10);
        assert_eq!(remove_module(&grown, "m9"), cross);
        let removed = remove_module(&added, "b");
        assert!(!removed.contains("module b") && !removed.contains("dock a b"));
        assert!(removed.contains("# the middle"));
        let turned = rotate_module(TEXT, "a");
        assert!(
            turned.contains("module a 0 0 pitch-x  # the middle"),
            "{turned}"
        );
        // Four turns come back to the orientation it had.
        let mut t = turned.clone();
        for _ in 0..4 {
            t = rotate_module(&t, "a");
        }
        assert_eq!(t, turned);
        assert_eq!(rotate_module(TEXT, "nobody"), TEXT);
        // Labels never collide: m3 is taken, so the next module is m4.
        assert!(add_module(&added, 3, 0).contains("module m4 3 0 pitch-y"));
    }
}
