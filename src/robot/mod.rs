//! Robot descriptions: modules on an integer grid, their orientations and docks (method §2, §3).
//!
//! This is the robot's *body*, independent of any physics engine: [`crate::sim`] turns it into
//! a scene. Modules are numbered in file order from 0 ([`ModuleId`]); every output uses those
//! numbers.

mod builtin;
pub mod edit;
mod parse;

pub use builtin::{builtin, builtin_names, BUILTIN_ROBOTS};
pub use parse::{parse_robot, ParseError, ParseErrorKind, MAX_MODULES};

use serde::{Deserialize, Serialize};
use std::fmt;

/// Edge of a module, in metres: one **unit** (method §1).
pub const MODULE_SIZE_M: f64 = 0.105;
/// Mass of one module, in kilograms (method §2).
pub const MODULE_MASS_KG: f64 = 1.25;

/// The index of a module in its robot, in file order from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ModuleId(pub usize);

impl fmt::Display for ModuleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// A grid cell, in units. x is forward, z is up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Forward coordinate (units).
    pub x: i32,
    /// Left coordinate (units).
    pub y: i32,
    /// Up coordinate (units); 0 is a module lying on the ground.
    pub z: i32,
}

impl Cell {
    /// The cell one step away in `dir`.
    pub fn neighbour(self, dir: Dir) -> Cell {
        let [dx, dy, dz] = dir.vector();
        Cell {
            x: self.x + dx,
            y: self.y + dy,
            z: self.z + dz,
        }
    }

    /// The direction from `self` to `other` if they share a face.
    pub fn direction_to(self, other: Cell) -> Option<Dir> {
        Dir::ALL.into_iter().find(|&d| self.neighbour(d) == other)
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.x, self.y, self.z)
    }
}

/// One of the six axis directions, in the world frame (or a module's local frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Dir {
    /// +x (forward).
    PosX,
    /// −x (backward).
    NegX,
    /// +y (left).
    PosY,
    /// −y (right).
    NegY,
    /// +z (up).
    PosZ,
    /// −z (down).
    NegZ,
}

impl Dir {
    /// All six directions.
    pub const ALL: [Dir; 6] = [
        Dir::PosX,
        Dir::NegX,
        Dir::PosY,
        Dir::NegY,
        Dir::PosZ,
        Dir::NegZ,
    ];

    /// The unit grid vector of the direction.
    pub fn vector(self) -> [i32; 3] {
        match self {
            Dir::PosX => [1, 0, 0],
            Dir::NegX => [-1, 0, 0],
            Dir::PosY => [0, 1, 0],
            Dir::NegY => [0, -1, 0],
            Dir::PosZ => [0, 0, 1],
            Dir::NegZ => [0, 0, -1],
        }
    }

    /// The opposite direction.
    pub fn opposite(self) -> Dir {
        match self {
            Dir::PosX => Dir::NegX,
            Dir::NegX => Dir::PosX,
            Dir::PosY => Dir::NegY,
            Dir::NegY => Dir::PosY,
            Dir::PosZ => Dir::NegZ,
            Dir::NegZ => Dir::PosZ,
        }
    }

    fn from_vector(v: [i32; 3]) -> Dir {
        match v {
            [1, 0, 0] => Dir::PosX,
            [-1, 0, 0] => Dir::NegX,
            [0, 1, 0] => Dir::PosY,
            [0, -1, 0] => Dir::NegY,
            [0, 0, 1] => Dir::PosZ,
            // The only remaining unit vector: rotations of unit vectors stay unit vectors.
            _ => Dir::NegZ,
        }
    }
}

impl fmt::Display for Dir {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Dir::PosX => "+x",
            Dir::NegX => "-x",
            Dir::PosY => "+y",
            Dir::NegY => "-y",
            Dir::PosZ => "+z",
            Dir::NegZ => "-z",
        })
    }
}

/// One of a module's two rigid L-shaped halves (method §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Half {
    /// The half holding the local −x face and both ±y faces (pierced by the hinge axis).
    A,
    /// The half holding the local +x face.
    B,
}

/// How a module lies. In its local frame the hinge axis is y, half A holds the −x and ±y faces,
/// half B the +x face, and ±z (top and bottom) carry no dock (method §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Orientation {
    /// Flat, hinge along world y: bends arms that leave it along ±x. Local frame = world frame.
    PitchY,
    /// Flat, hinge along world x: bends arms that leave it along ±y (local x → world +y).
    PitchX,
    /// On its side, hinge vertical (a yaw joint), docking along world ±x and ±z
    /// (local y → world +z, local z → world −y).
    RolledX,
    /// On its side, hinge vertical, docking along world ±y and ±z
    /// (local x → world +y, local y → world +z, local z → world +x).
    RolledY,
}

