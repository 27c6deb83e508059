//! A robot as a MuJoCo model (MJCF): the same scene the simulator builds ([`scene::scene`]:
//! bodies of merged docked halves, their boxes and masses, the hinges, the contact exclusions),
//! the same servo, friction, gravity and step, written as MuJoCo's XML. It is how the robot
//! moves to a second physics engine: `cosmo export ROBOT --mjcf` writes it, and
//! bench/mujoco_cross.py plays the shipped gaits in MuJoCo from it to check that they do not
//! depend on rapier.
//!
//! MJCF nests bodies in a kinematic tree, so the model is the tree of hinges grown from body 0
//! (a free joint): each child body hangs from its parent on the hinge joining them. A robot
//! whose hinges close a loop of bodies has no such tree and is an error ([`MjcfError`]).
//!
//! Conventions: body `bodyN` is the scene's body N, at its start position and unrotated; its
//! boxes are geoms with their share of the body's mass (one density per body, so MuJoCo's
//! inertia from the geoms is the simulator's); joint `hingeM` is module M's hinge, whose angle
//! is the simulator's hinge angle (half B about the axis relative to half A), limited to ±π/2
//! with armature [`HINGE_ARMATURE_KG_M2`]; actuator `hingeM` is its position servo (kp the
//! servo stiffness, kv its damping, force range ± its torque limit). The servo's speed limit is
//! not in the model: a controller moves the setpoint (the actuator's control) at most
//! [`super::ServoParams::max_speed_rad_s`]. Numbers are written with 9 significant digits, more
//! than the single precision the simulator runs in.

use super::scene::{self, Scene, SceneHinge};
use super::{BuildError, SimParams};
use crate::cpg::HINGE_RANGE;
use crate::robot::Robot;
use std::fmt::Write;

/// The armature (rotor inertia) of every hinge joint, in kg·m²: 0.01, the value of the MuJoCo
/// reference setup the comparison was first made with. The simulator has no such term.
pub const HINGE_ARMATURE_KG_M2: f64 = 0.01;

/// Why a robot cannot be written as MJCF.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MjcfError {
    /// A simulation parameter out of its range.
    #[error(transparent)]
    Params(#[from] BuildError),
    /// A hinge joins two bodies already joined through other hinges: MJCF bodies form a tree,
    /// so a loop of hinges cannot be written.
    #[error(
        "robot {robot}: its hinges do not form a tree: the hinge of module {module} joins bodies \
         {body_a} and {body_b}, already joined through other hinges (MJCF nests bodies in a tree; \
         a loop of hinges would need equality constraints)"
    )]
    HingeLoop {
        /// The robot's name.
        robot: String,
        /// The module whose hinge closes the loop.
        module: usize,
        /// The body holding its half A.
        body_a: usize,
        /// The body holding its half B.
        body_b: usize,
    },
    /// A body no chain of hinges reaches from body 0.
    #[error("robot {robot}: its hinges do not form a tree: body {body} is not reached from body 0 through hinges")]
    Unreachable {
        /// The robot's name.
        robot: String,
        /// The body.
        body: usize,
    },
}

/// `x` as C's `%.{digits}g` (and Python's) writes it: `digits` significant digits, trailing
/// zeros dropped, an exponent only for very small or large magnitudes.
fn g(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let digits = digits.max(1);
    let sci = format!("{:.*e}", digits - 1, x);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if exp < -4 || exp >= digits as i32 {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa), exp.abs())
    } else {
        trim(&format!("{:.*}", (digits as i32 - 1 - exp) as usize, x))
    }
}

/// A vector of numbers with 9 significant digits, space-separated.
fn v(xs: &[f64]) -> String {
    xs.iter().map(|&x| g(x, 9)).collect::<Vec<_>>().join(" ")
}

