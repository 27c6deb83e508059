//! What a simulation measures after each step: the robot's position (method §1), poses for
//! drawing, contact statistics, accuracy figures (hinge separation, servo tracking,
//! penetration) and divergence (a run that is no longer physics stops with when and why).

use super::hinge::joint_angle;
use super::{HingeState, Simulation, POSE_FLOATS};
use crate::robot::MODULE_SIZE_M;
use rapier3d::math::Pose;
use rapier3d::prelude::*;
use serde::Serialize;
use std::fmt;

/// What made a simulation diverge.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DivergenceKind {
    /// A body's pose or velocity is NaN or infinite.
    NotFinite {
        /// The body.
        body: usize,
    },
    /// A body left the bounds (too far, or under the ground).
    OutOfBounds {
        /// The body.
        body: usize,
        /// Its position, in metres.
        position: [f64; 3],
    },
    /// A body moves faster than any gait can make it.
    TooFast {
        /// The body.
        body: usize,
        /// Its speed, in m/s.
        speed_m_s: f64,
    },
    /// A hinge came apart.
    TornHinge {
        /// The module.
        module: usize,
        /// Distance between its two anchors, in metres.
        separation_m: f64,
    },
}

/// A simulation that diverged: when and why. Once diverged, a simulation no longer steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// The step at which it was detected.
    pub step: u64,
    /// The time, in seconds.
    pub time_s: f64,
    /// What went wrong.
    #[serde(flatten)]
    pub kind: DivergenceKind,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "simulation diverged at t = {:.3} s (step {}): ",
            self.time_s, self.step
        )?;
        match &self.kind {
            DivergenceKind::NotFinite { body } => write!(f, "body {body} is not finite"),
            DivergenceKind::OutOfBounds { body, position } => write!(
                f,
                "body {body} left the bounds at ({:.2}, {:.2}, {:.2}) m",
                position[0], position[1], position[2]
            ),
            DivergenceKind::TooFast { body, speed_m_s } => {
                write!(f, "body {body} moves at {speed_m_s:.1} m/s")
            }
            DivergenceKind::TornHinge {
                module,
                separation_m,
            } => write!(
                f,
                "the hinge of module {module} came apart by {:.1} mm",
                separation_m * 1e3
            ),
        }
    }
}

/// The accuracy bar for hinges: a trustworthy run keeps every hinge's two anchors within this
/// distance (metres), 1 mm. The physics defaults were chosen to keep it (README, "Step size and
/// solver iterations"); the fitness of gait learning rejects runs that do not.
pub const ACCURACY_BAR_M: f64 = 1e-3;

/// Accuracy figures measured over a run (method §2 accuracy bars).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Accuracy {
    /// The largest distance between a hinge's two anchors, in metres.
    pub max_hinge_separation_m: f64,
    /// The largest |setpoint − angle| of a servo-driven hinge, in radians.
    pub max_tracking_error_rad: f64,
    /// Root mean square of |setpoint − angle| over every healthy hinge and step, in radians.
    pub rms_tracking_error_rad: f64,
    /// The deepest ground penetration seen, in metres (measured with
    /// [`SimParams::track_penetration`], else 0).
    pub max_penetration_m: f64,
    #[serde(skip)]
    pub(super) sum_sq_tracking: f64,
    #[serde(skip)]
    pub(super) tracking_samples: u64,
}

/// What the contact pipeline holds after a step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ContactStats {
    /// Collider pairs the narrow phase tracks (their bounding boxes overlap).
    pub pairs: usize,
    /// Pairs with at least one contact point.
    pub touching_pairs: usize,
    /// Contact manifolds with points.
    pub manifolds: usize,
    /// Contact points.
    pub points: usize,
}

impl Simulation {
    /// The robot's position: the horizontal centre of mass of all modules, in units (method §1).
    pub fn position(&self) -> [f64; 2] {
        let (mut x, mut y, mut mass) = (0.0f64, 0.0f64, 0.0f64);
        for &h in &self.bodies {
            let b = &self.physics.bodies[h];
            let c = b.center_of_mass();
            let m = f64::from(b.mass());
            x += m * f64::from(c.x);
            y += m * f64::from(c.y);
            mass += m;
        }
        [x / mass / MODULE_SIZE_M, y / mass / MODULE_SIZE_M]
    }

    /// Write every body's pose (x, y, z in metres, then qx, qy, qz, qw) into `out`, which must
    /// hold [`POSE_FLOATS`] × [`Self::body_count`] floats.
    pub fn body_poses(&self, out: &mut [f32]) {
        for (o, &h) in out.chunks_exact_mut(POSE_FLOATS).zip(&self.bodies) {
            write_pose(o, self.physics.bodies[h].position());
        }
    }

