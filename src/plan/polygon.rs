//! Polygons and obstacle maps (method §6.2): simple polygons with a point-in-polygon test, and
//! the map file format the differential-drive planner reads (maps/README.md).
//!
//! ```text
//! # comments run to the end of the line
//! name corridor
//! size 100 100          # optional: the space is [0, 100] × [0, 100] by default
//! start 10 10 0         # x y [heading in degrees]
//! goal 90 90            # centre of the goal square (the robot's size)
//! obstacle 30 0  40 0  40 60  30 60
//! ```

use serde::Serialize;

/// A simple polygon (no two edges cross), vertices in order (either orientation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polygon {
    /// The vertices (x, y), in units.
    pub vertices: Vec<[f64; 2]>,
}

/// Whether segments p1–p2 and q1–q2 share a point.
pub fn segments_intersect(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let on = |o: [f64; 2], a: [f64; 2], p: [f64; 2]| {
        p[0] >= o[0].min(a[0])
            && p[0] <= o[0].max(a[0])
            && p[1] >= o[1].min(a[1])
            && p[1] <= o[1].max(a[1])
    };
    let (d1, d2) = (cross(q1, q2, p1), cross(q1, q2, p2));
    let (d3, d4) = (cross(p1, p2, q1), cross(p1, p2, q2));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(q1, q2, p1))
        || (d2 == 0.0 && on(q1, q2, p2))
        || (d3 == 0.0 && on(p1, p2, q1))
        || (d4 == 0.0 && on(p1, p2, q2))
}

impl Polygon {
    /// The edges, as (start, end) pairs, the last closing the polygon.
    pub fn edges(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Point in polygon by the even-odd rule (a ray to +x crosses the boundary an odd number of
    /// times). Points exactly on the boundary may fall either way.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Two non-adjacent edges that cross, if any (indices of their first vertices).
    pub fn self_intersection(&self) -> Option<(usize, usize)> {
        let n = self.vertices.len();
        let e: Vec<_> = self.edges().collect();
        for i in 0..n {
            for j in (i + 1)..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    // Adjacent edges share a vertex; they overlap only if they fold back.
                    let (a, b) = if j == i + 1 {
                        (e[i], e[j])
                    } else {
                        (e[j], e[i])
                    };
                    let (u, v) = (
                        [a.1[0] - a.0[0], a.1[1] - a.0[1]],
                        [b.1[0] - b.0[0], b.1[1] - b.0[1]],
                    );
                    let cross = u[0] * v[1] - u[1] * v[0];
                    let dot = u[0] * v[0] + u[1] * v[1];
                    if cross == 0.0 && dot < 0.0 {
                        return Some((i, j));
                    }
                    continue;
                }
                if segments_intersect(e[i].0, e[i].1, e[j].0, e[j].1) {
                    return Some((i, j));
                }
            }
        }
        None
    }

    /// Whether this polygon and the convex polygon `other` overlap: a vertex of one inside the
    /// other, or two edges crossing.
    pub fn overlaps(&self, other: &[[f64; 2]]) -> bool {
        let other_poly = Polygon {
            vertices: other.to_vec(),
        };
        other.iter().any(|&p| self.contains(p))
            || self.vertices.iter().any(|&p| other_poly.contains(p))
            || self.edges().any(|(a, b)| {
                other_poly
                    .edges()
                    .any(|(c, d)| segments_intersect(a, b, c, d))
            })
    }
}

/// An obstacle map for the differential-drive robot: the space, start, goal and polygons.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleMap {
    /// Its name.
    pub name: String,
    /// The space is [0, width] × [0, height], in units. Default 100 × 100.
    pub size: [f64; 2],
    /// The robot's start: x, y (units) and heading (radians, from +x).
    pub start: [f64; 3],
    /// The centre of the goal square.
    pub goal: [f64; 2],
    /// The obstacles.
    pub obstacles: Vec<Polygon>,
    /// The line of the file that gives the start (errors about it name it); 0 if none.
    #[serde(skip)]
    pub start_line: usize,
}