/// Text for an XML attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The kinematic tree from body 0: each body's children, with the hinge to each, in the order
/// a depth-first walk meets them (a stack; a body's hinges in module order).
fn tree(s: &Scene) -> Result<Vec<Vec<(usize, &SceneHinge)>>, MjcfError> {
    let n = s.bodies.len();
    let hinges: Vec<&SceneHinge> = s.hinges.iter().filter(|h| h.body_a != h.body_b).collect();
    let mut children = vec![Vec::new(); n];
    let mut seen = vec![false; n];
    let mut used = vec![false; hinges.len()];
    let mut stack = Vec::new();
    if n > 0 {
        seen[0] = true;
        stack.push(0);
    }
    while let Some(b) = stack.pop() {
        for (i, h) in hinges.iter().enumerate() {
            let other = if h.body_a == b {
                h.body_b
            } else if h.body_b == b {
                h.body_a
            } else {
                continue;
            };
            if !seen[other] {
                seen[other] = true;
                used[i] = true;
                children[b].push((other, *h));
                stack.push(other);
            }
        }
    }
    if let Some(body) = seen.iter().position(|&s| !s) {
        return Err(MjcfError::Unreachable {
            robot: s.robot.clone(),
            body,
        });
    }
    if let Some(i) = used.iter().position(|&u| !u) {
        let h = hinges[i];
        return Err(MjcfError::HingeLoop {
            robot: s.robot.clone(),
            module: h.module,
            body_a: h.body_a,
            body_b: h.body_b,
        });
    }
    Ok(children)
}

/// Write body `b` (and its subtree) at `depth`, placed relative to its parent's origin.
fn write_body(
    out: &mut String,
    s: &Scene,
    children: &[Vec<(usize, &SceneHinge)>],
    b: usize,
    parent_origin: [f64; 3],
    hinge: Option<&SceneHinge>,
    depth: usize,
) {
    let pad = "  ".repeat(depth);
    let o = s.bodies[b].origin;
    let pos = [
        o[0] - parent_origin[0],
        o[1] - parent_origin[1],
        o[2] - parent_origin[2],
    ];
    let range = format!("{} {}", g(HINGE_RANGE.0, 9), g(HINGE_RANGE.1, 9));
    let _ = writeln!(out, "{pad}<body name=\"body{b}\" pos=\"{}\">", v(&pos));
    match hinge {
        None => {
            let _ = writeln!(out, "{pad}  <freejoint name=\"root\"/>");
        }
        Some(h) => {
            let anchor = [h.anchor[0] - o[0], h.anchor[1] - o[1], h.anchor[2] - o[2]];
            // The joint angle is the hinge angle (B about the axis relative to A): flip the axis
            // when the child holds half A.
            let sign = if b == h.body_b { 1.0 } else { -1.0 };
            let axis = h.axis.map(|a| sign * a);
            let _ = writeln!(
                out,
                "{pad}  <joint name=\"hinge{}\" type=\"hinge\" pos=\"{}\" axis=\"{}\" \
                 range=\"{range}\" limited=\"true\" armature=\"{}\"/>",
                h.module,
                v(&anchor),
                v(&axis),
                g(HINGE_ARMATURE_KG_M2, 9)
            );
        }
    }
    for bx in &s.bodies[b].boxes {
        let [x, y, z, w] = bx.rotation;
        let _ = writeln!(
            out,
            "{pad}  <geom type=\"box\" pos=\"{}\" quat=\"{}\" size=\"{}\" mass=\"{}\"/>",
            v(&bx.centre),
            v(&[w, x, y, z]),
            v(&bx.half_extents),
            g(bx.mass_kg, 9)
        );
    }
    for &(c, h) in &children[b] {
        write_body(out, s, children, c, o, Some(h), depth + 1);
    }
    let _ = writeln!(out, "{pad}</body>");
}

