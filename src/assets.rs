//! The shipped files, compiled in and looked up in one place: the robots (robots/*.robot), their
//! learned gaits (robots/gaits), the obstacle maps (maps/) and the failure experiments
//! (robots/experiments). The CLI takes a shipped robot's name wherever it takes a file, and the
//! browser has no other files.

use crate::cpg::GaitFile;
use crate::plan::polygon::{parse_map, ObstacleMap};
use crate::robot::{builtin, parse_robot, Robot};
use crate::Result;

pub use crate::robot::{builtin_names, BUILTIN_ROBOTS};

/// Load a robot from file text; `file` names it in errors.
pub fn load_robot(text: &str, file: &str) -> Result<Robot> {
    Ok(parse_robot(text, file)?)
}

/// A shipped robot by name.
pub fn shipped_robot(name: &str) -> Option<Result<Robot>> {
    builtin(name).map(|r| r.map_err(Into::into))
}

/// (name, text) of the shipped experiment files (robots/experiments), compiled in for the
/// browser.
pub const SHIPPED_EXPERIMENTS: [(&str, &str); 5] = [
    (
        "cross",
        include_str!("../robots/experiments/cross.experiment"),
    ),
    ("dog", include_str!("../robots/experiments/dog.experiment")),
    (
        "s-shape",
        include_str!("../robots/experiments/s-shape.experiment"),
    ),
    (
        "tiny",
        include_str!("../robots/experiments/tiny.experiment"),
    ),
    (
        "first-look",
        include_str!("../robots/experiments/first-look.experiment"),
    ),
];

/// (robot name, gait file text) of the shipped gaits (robots/gaits), compiled in so the CLI
/// and the browser can use them by the robot's name.
pub const SHIPPED_GAITS: [(&str, &str); 6] = [
    ("cross", include_str!("../robots/gaits/cross.json")),
    ("dog", include_str!("../robots/gaits/dog.json")),
    ("s-shape", include_str!("../robots/gaits/s-shape.json")),
    ("snake", include_str!("../robots/gaits/snake.json")),
    (
        "caterpillar",
        include_str!("../robots/gaits/caterpillar.json"),
    ),
    ("lizard", include_str!("../robots/gaits/lizard.json")),
];

/// The shipped gaits of a shipped robot, by its name.
pub fn shipped_gaits(name: &str) -> Option<Result<GaitFile, crate::json::JsonError>> {
    SHIPPED_GAITS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| GaitFile::from_json(text, &format!("robots/gaits/{n}.json")))
}

/// (name, file text) of the shipped obstacle maps (maps/).
pub const SHIPPED_MAPS: [(&str, &str); 4] = [
    ("open", include_str!("../maps/open.map")),
    ("wall", include_str!("../maps/wall.map")),
    ("maze", include_str!("../maps/maze.map")),
    ("forest", include_str!("../maps/forest.map")),
];

/// A shipped obstacle map by name.
pub fn shipped_map(name: &str) -> Option<Result<ObstacleMap>> {
    SHIPPED_MAPS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| parse_map(text, &format!("maps/{n}.map")).map_err(Into::into))
}