/// What is wrong in a map file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapErrorKind {
    /// A line starts with a word the format does not know.
    #[error("unknown statement '{0}': expected name, size, start, goal or obstacle")]
    UnknownStatement(String),
    /// A value that should be a number is not.
    #[error("'{0}' is not a number")]
    BadNumber(String),
    /// A statement with the wrong number of values.
    #[error("{statement} takes {expected}, found {found} values")]
    WrongCount {
        /// The statement.
        statement: &'static str,
        /// What it takes.
        expected: &'static str,
        /// How many values there were.
        found: usize,
    },
    /// An obstacle with fewer than three vertices.
    #[error("an obstacle needs at least 3 vertices, this one has {0}")]
    TooFewVertices(usize),
    /// An obstacle's coordinates do not pair up.
    #[error("an obstacle's coordinates come in x y pairs: {0} numbers is odd")]
    OddCoordinates(usize),
    /// An obstacle whose edges cross.
    #[error("obstacle edges {0} and {1} cross: the polygon intersects itself")]
    SelfIntersecting(usize, usize),
    /// A point outside the space.
    #[error("{what} ({x}, {y}) is outside the space [0, {w}] × [0, {h}]")]
    Outside {
        /// What the point is ("vertex 3", "start").
        what: String,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Space width.
        w: f64,
        /// Space height.
        h: f64,
    },
    /// The robot does not fit at the start: outside the space or on an obstacle.
    #[error("the robot does not fit at the start: it overlaps an obstacle or the edge")]
    StartBlocked,
    /// A statement given twice.
    #[error("{0} is given twice (first on line {1})")]
    Duplicate(&'static str, usize),
    /// A required statement missing.
    #[error("the map has no {0} statement")]
    Missing(&'static str),
    /// A size that is not positive.
    #[error("size must be two positive numbers")]
    BadSize,
}

/// A map file that is not a valid map: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {kind}")]
pub struct MapError {
    /// The file being read.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub kind: MapErrorKind,
}

/// One statement of a map file, read on its own (what it says with the others, such as a
/// statement given twice or a point outside the space, is [`parse_map`]'s to check).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum MapStatement {
    /// `name NAME`
    Name(String),
    /// `size W H`
    Size([f64; 2]),
    /// `start X Y [HEADING°]`, the heading in radians.
    Start([f64; 3]),
    /// `goal X Y`
    Goal([f64; 2]),
    /// `obstacle X Y X Y X Y ...`
    Obstacle(Polygon),
}

/// Read one line of a map file: `None` for a blank or comment line. The one reader of the
/// format's statements, shared by [`parse_map`] and the editor's sketch
/// ([`super::map_edit::sketch`]).
pub(crate) fn map_statement(raw: &str) -> Result<Option<MapStatement>, MapErrorKind> {
    let words: Vec<&str> = raw
        .split('#')
        .next()
        .unwrap_or("")
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|w| !w.is_empty())
        .collect();
    let Some((&keyword, args)) = words.split_first() else {
        return Ok(None);
    };
    let numbers = || -> Result<Vec<f64>, MapErrorKind> {
        args.iter()
            .map(|a| {
                a.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| MapErrorKind::BadNumber(a.to_string()))
            })
            .collect()
    };
    let count = |statement, expected, ok: bool, found| {
        if ok {
            Ok(())
        } else {
            Err(MapErrorKind::WrongCount {
                statement,
                expected,
                found,
            })
        }
    };
    Ok(Some(match keyword {
        "name" => {
            count("name", "one word", args.len() == 1, args.len())?;
            MapStatement::Name(args[0].to_string())
        }
        "size" => {
            let v = numbers()?;
            count("size", "2 numbers", v.len() == 2, v.len())?;
            if !(v[0] > 0.0 && v[1] > 0.0) {
                return Err(MapErrorKind::BadSize);
            }
            MapStatement::Size([v[0], v[1]])
        }
        "start" => {
            let v = numbers()?;
            count(
                "start",
                "x y [heading°]",
                v.len() == 2 || v.len() == 3,
                v.len(),
            )?;
            let heading = v.get(2).copied().unwrap_or(0.0).to_radians();
            MapStatement::Start([v[0], v[1], heading])
        }
        "goal" => {
            let v = numbers()?;
            count("goal", "x y", v.len() == 2, v.len())?;
            MapStatement::Goal([v[0], v[1]])
        }
        "obstacle" => {
            let v = numbers()?;
            if v.len() % 2 == 1 {
                return Err(MapErrorKind::OddCoordinates(v.len()));
            }
            if v.len() < 6 {
                return Err(MapErrorKind::TooFewVertices(v.len() / 2));
            }
            let poly = Polygon {
                vertices: v.chunks(2).map(|c| [c[0], c[1]]).collect(),
            };
            if let Some((a, b)) = poly.self_intersection() {
                return Err(MapErrorKind::SelfIntersecting(a + 1, b + 1));
            }
            MapStatement::Obstacle(poly)
        }
        other => return Err(MapErrorKind::UnknownStatement(other.to_string())),
    }))
}

