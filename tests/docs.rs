//! The repository explains itself: every relative link in its Markdown resolves to a file in the
//! repository, and nothing points outside it (to notes a clone does not have).

#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The repository's files whose names end in one of `endings` (not the build's or the
/// packages' folders).
fn files(endings: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![PathBuf::from(ROOT)];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                let skip = name.starts_with('.')
                    || [
                        "target",
                        "node_modules",
                        "dist",
                        "test-results",
                        "pkg",
                        "pkg-full",
                    ]
                    .contains(&name.as_str());
                if !skip {
                    dirs.push(path);
                }
            } else if endings.iter().any(|e| name.ends_with(e)) {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The targets of the inline links `[text](target)` of a Markdown text.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].to_string());
        }
    }
    out
}

#[test]
fn every_relative_link_resolves_inside_the_repository() {
    let files = files(&[".md"]);
    assert!(files.iter().any(|f| f.ends_with("docs/method.md")));
    let root = Path::new(ROOT).canonicalize().unwrap();
    let mut broken = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for link in links(&text) {
            let target = link.split('#').next().unwrap().trim();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let path = file.parent().unwrap().join(target);
            match path.canonicalize() {
                Ok(p) if p.starts_with(&root) => {}
                _ => broken.push(format!("{}: {link}", file.display())),
            }
        }
    }
    assert!(broken.is_empty(), "links that do not resolve: {broken:#?}");
}

#[test]
fn nothing_points_at_the_working_notes_outside_the_repository() {
    let mut found = Vec::new();
    for path in files(&[
        ".md", ".rs", ".ts", ".sh", ".html", ".toml", ".mjs", ".js", ".py",
    ]) {
        if path.ends_with("tests/docs.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        if text.contains("../shared") || text.contains("SPEC.md") || text.contains("STYLE.md") {
            found.push(path.display().to_string());
        }
    }
    assert!(
        found.is_empty(),
        "files that point outside the repository: {found:#?}"
    );
}

/// docs/limits.md is the code's table: every limit of `cosmo::limits` is a row with its words
/// and range, and every physics range of `cosmo::limits::PHYSICS` too, so the document cannot
/// drift from what the CLI, node and the browser check.
#[test]
fn the_limits_document_is_the_codes_table() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/limits.md"))
            .unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| l.split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let has = |a: &str, b: &str| rows.iter().any(|r| r.len() > 3 && r[1] == a && r[2] == b);
    for (name, limit) in cosmo::limits::ALL {
        assert!(
            has(limit.what, &limit.to_string()),
            "{name}: docs/limits.md needs the row | {} | {} | ...",
            limit.what,
            limit
        );
    }
    for (field, range) in cosmo::limits::PHYSICS {
        assert!(
            has(field, range),
            "docs/limits.md needs the row | {field} | {range} |"
        );
    }
    let limits_rows = rows
        .iter()
        .filter(|r| r.len() > 4 && r[1] != "quantity" && !r[1].starts_with("---"))
        .count();
    assert_eq!(
        limits_rows,
        cosmo::limits::ALL.len(),
        "a row of docs/limits.md that the code does not have"
    );
}

/// No source file of the core or the CLI outgrows one concern (the house style's bar): at most
/// 600 lines before its unit tests.
#[test]
fn no_source_file_holds_more_than_600_lines_outside_its_tests() {
    let src = Path::new(ROOT).join("src");
    let mut over = Vec::new();
    let sources: Vec<PathBuf> = files(&[".rs"])
        .into_iter()
        .filter(|p| p.starts_with(&src))
        .collect();
    assert!(sources.contains(&src.join("sim/mod.rs")) && sources.len() > 50);
    for path in sources {
        let text = std::fs::read_to_string(&path).unwrap();
        let code = text
            .lines()
            .take_while(|l| !l.starts_with("#[cfg(test)]"))
            .count();
        if code > 600 {
            over.push(format!("{}: {code} lines", path.display()));
        }
    }
    assert!(over.is_empty(), "split along their seams: {over:?}");
}
