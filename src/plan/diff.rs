//! The differential-drive robot of E2.9 (method §6.2): a square robot on two wheels among polygon
//! obstacles. ẋ = R/2·cos φ·(u1 + u2), ẏ = R/2·sin φ·(u1 + u2), φ̇ = R/L·(u1 − u2), u1 the
//! right wheel's speed and u2 the left's (u1 > u2 turns left). Each expansion applies every
//! control of a small discrete set for a fixed time and keeps the collision-free result nearest
//! q_rand.

use super::polygon::ObstacleMap;
use super::rrt::{Problem, Space};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The robot and its controls. Defaults: the thesis's 5 × 5 robot, steps of up to 10 units
/// (with 300 iterations and a 0.05 goal bias, every shipped map's goal is reached for 20 seeds
/// of 20; 5-unit steps reach the open map's in 20 and the wall's in 10).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffDriveParams {
    /// Wheel radius R, in units. Default 1.
    pub wheel_radius: f64,
    /// Distance between the wheels L, in units. Default 5 (the robot's width).
    pub axle: f64,
    /// Side of the square robot, in units. Default 5 (E2.9).
    pub size: f64,
    /// Wheel speed of the controls, rad/s. Default 2.5: 2.5 units/s straight ahead.
    pub wheel_speed: f64,
    /// How long one control is applied, s. Default 4: a 10-unit straight step, a 2 rad turn on
    /// the spot.
    pub duration_s: f64,
    /// Collision checks along a control, every this many seconds. Default 0.1 (every
    /// 0.25 units straight ahead, a twentieth of the robot).
    pub check_every_s: f64,
}

impl Default for DiffDriveParams {
    fn default() -> Self {
        DiffDriveParams {
            wheel_radius: 1.0,
            axle: 5.0,
            size: 5.0,
            wheel_speed: 2.5,
            duration_s: 4.0,
            check_every_s: 0.1,
        }
    }
}

/// A wheel-speed pair (u1 right, u2 left), in multiples of the wheel speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wheels(pub f64, pub f64);

/// The discrete controls: straight on and back, arcs both ways forward and back, and turns on
/// the spot at half speed.
pub const CONTROLS: [Wheels; 8] = [
    Wheels(1.0, 1.0),
    Wheels(-1.0, -1.0),
    Wheels(1.0, 0.5),
    Wheels(0.5, 1.0),
    Wheels(-1.0, -0.5),
    Wheels(-0.5, -1.0),
    Wheels(0.5, -0.5),
    Wheels(-0.5, 0.5),
];

/// The planning problem: a map and a robot.
#[derive(Debug, Clone)]
pub struct DiffDriveProblem {
    /// Obstacles, start and goal.
    pub map: ObstacleMap,
    /// The robot.
    pub robot: DiffDriveParams,
}

impl DiffDriveProblem {
    /// The robot's footprint at a pose (x, y, φ): its four corners.
    pub fn footprint(&self, s: &[f64; 3]) -> [[f64; 2]; 4] {
        let h = self.robot.size / 2.0;
        // libm, not the platform's: the same bits natively and in WebAssembly.
        let (sin, cos) = (libm::sin(s[2]), libm::cos(s[2]));
        [[-h, -h], [h, -h], [h, h], [-h, h]]
            .map(|[a, b]| [s[0] + a * cos - b * sin, s[1] + a * sin + b * cos])
    }

    /// Whether the robot at pose `s` is inside the space and clear of every obstacle.
    pub fn is_free(&self, s: &[f64; 3]) -> bool {
        let corners = self.footprint(s);
        let [w, h] = self.map.size;
        corners
            .iter()
            .all(|c| c[0] >= 0.0 && c[0] <= w && c[1] >= 0.0 && c[1] <= h)
            && self.map.obstacles.iter().all(|o| !o.overlaps(&corners))
    }

    /// The pose after applying `u` for `t` seconds from `s` (E2.9 integrated exactly: a
    /// straight line or a circular arc).
    pub fn pose_after(&self, s: &[f64; 3], u: Wheels, t: f64) -> [f64; 3] {
        let r = &self.robot;
        let (u1, u2) = (u.0 * r.wheel_speed, u.1 * r.wheel_speed);
        let v = r.wheel_radius / 2.0 * (u1 + u2);
        let w = r.wheel_radius / r.axle * (u1 - u2);
        let phi = s[2];
        if w.abs() < 1e-12 {
            return [
                s[0] + v * t * libm::cos(phi),
                s[1] + v * t * libm::sin(phi),
                phi,
            ];
        }
        let phi2 = phi + w * t;
        [
            s[0] + v / w * (libm::sin(phi2) - libm::sin(phi)),
            s[1] - v / w * (libm::cos(phi2) - libm::cos(phi)),
            phi2,
        ]
    }
}

impl Space<2> for DiffDriveProblem {
    type State = [f64; 3];
    type Control = Wheels;

    fn project(&self, s: &[f64; 3]) -> [f64; 2] {
        [s[0], s[1]]
    }

    fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; 2] {
        let [w, h] = self.map.size;
        [rng.random::<f64>() * w, rng.random::<f64>() * h]
    }

    fn controls(&self) -> &[Wheels] {
        &CONTROLS
    }

    fn is_valid(&self, s: &[f64; 3]) -> bool {
        self.is_free(s)
    }

    fn deterministic(&self) -> bool {
        true
    }

    /// The goal square: the robot's size, centred on the map's goal.
    fn in_goal(&self, p: &[f64; 2]) -> bool {
        let h = self.robot.size / 2.0;
        (p[0] - self.map.goal[0]).abs() <= h && (p[1] - self.map.goal[1]).abs() <= h
    }

    fn goal_point(&self) -> Option<[f64; 2]> {
        Some(self.map.goal)
    }
}

impl Problem<2> for DiffDriveProblem {
    // The motion is checked every `check_every_s`; it ends early where it enters the goal
    // square, so a path that crosses the goal between two full steps still reaches it. The
    // result depends only on the start pose and the control (the tree memoises it).
    fn propagate(&self, from: &[f64; 3], _: &[f64; 2], cs: &[Wheels]) -> Vec<Option<[f64; 3]>> {
        let steps = (self.robot.duration_s / self.robot.check_every_s)
            .ceil()
            .max(1.0) as usize;
        cs.iter()
            .map(|&u| {
                for k in 1..=steps {
                    let t = self.robot.duration_s * k as f64 / steps as f64;
                    let pose = self.pose_after(from, u, t);
                    if !self.is_free(&pose) {
                        return None;
                    }
                    if self.in_goal(&[pose[0], pose[1]]) {
                        return Some(pose);
                    }
                }
                Some(self.pose_after(from, u, self.robot.duration_s))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::polygon::parse_map;
    use super::super::rrt::{plan, RrtParams, Status, Termination};
    use super::*;

    #[test]
    fn the_model_moves_as_e2_9_says() {
        let p = DiffDriveProblem {
            map: parse_map("start 50 50\ngoal 90 90\n", "open.map").unwrap(),
            robot: DiffDriveParams::default(),
        };
        let s = [50.0, 50.0, 0.0];
        let straight = p.pose_after(&s, Wheels(1.0, 1.0), 2.0);
        assert!((straight[0] - 55.0).abs() < 1e-12 && straight[1] == 50.0);
        // u1 − u2 = 2.5 rad/s: φ̇ = R/L · 2.5 = 0.5 rad/s.
        let spin = p.pose_after(&s, Wheels(0.5, -0.5), 2.0);
        assert!((spin[0] - 50.0).abs() < 1e-12 && (spin[2] - 1.0).abs() < 1e-12);
        // An arc: the exact solution matches small Euler steps of the ODE.
        let (mut x, mut y, mut phi) = (50.0, 50.0, 0.3f64);
        let (u1, u2) = (2.5, 1.25);
        let dt = 1e-5;
        for _ in 0..200_000 {
            x += dt * 0.5 * phi.cos() * (u1 + u2);
            y += dt * 0.5 * phi.sin() * (u1 + u2);
            phi += dt * (u1 - u2) / 5.0;
        }
        let arc = p.pose_after(&[50.0, 50.0, 0.3], Wheels(1.0, 0.5), 2.0);
        assert!(
            (arc[0] - x).abs() < 1e-3 && (arc[1] - y).abs() < 1e-3,
            "{arc:?} vs {x} {y}"
        );
        assert!(!p.is_free(&[1.0, 50.0, 0.0]), "a corner outside the space");
    }

    #[test]
    fn finds_a_path_around_a_wall_and_never_enters_it() {
        let map = parse_map(
            "start 10 10\ngoal 90 10\nobstacle 45 0  55 0  55 70  45 70\n",
            "wall.map",
        )
        .unwrap();
        let p = DiffDriveProblem {
            map,
            robot: DiffDriveParams::default(),
        };
        // E2.9's budget.
        let params = RrtParams {
            max_iterations: 300,
            max_expansions: 1,
            goal_bias: 0.05,
            seed: 1,
        };
        let t = Termination {
            stop_at_goal: true,
            cancel: None,
        };
        let tree = plan(&p, p.map.start, &params, t, &mut |_| {});
        let Status::Reached { vertex } = tree.status else {
            panic!("{:?} {:?}", tree.status, tree.stats)
        };
        for v in &tree.vertices {
            assert!(p.is_free(&v.state));
        }
        let path = tree.path_to(vertex);
        // Around the wall: the path climbs above its top (y > 70).
        assert!(path.iter().any(|&v| tree.vertices[v].point[1] > 70.0));
        // Replaying the controls from the start lands on the goal vertex.
        let mut s = p.map.start;
        for u in tree.controls_to(vertex) {
            s = p.propagate(&s, &[0.0, 0.0], &[u])[0].unwrap();
        }
        assert_eq!(s, tree.vertices[vertex].state);
        assert!(p.in_goal(&[s[0], s[1]]));
    }
}
