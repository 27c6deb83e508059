//! The map file as text an editor changes: what a (possibly still invalid) map shows while the
//! user draws it, and the edits the map editor makes (place the start or the goal, add an
//! obstacle). Every edit is an edit of the text, so comments and the rest of the file stay;
//! [`super::polygon::parse_map`] stays the judge of validity. Each line is read by the
//! parser's own statement reader, so a format change is made in one place.

use super::polygon::{map_statement, MapErrorKind, MapStatement};
use serde::Serialize;

/// What a map's readable lines say, for drawing: every statement that reads on its own, the
/// first of each kind where the format allows one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSketch {
    /// The space, [0, width] × [0, height] (the default 100 × 100 without a size line).
    pub size: [f64; 2],
    /// The start: x, y and heading (radians).
    pub start: Option<[f64; 3]>,
    /// The goal square's centre.
    pub goal: Option<[f64; 2]>,
    /// Each obstacle's vertices.
    pub obstacles: Vec<Vec<[f64; 2]>>,
}

/// The sketch of `text`.
pub fn sketch(text: &str) -> MapSketch {
    let mut out = MapSketch {
        size: [100.0, 100.0],
        start: None,
        goal: None,
        obstacles: Vec::new(),
    };
    let mut sized = false;
    for raw in text.lines() {
        match map_statement(raw) {
            Ok(Some(MapStatement::Size(s))) if !sized => {
                out.size = s;
                sized = true;
            }
            Ok(Some(MapStatement::Start(s))) => {
                out.start.get_or_insert(s);
            }
            Ok(Some(MapStatement::Goal(g))) => {
                out.goal.get_or_insert(g);
            }
            Ok(Some(MapStatement::Obstacle(p))) => out.obstacles.push(p.vertices),
            _ => {}
        }
    }
    out
}

/// `text` with `line` in place of the first statement that starts with `keyword`, or
/// appended when there is none.
fn set_statement(text: &str, keyword: &str, line: &str) -> String {
    let mut lines: Vec<&str> = text.split('\n').collect();
    let first = |raw: &str| {
        raw.split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .next()
            == Some(keyword)
    };
    match lines.iter().position(|raw| first(raw)) {
        Some(i) => lines[i] = line,
        None => lines.push(line),
    }
    lines.join("\n")
}

/// `text` with the start at (x, y), heading in degrees (the file's unit).
pub fn set_start(text: &str, x: f64, y: f64, heading_degrees: f64) -> String {
    set_statement(text, "start", &format!("start {x} {y} {heading_degrees}"))
}

/// `text` with the goal at (x, y).
pub fn set_goal(text: &str, x: f64, y: f64) -> String {
    set_statement(text, "goal", &format!("goal {x} {y}"))
}

/// `text` with an obstacle line appended for the polygon whose vertices are `coordinates`
/// (x y pairs, written two spaces apart). Whether it is a valid obstacle is the parser's to
/// say; coordinates that do not pair up are refused here.
pub fn add_obstacle(text: &str, coordinates: &[f64]) -> Result<String, MapErrorKind> {
    if coordinates.len() % 2 == 1 {
        return Err(MapErrorKind::OddCoordinates(coordinates.len()));
    }
    let vertices: Vec<String> = coordinates
        .chunks(2)
        .map(|c| format!("{} {}", c[0], c[1]))
        .collect();
    Ok(format!("{text}\nobstacle {}", vertices.join("  ")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::polygon::parse_map;

    #[test]
    fn the_sketch_shows_every_readable_line_of_an_invalid_map() {
        // Missing a start and with a broken line: not a map, but what reads is drawn.
        let s =
            sketch("goal 90 90\nobstacle 1 2 3\nobstacle 10 10 20 10 15 20 # a roof\nsize 50 40\n");
        assert_eq!(s.goal, Some([90.0, 90.0]));
        assert_eq!(s.start, None);
        assert_eq!(s.size, [50.0, 40.0]);
        assert_eq!(
            s.obstacles,
            vec![vec![[10.0, 10.0], [20.0, 10.0], [15.0, 20.0]]]
        );
        assert!(parse_map("goal 90 90\n", "m.map").is_err());
    }

    #[test]
    fn edits_give_maps_the_parser_reads() {
        let text = "# a map\nstart 10 10\ngoal 90 90 # there";
        let moved = set_goal(&set_start(text, 20.0, 30.0, 90.0), 80.0, 70.0);
        assert_eq!(moved, "# a map\nstart 20 30 90\ngoal 80 70");
        let m = parse_map(
            &add_obstacle(&moved, &[20.0, 40.0, 30.0, 40.0, 25.0, 50.0]).unwrap(),
            "m.map",
        )
        .unwrap();
        assert_eq!(m.start, [20.0, 30.0, 90f64.to_radians()]);
        assert_eq!(m.goal, [80.0, 70.0]);
        assert_eq!(m.obstacles.len(), 1);
        assert!(add_obstacle("", &[20.0, 40.0, 30.0, 40.0, 25.0, 50.0])
            .unwrap()
            .ends_with("obstacle 20 40  30 40  25 50"));
        assert_eq!(
            add_obstacle("", &[1.0, 2.0, 3.0]),
            Err(MapErrorKind::OddCoordinates(3))
        );
        // No start line yet: one is appended.
        assert_eq!(
            set_start("goal 1 1", 5.0, 5.0, 0.0),
            "goal 1 1\nstart 5 5 0"
        );
    }
}
