//! The robots shipped in robots/ (method §3), compiled in so the CLI and the browser can name them.

use super::{parse_robot, ParseError, Robot};

/// (name, file text) of every shipped robot, in the order of method §3.
pub const BUILTIN_ROBOTS: [(&str, &str); 6] = [
    ("cross", include_str!("../../robots/cross.robot")),
    ("dog", include_str!("../../robots/dog.robot")),
    ("s-shape", include_str!("../../robots/s-shape.robot")),
    ("snake", include_str!("../../robots/snake.robot")),
    (
        "caterpillar",
        include_str!("../../robots/caterpillar.robot"),
    ),
    ("lizard", include_str!("../../robots/lizard.robot")),
];

/// The names of the shipped robots.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN_ROBOTS.iter().map(|(n, _)| *n)
}

/// Parse a shipped robot by name; `None` when no shipped robot has that name.
pub fn builtin(name: &str) -> Option<Result<Robot, ParseError>> {
    BUILTIN_ROBOTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| parse_robot(text, &format!("robots/{n}.robot")))
}