/// Parse a map file. `file` names it in error messages.
pub fn parse_map(text: &str, file: &str) -> Result<ObstacleMap, MapError> {
    let err = |line: usize, kind| MapError {
        file: file.to_string(),
        line,
        kind,
    };
    let mut name: Option<(String, usize)> = None;
    let mut size: Option<([f64; 2], usize)> = None;
    let mut start: Option<([f64; 3], usize)> = None;
    let mut goal: Option<([f64; 2], usize)> = None;
    let mut obstacles: Vec<(Polygon, usize)> = Vec::new();
    let mut last = 1;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last = line;
        let statement = match map_statement(raw) {
            Ok(Some(s)) => s,
            Ok(None) => continue,
            Err(kind) => return Err(err(line, kind)),
        };
        let twice = |what, first: Option<usize>| match first {
            Some(first) => Err(err(line, MapErrorKind::Duplicate(what, first))),
            None => Ok(()),
        };
        match statement {
            MapStatement::Name(n) => {
                twice("name", name.as_ref().map(|n| n.1))?;
                name = Some((n, line));
            }
            MapStatement::Size(v) => {
                twice("size", size.map(|s| s.1))?;
                size = Some((v, line));
            }
            MapStatement::Start(v) => {
                twice("start", start.map(|s| s.1))?;
                start = Some((v, line));
            }
            MapStatement::Goal(v) => {
                twice("goal", goal.map(|s| s.1))?;
                goal = Some((v, line));
            }
            MapStatement::Obstacle(poly) => obstacles.push((poly, line)),
        }
    }
    let [w, h] = size.map_or([100.0, 100.0], |s| s.0);
    let outside = |what: String, p: [f64; 2], line: usize| {
        if p[0] >= 0.0 && p[0] <= w && p[1] >= 0.0 && p[1] <= h {
            Ok(())
        } else {
            Err(err(
                line,
                MapErrorKind::Outside {
                    what,
                    x: p[0],
                    y: p[1],
                    w,
                    h,
                },
            ))
        }
    };
    for (poly, line) in &obstacles {
        for (k, &p) in poly.vertices.iter().enumerate() {
            outside(format!("vertex {}", k + 1), p, *line)?;
        }
    }
    let (start, start_line) = start.ok_or_else(|| err(last, MapErrorKind::Missing("start")))?;
    outside("start".into(), [start[0], start[1]], start_line)?;
    let (goal, goal_line) = goal.ok_or_else(|| err(last, MapErrorKind::Missing("goal")))?;
    outside("goal".into(), goal, goal_line)?;
    let stem = file
        .rsplit('/')
        .next()
        .unwrap_or(file)
        .trim_end_matches(".map")
        .to_string();
    Ok(ObstacleMap {
        name: name.map_or(stem, |n| n.0),
        size: [w, h],
        start,
        goal,
        obstacles: obstacles.into_iter().map(|(p, _)| p).collect(),
        start_line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, s: f64) -> Polygon {
        Polygon {
            vertices: vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]],
        }
    }

    #[test]
    fn point_in_polygon_and_overlap() {
        let sq = square(0.0, 0.0, 10.0);
        assert!(sq.contains([5.0, 5.0]));
        assert!(!sq.contains([15.0, 5.0]));
        // A concave U: the notch is outside.
        let u = Polygon {
            vertices: vec![
                [0.0, 0.0],
                [30.0, 0.0],
                [30.0, 30.0],
                [20.0, 30.0],
                [20.0, 10.0],
                [10.0, 10.0],
                [10.0, 30.0],
                [0.0, 30.0],
            ],
        };
        assert!(u.contains([5.0, 20.0]) && u.contains([15.0, 5.0]));
        assert!(!u.contains([15.0, 20.0]));
        // A small square in the notch touches nothing; a thin bar crossing the U's arms with no
        // vertex inside it still overlaps.
        assert!(!u.overlaps(&square(12.0, 15.0, 5.0).vertices));
        assert!(u.overlaps(&[[-5.0, 20.0], [35.0, 20.0], [35.0, 21.0], [-5.0, 21.0]]));
        assert!(sq.overlaps(&square(2.0, 2.0, 1.0).vertices));
        assert!(square(2.0, 2.0, 1.0).overlaps(&sq.vertices));
    }

    #[test]
    fn a_good_map_parses() {
        let m = parse_map(
            "# a map\nname corridor\nstart 10 10 90\ngoal 90 90\nobstacle 30 0, 40 0, 40 60, 30 60\n",
            "maps/corridor.map",
        )
        .unwrap();
        assert_eq!(m.name, "corridor");
        assert_eq!(m.size, [100.0, 100.0]);
        assert!((m.start[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(m.obstacles[0].vertices.len(), 4);
        let unnamed = parse_map("start 1 1\ngoal 2 2\n", "dir/open.map").unwrap();
        assert_eq!(unnamed.name, "open");
        // Commas separate coordinates, with or without spaces (the README's rule).
        let commas = parse_map(
            "start 1,1\ngoal 90,90\nobstacle 45,0,55,0,55,70,45,70\n",
            "c.map",
        )
        .unwrap();
        assert_eq!(commas.obstacles[0].vertices[2], [55.0, 70.0]);
        assert_eq!(commas.start_line, 1);
    }

    #[test]
    fn bad_maps_say_what_and_where() {
        let cases: &[(&str, usize, &str)] = &[
            (
                "start 1 1\ngoal 2 2\nobstacle 1 1 2 2\n",
                3,
                "at least 3 vertices, this one has 2",
            ),
            ("start 1 1\ngoal 2 2\nobstacle 1 1 2 2 3\n", 3, "odd"),
            (
                "start 1 1\ngoal 2 2\n\nobstacle 0 0 10 10 10 0 0 10\n",
                4,
                "intersects itself",
            ),
            (
                "start 1 1\ngoal 2 2\nobstacle 0 0 120 0 50 50\n",
                3,
                "vertex 2 (120, 0) is outside",
            ),
            (
                "start 1 1\ngoal 2 2\nobstacle 0 0 x 0 50 50\n",
                3,
                "'x' is not a number",
            ),
            ("start 1 1\nstart 2 2\n", 2, "twice (first on line 1)"),
            (
                "name a\nstart 1 1\nname b\ngoal 2 2\n",
                3,
                "name is given twice (first on line 1)",
            ),
            ("start 1 1\n", 1, "no goal"),
            ("start -1 1\ngoal 2 2\n", 1, "start (-1, 1) is outside"),
            (
                "start 1 1\ngoal 2 2\nwall 1 2 3\n",
                3,
                "unknown statement 'wall'",
            ),
            (
                "start 1 1 1 1\ngoal 2 2\n",
                1,
                "start takes x y [heading°], found 4",
            ),
            ("size 0 10\nstart 1 1\ngoal 2 2\n", 1, "positive"),
        ];
        for (text, line, needle) in cases {
            let e = parse_map(text, "m.map").unwrap_err();
            assert_eq!(e.line, *line, "{text}: {e}");
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("m.map:{line}: ")), "{msg}");
            assert!(msg.contains(needle), "{msg} lacks {needle}");
        }
    }
}
