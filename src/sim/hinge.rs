//! Hinge states and joint failures (method §7): a fix-joint locks a hinge at its angle when it
//! breaks, a free-joint loses its motor; failures happen from the start, at a scheduled time,
//! or (for a live view) are set and mended while the robot moves.

use super::{BuildError, Simulation};
use crate::cpg::HINGE_RANGE;
use crate::failure::{Failure, FailureKind, FailureSet};
use rapier3d::math::Rotation;
use rapier3d::prelude::*;
use serde::Serialize;

/// The state of a module's hinge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum HingeState {
    /// Servo-driven.
    Healthy,
    /// Locked at an angle (fix-joint).
    Fixed {
        /// The locked angle, in radians.
        angle_rad: f64,
    },
    /// No torque (free-joint).
    Free,
    /// Both halves sit in one rigid body (a loop of docks locks the hinge): never moves.
    Locked,
}

/// Angle of a revolute joint (rad), as rapier's `RevoluteJoint::angle` but with libm's asin so
/// it is the same bits natively and in wasm.
pub(super) fn joint_angle(joint: &GenericJoint, rot1: &Rotation, rot2: &Rotation) -> f64 {
    let j1 = *rot1 * joint.local_frame1.rotation;
    let j2 = *rot2 * joint.local_frame2.rotation;
    let err = j1.inverse() * j2;
    let a = 2.0 * f64::from(libm::asinf(err.x.clamp(-1.0, 1.0)));
    if j1.dot(j2) < 0.0 {
        -a
    } else {
        a
    }
}

impl Simulation {
    /// Schedule `failures` to happen at `at_s` seconds of simulated time (from the start of the
    /// simulation); at or before the current time they happen now.
    pub fn schedule_failures(
        &mut self,
        failures: &FailureSet,
        at_s: f64,
    ) -> Result<(), BuildError> {
        if !(at_s.is_finite() && at_s >= 0.0) {
            return Err(BuildError::InvalidFailureTime(at_s));
        }
        let step = libm::ceil(at_s / self.params.dt_s - 1e-9).max(0.0) as u64;
        for f in failures.iter() {
            if step <= self.step {
                self.inject(*f);
            } else {
                self.pending.push((step, *f));
            }
        }
        Ok(())
    }

    /// Break a module's hinge now (method §7). A fix-joint locks at the current angle; a
    /// free-joint loses its motor. A hinge already broken or locked by a dock loop is unchanged.
    pub fn inject(&mut self, failure: Failure) {
        let m = failure.module.0;
        let Some(h) = self.hinges.get(m) else { return };
        let (Some(handle), HingeState::Healthy) = (h.joint, h.state) else {
            return;
        };
        let angle = self.hinge_angle(m);
        let Some(data) = self
            .physics
            .impulse_joints
            .get_mut(handle, true)
            .map(|j| &mut j.data)
        else {
            return;
        };
        data.set_motor(JointAxis::AngX, 0.0, 0.0, 0.0, 0.0);
        data.set_motor_max_force(JointAxis::AngX, 0.0);
        self.hinges[m].state = match failure.kind {
            FailureKind::Fix => {
                let a = angle as f32;
                data.set_limits(JointAxis::AngX, [a, a]);
                self.hinges[m].limited = true;
                HingeState::Fixed { angle_rad: angle }
            }
            FailureKind::Free => HingeState::Free,
        };
    }

    /// Set module `m`'s hinge now, for a live view that lets its user break and mend modules
    /// while the robot moves: `Some(kind)` breaks it as [`Simulation::inject`] does (a fix-joint
    /// locks at the current angle; a fix-joint made free is released), `None` mends it (the
    /// servo takes over from the angle the hinge is at, so it does not jump). Any failure still
    /// scheduled for the module is dropped: what the user set now is its state. Not part of the
    /// method (nothing in it repairs a hinge), so the experiments never call it. A hinge locked
    /// by a dock loop, or a module out of range, is unchanged.
    pub fn set_hinge(&mut self, m: usize, failure: Option<FailureKind>) {
        self.pending.retain(|(_, f)| f.module.0 != m);
        let Some(h) = self.hinges.get(m) else { return };
        let (Some(handle), state) = (h.joint, h.state) else {
            return;
        };
        let same = matches!(
            (state, failure),
            (HingeState::Locked, _)
                | (HingeState::Healthy, None)
                | (HingeState::Fixed { .. }, Some(FailureKind::Fix))
                | (HingeState::Free, Some(FailureKind::Free))
        );
        if same {
            return;
        }
        if state != HingeState::Healthy {
            self.mend(m, handle);
        }
        // From healthy, a failure is what `inject` does at any time.
        if let Some(kind) = failure {
            self.inject(Failure {
                module: crate::robot::ModuleId(m),
                kind,
            });
        }
    }

    /// Make a broken hinge healthy again: the full range (drive_servos drops the limit row away
    /// from the ends) and the servo holding the angle the hinge is at.
    fn mend(&mut self, m: usize, handle: ImpulseJointHandle) {
        let angle = self.hinge_angle(m);
        let servo = &self.params.servo;
        let (stiffness, damping, max_torque) = (
            servo.stiffness_nm_per_rad as f32,
            servo.damping_nms_per_rad as f32,
            servo.max_torque_nm as f32,
        );
        let Some(j) = self.physics.impulse_joints.get_mut(handle, true) else {
            return;
        };
        j.data.set_limits(
            JointAxis::AngX,
            [HINGE_RANGE.0 as f32, HINGE_RANGE.1 as f32],
        );
        j.data
            .set_motor(JointAxis::AngX, angle as f32, 0.0, stiffness, damping);
        j.data.set_motor_max_force(JointAxis::AngX, max_torque);
        self.hinges[m].limited = true;
        self.setpoints[m] = angle;
        self.hinges[m].state = HingeState::Healthy;
    }

    /// The current hinge angle of module `m`, in radians (0 for a locked hinge).
    pub fn hinge_angle(&self, m: usize) -> f64 {
        let h = &self.hinges[m];
        let Some(joint) = h.joint.and_then(|j| self.physics.impulse_joints.get(j)) else {
            return 0.0;
        };
        let b = &self.physics.bodies;
        joint_angle(
            &joint.data,
            b[self.bodies[h.body1]].rotation(),
            b[self.bodies[h.body2]].rotation(),
        )
    }

    /// The servo setpoint of module `m` (the speed-limited desired angle), in radians.
    pub fn setpoint(&self, m: usize) -> f64 {
        self.setpoints[m]
    }
}