/// The MJCF model of `robot` under `params`: its scene as a MuJoCo body tree on a ground plane,
/// one position-servo actuator per movable hinge (`hingeM`, in module order), the scene's
/// contact exclusions, friction, gravity and time step. Simulation parameters without a MuJoCo
/// counterpart (solver iterations, contact prediction, ...) leave the model as MuJoCo's
/// defaults do.
pub fn mjcf(robot: &Robot, params: &SimParams) -> Result<String, MjcfError> {
    params.validate()?;
    let s = scene::scene(robot);
    let children = tree(&s)?;
    let servo = &params.servo;
    let range = format!("{} {}", g(HINGE_RANGE.0, 9), g(HINGE_RANGE.1, 9));
    let mut out = String::new();
    let _ = writeln!(out, "<mujoco model=\"{}\">", escape(&s.robot));
    let _ = writeln!(
        out,
        "  <!-- CoSMO Lab: one body per group of docked halves, joint and actuator hingeM for \
         module M's hinge (angle: half B about the axis relative to half A); move each \
         actuator's control at most {} rad/s. -->",
        g(servo.max_speed_rad_s, 9)
    );
    out.push_str("  <compiler angle=\"radian\"/>\n");
    let _ = writeln!(
        out,
        "  <option timestep=\"{}\" gravity=\"0 0 {}\"/>",
        g(params.dt_s, 12),
        g(-params.gravity_m_s2, 9)
    );
    let _ = writeln!(
        out,
        "  <default><geom friction=\"{} 0.005 0.0001\"/></default>",
        g(params.friction, 9)
    );
    out.push_str("  <worldbody>\n");
    out.push_str("    <geom name=\"ground\" type=\"plane\" size=\"50 50 0.1\"/>\n");
    if !s.bodies.is_empty() {
        write_body(&mut out, &s, &children, 0, [0.0; 3], None, 2);
    }
    out.push_str("  </worldbody>\n  <actuator>\n");
    for h in s.hinges.iter().filter(|h| h.body_a != h.body_b) {
        let _ = writeln!(
            out,
            "    <position name=\"hinge{m}\" joint=\"hinge{m}\" kp=\"{}\" kv=\"{}\" \
             forcelimited=\"true\" forcerange=\"{} {}\" ctrlrange=\"{range}\"/>",
            g(servo.stiffness_nm_per_rad, 9),
            g(servo.damping_nms_per_rad, 9),
            g(-servo.max_torque_nm, 9),
            g(servo.max_torque_nm, 9),
            m = h.module,
        );
    }
    out.push_str("  </actuator>\n  <contact>\n");
    for [a, b] in &s.excluded_pairs {
        let _ = writeln!(out, "    <exclude body1=\"body{a}\" body2=\"body{b}\"/>");
    }
    out.push_str("  </contact>\n</mujoco>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::MODULE_MASS_KG;

    fn count(xml: &str, tag: &str) -> usize {
        xml.matches(tag).count()
    }

    /// Every value of attribute `name` in `xml`.
    fn attributes(xml: &str, name: &str) -> Vec<String> {
        let key = format!(" {name}=\"");
        xml.split(&key)
            .skip(1)
            .map(|rest| rest.split('"').next().unwrap_or("").to_string())
            .collect()
    }

    #[test]
    fn formats_numbers_like_printf_g() {
        assert_eq!(g(0.0, 9), "0");
        assert_eq!(g(-0.0, 9), "-0");
        assert_eq!(g(40.0, 9), "40");
        assert_eq!(g(0.31500000000000006, 9), "0.315");
        assert_eq!(g(std::f64::consts::FRAC_PI_2, 9), "1.57079633");
        assert_eq!(g(-std::f64::consts::FRAC_PI_2, 9), "-1.57079633");
        assert_eq!(g(1.0 / 60.0, 12), "0.0166666666667");
        assert_eq!(g(1.3877787807814457e-17, 9), "1.38777878e-17");
        assert_eq!(g(0.0001, 9), "0.0001");
        assert_eq!(g(0.00001234, 9), "1.234e-05");
        assert_eq!(g(123456789.0, 9), "123456789");
        assert_eq!(g(1234567890.0, 9), "1.23456789e+09");
        assert_eq!(g(9.9999999999, 9), "10");
    }

    #[test]
    fn cross_model_has_the_scene_bodies_hinges_servos_and_exclusions() {
        let r = crate::robot::builtin("cross").unwrap().unwrap();
        let p = SimParams::default();
        let xml = mjcf(&r, &p).unwrap();
        let s = scene::scene(&r);
        assert_eq!(count(&xml, "<body "), 10);
        assert_eq!(count(&xml, "</body>"), 10);
        assert_eq!(count(&xml, "<freejoint "), 1);
        assert_eq!(count(&xml, "type=\"hinge\""), 9);
        assert_eq!(count(&xml, "<position "), 9);
        assert_eq!(count(&xml, "<geom type=\"box\""), 36);
        assert_eq!(count(&xml, "<exclude "), s.excluded_pairs.len());
        assert!(!s.excluded_pairs.is_empty());
        for [a, b] in &s.excluded_pairs {
            assert!(xml.contains(&format!("<exclude body1=\"body{a}\" body2=\"body{b}\"/>")));
        }
        for m in 0..9 {
            assert!(xml.contains(&format!("<joint name=\"hinge{m}\" ")));
            assert!(xml.contains(&format!("<position name=\"hinge{m}\" joint=\"hinge{m}\" ")));
        }
        let mass: f64 = attributes(&xml, "mass")
            .iter()
            .map(|m| m.parse::<f64>().unwrap())
            .sum();
        assert!((mass - 9.0 * MODULE_MASS_KG).abs() < 1e-6, "{mass}");
        assert!(xml.contains("timestep=\"0.005\""));
        assert!(xml.contains("gravity=\"0 0 -9.81\""));
        assert!(xml.contains("kp=\"40\" kv=\"1\""));
        assert!(xml.contains("forcerange=\"-5 5\""));
        assert!(xml.contains("range=\"-1.57079633 1.57079633\" limited=\"true\" armature=\"0.01\""));
        assert!(xml.contains("<default><geom friction=\"1 0.005 0.0001\"/></default>"));
        assert!(xml.contains("type=\"plane\""));
    }

    #[test]
    fn model_follows_the_parameters() {
        let r = crate::robot::builtin("snake").unwrap().unwrap();
        let mut p = SimParams {
            dt_s: 0.005,
            friction: 0.8,
            ..SimParams::default()
        };
        p.servo.stiffness_nm_per_rad = 100.0;
        p.servo.damping_nms_per_rad = 2.5;
        p.servo.max_torque_nm = 3.0;
        let xml = mjcf(&r, &p).unwrap();
        assert!(xml.contains("timestep=\"0.005\""));
        assert!(xml.contains("friction=\"0.8 0.005 0.0001\""));
        assert!(xml.contains("kp=\"100\" kv=\"2.5\""));
        assert!(xml.contains("forcerange=\"-3 3\""));
        p.dt_s = -1.0;
        assert!(matches!(mjcf(&r, &p), Err(MjcfError::Params(_))));
    }

    #[test]
    fn every_shipped_robot_exports_one_joint_per_movable_hinge() {
        for name in crate::robot::builtin_names() {
            let r = crate::robot::builtin(name).unwrap().unwrap();
            let s = scene::scene(&r);
            let movable = s.hinges.iter().filter(|h| h.body_a != h.body_b).count();
            let xml = mjcf(&r, &SimParams::default()).unwrap();
            assert_eq!(count(&xml, "<body "), s.bodies.len(), "{name}");
            assert_eq!(movable, s.bodies.len() - 1, "{name}");
            assert_eq!(count(&xml, "type=\"hinge\""), movable, "{name}");
            assert_eq!(count(&xml, "<position "), movable, "{name}");
        }
    }

    #[test]
    fn a_loop_of_hinges_is_an_error() {
        // A 2×2 square: modules 0 and 2 both hinge between the same two bodies.
        let text = "name square\nmodule a 0 0 pitch-y\nmodule b 1 0 pitch-y\n\
                    module c 0 1 pitch-y\nmodule d 1 1 pitch-y\n";
        let r = crate::robot::parse_robot(text, "square.robot").unwrap();
        let err = mjcf(&r, &SimParams::default()).unwrap_err();
        assert!(matches!(err, MjcfError::HingeLoop { .. }), "{err:?}");
        assert!(err.to_string().contains("do not form a tree"), "{err}");
    }
}
