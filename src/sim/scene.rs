//! The physical scene of a robot as plain data (method §2): rigid bodies of merged docked halves,
//! their boxes, the hinges between them and the body pairs that never collide. The simulator
//! builds its rapier world from this; the MuJoCo comparison (bench/mujoco_cross.py) and the
//! renderer read the same description (`cosmo scene ROBOT`).

use crate::robot::{Half, HalfId, ModuleId, Robot, MODULE_MASS_KG, MODULE_SIZE_M};
use serde::Serialize;

/// Half the edge of a module, in metres.
pub const HALF_EDGE_M: f64 = MODULE_SIZE_M / 2.0;

/// A box of a half, in its body's frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneBox {
    /// The module it belongs to.
    pub module: usize,
    /// Which half.
    pub half: Half,
    /// Centre in the body frame, in metres.
    pub centre: [f64; 3],
    /// Orientation in the body frame, as a unit quaternion (x, y, z, w).
    pub rotation: [f64; 4],
    /// Half extents along the box's own axes, in metres.
    pub half_extents: [f64; 3],
    /// Mass, in kilograms.
    pub mass_kg: f64,
}

/// A rigid body: one or more docked halves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneBody {
    /// Position of the body frame's origin in the world at the start, in metres (the body frame
    /// is not rotated at the start).
    pub origin: [f64; 3],
    /// Its boxes.
    pub boxes: Vec<SceneBox>,
    /// Total mass, in kilograms.
    pub mass_kg: f64,
}

/// A module's hinge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneHinge {
    /// The module.
    pub module: usize,
    /// The body holding half A.
    pub body_a: usize,
    /// The body holding half B (equal to `body_a` when a loop of docks locks the hinge).
    pub body_b: usize,
    /// The hinge's centre in the world at the start, in metres.
    pub anchor: [f64; 3],
    /// The hinge axis in the world (unit); a positive angle turns half B about it relative to
    /// half A.
    pub axis: [f64; 3],
}

/// Where a half sits in its body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneHalf {
    /// The module.
    pub module: usize,
    /// Which half.
    pub half: Half,
    /// The body holding it.
    pub body: usize,
    /// Position of the module centre in the body frame, in metres.
    pub centre: [f64; 3],
    /// Orientation of the module in the body frame (x, y, z, w).
    pub rotation: [f64; 4],
}

/// A robot's physical scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// The robot's name.
    pub robot: String,
    /// Edge of a module, in metres.
    pub module_size_m: f64,
    /// The rigid bodies.
    pub bodies: Vec<SceneBody>,
    /// One hinge per module, in module order.
    pub hinges: Vec<SceneHinge>,
    /// Every half (module order, A then B).
    pub halves: Vec<SceneHalf>,
    /// Body pairs (smaller first) that never collide: they hold halves of one module or of
    /// docked neighbours (method §2), not counting the two bodies of a hinge, which the hinge
    /// keeps apart anyway.
    pub excluded_pairs: Vec<[usize; 2]>,
}

/// The two boxes of each half's L in the module's local frame: (centre, half extents). Half A is
/// the −x half of the floor plus the upper part of the −x face plate; B mirrors it (method §2: two
/// boxes per half). The top centre is the notch where the hinge mechanism sits. Only the floor
/// box of a lying half touches the ground, half the ground contacts of a plate-plus-foot split
/// of the same L.
pub fn half_boxes(half: Half) -> [([f64; 3], [f64; 3]); 2] {
    let h = HALF_EDGE_M;
    let s = if half == Half::A { -1.0 } else { 1.0 };
    [
        ([s * 0.5 * h, 0.0, -0.5 * h], [0.5 * h, h, 0.5 * h]),
        ([s * 0.75 * h, 0.0, 0.5 * h], [0.25 * h, h, 0.5 * h]),
    ]
}

/// The unit quaternion (x, y, z, w) of a rotation matrix whose entries are −1, 0 or 1.
fn quaternion(r: [[i32; 3]; 3]) -> [f64; 4] {
    let m = |i: usize, j: usize| f64::from(r[i][j]);
    let trace = m(0, 0) + m(1, 1) + m(2, 2);
    if trace > 0.0 {
        let s = (trace + 1.0).sqrt() * 2.0;
        [
            (m(2, 1) - m(1, 2)) / s,
            (m(0, 2) - m(2, 0)) / s,
            (m(1, 0) - m(0, 1)) / s,
            0.25 * s,
        ]
    } else if m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2) {
        let s = (1.0 + m(0, 0) - m(1, 1) - m(2, 2)).sqrt() * 2.0;
        [
            0.25 * s,
            (m(0, 1) + m(1, 0)) / s,
            (m(0, 2) + m(2, 0)) / s,
            (m(2, 1) - m(1, 2)) / s,
        ]
    } else if m(1, 1) > m(2, 2) {
        let s = (1.0 + m(1, 1) - m(0, 0) - m(2, 2)).sqrt() * 2.0;
        [
            (m(0, 1) + m(1, 0)) / s,
            0.25 * s,
            (m(1, 2) + m(2, 1)) / s,
            (m(0, 2) - m(2, 0)) / s,
        ]
    } else {
        let s = (1.0 + m(2, 2) - m(0, 0) - m(1, 1)).sqrt() * 2.0;
        [
            (m(0, 2) + m(2, 0)) / s,
            (m(1, 2) + m(2, 1)) / s,
            0.25 * s,
            (m(1, 0) - m(0, 1)) / s,
        ]
    }
}