impl Orientation {
    /// Every orientation with its keyword in robot files.
    pub const KEYWORDS: [(&'static str, Orientation); 4] = [
        ("pitch-y", Orientation::PitchY),
        ("pitch-x", Orientation::PitchX),
        ("rolled", Orientation::RolledX),
        ("rolled-y", Orientation::RolledY),
    ];

    /// The keyword of this orientation in robot files.
    pub fn keyword(self) -> &'static str {
        Self::KEYWORDS
            .iter()
            .find(|(_, o)| *o == self)
            .map(|(k, _)| *k)
            .unwrap_or("pitch-y")
    }

    /// The rotation from the module's local frame to the world frame, as a matrix whose
    /// columns are the images of local x, y and z.
    pub fn rotation(self) -> [[i32; 3]; 3] {
        // Rows are world axes, columns local axes: world = R · local.
        match self {
            Orientation::PitchY => [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            // local x → +y, local y → −x, local z → +z (a +90° yaw).
            Orientation::PitchX => [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
            // local x → +x, local y → +z, local z → −y (a +90° roll about x).
            Orientation::RolledX => [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
            // local x → +y, local y → +z, local z → +x (a cyclic permutation of the axes).
            Orientation::RolledY => [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
        }
    }

    /// The local direction that a world direction corresponds to (R⁻¹ = Rᵀ).
    pub fn to_local(self, world: Dir) -> Dir {
        let r = self.rotation();
        let w = world.vector();
        let mut l = [0; 3];
        for (j, lj) in l.iter_mut().enumerate() {
            *lj = (0..3).map(|i| r[i][j] * w[i]).sum();
        }
        Dir::from_vector(l)
    }

    /// The world direction of a local direction.
    pub fn to_world(self, local: Dir) -> Dir {
        let r = self.rotation();
        let l = local.vector();
        let mut w = [0; 3];
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = (0..3).map(|j| r[i][j] * l[j]).sum();
        }
        Dir::from_vector(w)
    }

    /// The world direction of the hinge axis (local +y).
    pub fn hinge_axis(self) -> Dir {
        self.to_world(Dir::PosY)
    }

    /// Which half carries the docking face pointing along world direction `world`, or `None`
    /// when that face carries no dock (top and bottom of the module, method §2).
    pub fn face_half(self, world: Dir) -> Option<Half> {
        match self.to_local(world) {
            Dir::NegX | Dir::PosY | Dir::NegY => Some(Half::A),
            Dir::PosX => Some(Half::B),
            Dir::PosZ | Dir::NegZ => None,
        }
    }
}

impl fmt::Display for Orientation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.keyword())
    }
}

/// One module of a robot.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Module {
    /// The module's label in the robot file (unique in the robot).
    pub label: String,
    /// The grid cell it occupies.
    pub cell: Cell,
    /// How it lies.
    pub orientation: Orientation,
    /// Line of the robot file that declared it (1-based; 0 for robots built in code).
    pub line: usize,
}

/// A rigid dock between a face of one module and the facing face of a neighbour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Dock {
    /// The first module (the smaller id).
    pub a: ModuleId,
    /// The second module.
    pub b: ModuleId,
    /// The direction from `a`'s cell to `b`'s cell, in the world frame.
    pub dir: Dir,
}

/// A half of a module, as an index into a robot's halves (`2·module + half`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct HalfId {
    /// The module.
    pub module: ModuleId,
    /// Which of its halves.
    pub half: Half,
}

impl HalfId {
    fn index(self) -> usize {
        self.module.0 * 2 + usize::from(self.half == Half::B)
    }
}

/// A valid robot: at least one module, distinct cells and labels, docks only between adjacent
/// docking faces, connected. Build one with [`parse_robot`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// Its modules, in file order.
    pub modules: Vec<Module>,
    /// Its docks, sorted by (a, b).
    pub docks: Vec<Dock>,
}

/// The rigid bodies a robot falls into once docked halves are merged (method §2: a dock is rigid).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RigidGroups {
    /// For each half (index `2·module + half`), the body it belongs to.
    pub body_of_half: Vec<usize>,
    /// Number of bodies.
    pub bodies: usize,
}

impl RigidGroups {
    /// The body holding a half.
    pub fn body(&self, half: HalfId) -> usize {
        self.body_of_half[half.index()]
    }
}

impl Robot {
    /// Number of modules.
    pub fn len(&self) -> usize {
        self.modules.len()
    }