    /// Write every half's pose (module order, A then B; the pose of the module-centred frame
    /// the half moves with) into `out`, which must hold [`POSE_FLOATS`] × 2 × modules floats.
    pub fn half_poses(&self, out: &mut [f32]) {
        for (i, o) in out
            .chunks_exact_mut(POSE_FLOATS)
            .enumerate()
            .take(self.half_in_body.len())
        {
            let body = self.physics.bodies[self.bodies[self.body_of_half[i]]].position();
            write_pose(o, &(*body * self.half_in_body[i]));
        }
    }

    /// Contact statistics of the last step: what the narrow phase and the solver work on.
    pub fn contact_stats(&self) -> ContactStats {
        let mut st = ContactStats::default();
        for pair in self.physics.narrow_phase.contact_pairs() {
            st.pairs += 1;
            if let PairContacts::Rigid(c) = &pair.contacts {
                let points: usize = c.manifolds.iter().map(|m| m.points.len()).sum();
                if points > 0 {
                    st.touching_pairs += 1;
                    st.manifolds += c.manifolds.iter().filter(|m| !m.points.is_empty()).count();
                    st.points += points;
                }
            }
        }
        st
    }

    /// After a step: accuracy figures and divergence checks.
    pub(super) fn measure(&mut self) {
        let b = &self.physics.bodies;
        let d = &self.params.divergence;
        let time_s = self.time_s();
        let mut found = None;
        for (i, &h) in self.bodies.iter().enumerate() {
            let rb = &b[h];
            let t = rb.translation();
            let v = rb.linvel();
            if !(t.is_finite()
                && v.is_finite()
                && rb.rotation().is_finite()
                && rb.angvel().is_finite())
            {
                found = Some(DivergenceKind::NotFinite { body: i });
                break;
            }
            let (x, y, z) = (f64::from(t.x), f64::from(t.y), f64::from(t.z));
            if libm::hypot(x, y) > d.max_distance_m || z < -0.5 || z > d.max_distance_m {
                found = Some(DivergenceKind::OutOfBounds {
                    body: i,
                    position: [x, y, z],
                });
                break;
            }
            let speed = f64::from(v.length());
            if speed > d.max_speed_m_s {
                found = Some(DivergenceKind::TooFast {
                    body: i,
                    speed_m_s: speed,
                });
                break;
            }
        }
        let acc = &mut self.accuracy;
        for (m, h) in self.hinges.iter_mut().enumerate() {
            let Some(joint) = h.joint.and_then(|j| self.physics.impulse_joints.get(j)) else {
                continue;
            };
            let joint = &joint.data;
            let (p1, p2) = (
                b[self.bodies[h.body1]].position(),
                b[self.bodies[h.body2]].position(),
            );
            let a1 = p1.transform_point(joint.local_frame1.translation);
            let a2 = p2.transform_point(joint.local_frame2.translation);
            let sep = f64::from((a1 - a2).length());
            acc.max_hinge_separation_m = acc.max_hinge_separation_m.max(sep);
            if found.is_none() && sep > d.max_hinge_separation_m {
                found = Some(DivergenceKind::TornHinge {
                    module: m,
                    separation_m: sep,
                });
            }
            let angle = joint_angle(joint, &p1.rotation, &p2.rotation);
            h.angle = angle;
            if h.state == HingeState::Healthy {
                let err = (self.setpoints[m] - angle).abs();
                acc.max_tracking_error_rad = acc.max_tracking_error_rad.max(err);
                acc.sum_sq_tracking += err * err;
                acc.tracking_samples += 1;
            }
        }
        if acc.tracking_samples > 0 {
            acc.rms_tracking_error_rad = (acc.sum_sq_tracking / acc.tracking_samples as f64).sqrt();
        }
        if self.params.track_penetration {
            for pair in self.physics.narrow_phase.contact_pairs_with(self.ground) {
                if let PairContacts::Rigid(c) = &pair.contacts {
                    for m in &c.manifolds {
                        for pt in &m.points {
                            acc.max_penetration_m = acc.max_penetration_m.max(f64::from(-pt.dist));
                        }
                    }
                }
            }
        }
        if let Some(kind) = found {
            self.diverged = Some(Divergence {
                step: self.step,
                time_s,
                kind,
            });
        }
    }
}

fn write_pose(o: &mut [f32], p: &Pose) {
    let t = p.translation;
    let q = p.rotation;
    o.copy_from_slice(&[t.x, t.y, t.z, q.x, q.y, q.z, q.w]);
}