fn apply(r: [[i32; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..3).map(|j| f64::from(r[i][j]) * v[j]).sum();
    }
    out
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The centre of module `m` in the world at the start: its cell, lifted so it rests on z = 0.
pub fn module_centre(robot: &Robot, m: usize) -> [f64; 3] {
    let c = robot.modules[m].cell;
    [
        f64::from(c.x) * MODULE_SIZE_M,
        f64::from(c.y) * MODULE_SIZE_M,
        f64::from(c.z) * MODULE_SIZE_M + HALF_EDGE_M,
    ]
}

/// Build the scene of a robot.
pub fn scene(robot: &Robot) -> Scene {
    let groups = robot.rigid_groups();
    let n = robot.len();
    let body_of = |m: usize, half: Half| {
        groups.body(HalfId {
            module: ModuleId(m),
            half,
        })
    };
    // Body origins: the centre of the first module with a half in the body.
    let mut origin: Vec<Option<[f64; 3]>> = vec![None; groups.bodies];
    for m in 0..n {
        for half in [Half::A, Half::B] {
            origin[body_of(m, half)].get_or_insert(module_centre(robot, m));
        }
    }
    let origin: Vec<[f64; 3]> = origin.into_iter().map(|o| o.unwrap_or([0.0; 3])).collect();

    // Uniform density over a half: floor box h·2h·h plus plate h/2·2h·h, 3h³ in all.
    let half_volume = 3.0 * HALF_EDGE_M.powi(3);
    let density = MODULE_MASS_KG / 2.0 / half_volume;
    let mut bodies: Vec<SceneBody> = origin
        .iter()
        .map(|&o| SceneBody {
            origin: o,
            boxes: Vec::new(),
            mass_kg: 0.0,
        })
        .collect();
    let mut halves = Vec::with_capacity(2 * n);
    for m in 0..n {
        let r = robot.modules[m].orientation.rotation();
        let q = quaternion(r);
        let centre = module_centre(robot, m);
        for half in [Half::A, Half::B] {
            let b = body_of(m, half);
            let local = sub(centre, origin[b]);
            halves.push(SceneHalf {
                module: m,
                half,
                body: b,
                centre: local,
                rotation: q,
            });
            for (c, he) in half_boxes(half) {
                let mass = density * 8.0 * he[0] * he[1] * he[2];
                bodies[b].boxes.push(SceneBox {
                    module: m,
                    half,
                    centre: add(local, apply(r, c)),
                    rotation: q,
                    half_extents: he,
                    mass_kg: mass,
                });
                bodies[b].mass_kg += mass;
            }
        }
    }

    let hinges = (0..n)
        .map(|m| SceneHinge {
            module: m,
            body_a: body_of(m, Half::A),
            body_b: body_of(m, Half::B),
            anchor: module_centre(robot, m),
            axis: apply(robot.modules[m].orientation.rotation(), [0.0, 1.0, 0.0]),
        })
        .collect::<Vec<_>>();

    // Contact exclusions: bodies holding halves of one module or of docked neighbours.
    let mut excluded = std::collections::BTreeSet::new();
    let mut exclude_modules = |m1: usize, m2: usize| {
        for h1 in [Half::A, Half::B] {
            for h2 in [Half::A, Half::B] {
                let (b1, b2) = (body_of(m1, h1), body_of(m2, h2));
                if b1 != b2 {
                    excluded.insert([b1.min(b2), b1.max(b2)]);
                }
            }
        }
    };
    for m in 0..n {
        exclude_modules(m, m);
    }
    for d in &robot.docks {
        exclude_modules(d.a.0, d.b.0);
    }
    for h in &hinges {
        excluded.remove(&[h.body_a.min(h.body_b), h.body_a.max(h.body_b)]);
    }

    Scene {
        robot: robot.name.clone(),
        module_size_m: MODULE_SIZE_M,
        bodies,
        hinges,
        halves,
        excluded_pairs: excluded.into_iter().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_of_the_orientations_rotate_like_their_matrices() {
        for (_, o) in crate::robot::Orientation::KEYWORDS {
            let q = quaternion(o.rotation());
            let norm: f64 = q.iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 1e-12);
            // Rotate local y with the quaternion and compare with the matrix's column.
            let [x, y, z, w] = q;
            let v = [0.0, 1.0, 0.0];
            let t = [
                2.0 * (y * v[2] - z * v[1]),
                2.0 * (z * v[0] - x * v[2]),
                2.0 * (x * v[1] - y * v[0]),
            ];
            let rotated = [
                v[0] + w * t[0] + (y * t[2] - z * t[1]),
                v[1] + w * t[1] + (z * t[0] - x * t[2]),
                v[2] + w * t[2] + (x * t[1] - y * t[0]),
            ];
            let expected = apply(o.rotation(), v);
            for i in 0..3 {
                assert!((rotated[i] - expected[i]).abs() < 1e-12, "{o}");
            }
        }
    }

    #[test]
    fn cross_scene_has_spec_masses() {
        let r = crate::robot::builtin("cross").unwrap().unwrap();
        let s = scene(&r);
        assert_eq!(s.bodies.len(), 10);
        let total: f64 = s.bodies.iter().map(|b| b.mass_kg).sum();
        assert!((total - 9.0 * MODULE_MASS_KG).abs() < 1e-9);
        assert_eq!(s.bodies.iter().map(|b| b.boxes.len()).sum::<usize>(), 36);
        // Excluded pairs never include a hinge's own two bodies.
        for h in &s.hinges {
            assert!(!s
                .excluded_pairs
                .contains(&[h.body_a.min(h.body_b), h.body_a.max(h.body_b)]));
        }
        assert!(!s.excluded_pairs.is_empty());
    }
}