    /// True when the robot has no module (never true for a validated robot).
    pub fn is_empty(&self) -> bool {
        self.modules.is_empty()
    }

    /// The docking half of module `m` facing world direction `dir`.
    pub fn face_half(&self, m: ModuleId, dir: Dir) -> Option<Half> {
        self.modules[m.0].orientation.face_half(dir)
    }

    /// The module ids docked to `m`.
    pub fn neighbours(&self, m: ModuleId) -> impl Iterator<Item = ModuleId> + '_ {
        self.docks.iter().filter_map(move |d| {
            if d.a == m {
                Some(d.b)
            } else if d.b == m {
                Some(d.a)
            } else {
                None
            }
        })
    }

    /// True when every module of the robot lies on one grid line (snake, caterpillar): such a
    /// robot has forward and backward primitives only (method §4).
    pub fn is_line(&self) -> bool {
        let first = self.modules[0].cell;
        let same_y = self
            .modules
            .iter()
            .all(|m| m.cell.y == first.y && m.cell.z == first.z);
        let same_x = self
            .modules
            .iter()
            .all(|m| m.cell.x == first.x && m.cell.z == first.z);
        same_x || same_y
    }

    /// Merge docked halves into rigid bodies (union-find over the 2n halves).
    pub fn rigid_groups(&self) -> RigidGroups {
        let n = self.modules.len() * 2;
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for d in &self.docks {
            // Docks are validated: both faces carry a dock.
            let (Some(ha), Some(hb)) = (
                self.face_half(d.a, d.dir),
                self.face_half(d.b, d.dir.opposite()),
            ) else {
                continue;
            };
            let ia = HalfId {
                module: d.a,
                half: ha,
            }
            .index();
            let ib = HalfId {
                module: d.b,
                half: hb,
            }
            .index();
            let (ra, rb) = (find(&mut parent, ia), find(&mut parent, ib));
            if ra != rb {
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
        // Number bodies in order of their first half, so body 0 holds module 0's half A.
        let mut body_of_root = vec![usize::MAX; n];
        let mut body_of_half = vec![0; n];
        let mut bodies = 0;
        for (i, body) in body_of_half.iter_mut().enumerate() {
            let r = find(&mut parent, i);
            if body_of_root[r] == usize::MAX {
                body_of_root[r] = bodies;
                bodies += 1;
            }
            *body = body_of_root[r];
        }
        RigidGroups {
            body_of_half,
            bodies,
        }
    }

    /// Write the robot back in the robot file format (every dock explicit).
    pub fn to_text(&self) -> String {
        let mut s = format!("name {}\n", self.name);
        for m in &self.modules {
            s.push_str(&format!(
                "module {} {} {} {} {}\n",
                m.label, m.cell.x, m.cell.y, m.cell.z, m.orientation
            ));
        }
        for d in &self.docks {
            s.push_str(&format!(
                "dock {} {}\n",
                self.modules[d.a.0].label, self.modules[d.b.0].label
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientations_are_rotations_and_round_trip() {
        for (_, o) in Orientation::KEYWORDS {
            for d in Dir::ALL {
                assert_eq!(o.to_world(o.to_local(d)), d, "{o} {d}");
            }
        }
    }

    #[test]
    fn face_ownership_follows_spec() {
        // Flat pitch-y: −x on A, +x on B, ±y on A, top and bottom no dock.
        let o = Orientation::PitchY;
        assert_eq!(o.face_half(Dir::NegX), Some(Half::A));
        assert_eq!(o.face_half(Dir::PosX), Some(Half::B));
        assert_eq!(o.face_half(Dir::PosY), Some(Half::A));
        assert_eq!(o.face_half(Dir::PosZ), None);
        assert_eq!(o.hinge_axis(), Dir::PosY);
        // Pitch-x bends along ±y.
        let o = Orientation::PitchX;
        assert_eq!(o.hinge_axis(), Dir::NegX);
        assert_eq!(o.face_half(Dir::PosY), Some(Half::B));
        assert_eq!(o.face_half(Dir::NegY), Some(Half::A));
        assert_eq!(o.face_half(Dir::PosZ), None);
        // Rolled: docks along world ±x and ±z, hinge vertical.
        let o = Orientation::RolledX;
        assert_eq!(o.hinge_axis(), Dir::PosZ);
        assert_eq!(o.face_half(Dir::PosX), Some(Half::B));
        assert_eq!(o.face_half(Dir::PosZ), Some(Half::A));
        assert_eq!(o.face_half(Dir::PosY), None);
    }
}
