//! Stepping: the servo (each setpoint moves toward the controller's target within the
//! speed limit, a PD motor tracks it within the torque limit, method §2), the rapier step, and
//! the measurements after it; failures due at a step happen before it.

use super::{HingeState, Simulation};
use crate::cpg::{Controller, HINGE_RANGE};
use crate::sim::Divergence;
use rapier3d::prelude::*;

/// A healthy or free hinge gets its range limit in the solver only within this many radians of
/// the range's ends. A limit row costs as much as any other of the joint's seven rows, and it is
/// idle everywhere else; the hinge cannot cover 0.3 rad in the steps before the check sees it
/// (that would take 18 rad/s at dt = 1/60 s). Saves 8 % of the instructions per evaluation.
const LIMIT_MARGIN_RAD: f64 = 0.3;

impl Simulation {
    /// Advance one step under `controller`. Returns the divergence if the simulation has
    /// diverged (now or before); a diverged simulation does not move.
    pub fn step<C: Controller + ?Sized>(&mut self, controller: &mut C) -> Result<(), Divergence> {
        if let Some(d) = &self.diverged {
            return Err(d.clone());
        }
        // Failures due at this step happen before it.
        if !self.pending.is_empty() {
            let now = self.step;
            let mut i = 0;
            while i < self.pending.len() {
                if self.pending[i].0 <= now {
                    let (_, f) = self.pending.remove(i);
                    self.inject(f);
                } else {
                    i += 1;
                }
            }
        }

        self.drive_servos(controller);

        self.physics_step();
        self.step += 1;
        self.measure();
        match &self.diverged {
            Some(d) => Err(d.clone()),
            None => Ok(()),
        }
    }

    /// Run `seconds` of simulated time (rounded to whole steps) under `controller`; stops early
    /// on divergence.
    pub fn run<C: Controller + ?Sized>(
        &mut self,
        controller: &mut C,
        seconds: f64,
    ) -> Option<&Divergence> {
        let steps = libm::round(seconds / self.params.dt_s) as u64;
        for _ in 0..steps {
            if self.step(controller).is_err() {
                break;
            }
        }
        self.diverged.as_ref()
    }

    /// Servo: move each setpoint toward the controller's target within the speed limit, drive
    /// each healthy hinge's motor toward it, and keep range limits in the solver only near the ends of the range.
    fn drive_servos<C: Controller + ?Sized>(&mut self, controller: &mut C) {
        let dt = self.params.dt_s;
        let t = (self.step + 1 - self.clock_epoch) as f64 * dt;
        controller.targets(t, &mut self.targets);
        let max_delta = self.params.servo.max_speed_rad_s * dt;
        let (stiffness, damping) = (
            self.params.servo.stiffness_nm_per_rad as f32,
            self.params.servo.damping_nms_per_rad as f32,
        );
        for (m, h) in self.hinges.iter_mut().enumerate() {
            let Some(handle) = h.joint else { continue };
            let Some(j) = self.physics.impulse_joints.get_mut(handle, false) else {
                continue;
            };
            let near_limit = h.angle.abs() > HINGE_RANGE.1 - LIMIT_MARGIN_RAD;
            if !matches!(h.state, HingeState::Fixed { .. }) {
                if near_limit && !h.limited {
                    j.data.set_limits(
                        JointAxis::AngX,
                        [HINGE_RANGE.0 as f32, HINGE_RANGE.1 as f32],
                    );
                    h.limited = true;
                } else if !near_limit && h.limited {
                    j.data.limit_axes.remove(JointAxesMask::ANG_X);
                    h.limited = false;
                }
            }
            // A broken hinge's servo still receives its commands (a detector compares them with
            // what the hinge does, `crate::route`); only a healthy one drives its joint.
            let target = self.targets[m].clamp(HINGE_RANGE.0, HINGE_RANGE.1);
            let delta = (target - self.setpoints[m]).clamp(-max_delta, max_delta);
            self.setpoints[m] += delta;
            if h.state != HingeState::Healthy {
                continue;
            }
            j.data.set_motor(
                JointAxis::AngX,
                self.setpoints[m] as f32,
                (delta / dt) as f32,
                stiffness,
                damping,
            );
        }
    }

    /// One rapier step.
    fn physics_step(&mut self) {
        let p = &mut self.physics;
        self.pipeline.step(
            self.gravity,
            &self.integration,
            &mut p.islands,
            &mut p.broad_phase,
            &mut p.narrow_phase,
            &mut p.bodies,
            &mut p.colliders,
            &mut p.impulse_joints,
            &mut p.multibody_joints,
            &mut p.soft_bodies,
            &mut self.ccd_solver,
            &(),
            &(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::{Gait, Primitive, SineCpg};
    use crate::sim::SimParams;
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    /// Counts the allocations of the current thread (tests run in parallel threads).
    struct Counting;

    thread_local! {
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    fn allocations() -> usize {
        ALLOCATIONS.with(Cell::get)
    }

    #[test]
    fn our_part_of_a_step_allocates_nothing() {
        let r = crate::robot::builtin("cross").unwrap().unwrap();
        let failures = crate::failure::FailureSet::parse("3:free", &r).unwrap();
        let mut sim = Simulation::new(&r, &failures, &SimParams::default()).unwrap();
        let mut cpg = SineCpg::new(Gait::travelling_wave(&r, Primitive::Forward));
        sim.run(&mut cpg, 2.0);
        let (mut ours, mut physics) = (0, 0);
        for _ in 0..300 {
            let a0 = allocations();
            sim.drive_servos(&mut cpg);
            let a1 = allocations();
            sim.physics_step();
            let a2 = allocations();
            sim.step += 1;
            sim.measure();
            let a3 = allocations();
            ours += (a1 - a0) + (a3 - a2);
            physics += a2 - a1;
        }
        assert_eq!(ours, 0, "servo and measurement allocated");
        // rapier itself allocates inside its step (about 65 times per step for the cross, seen
        // with rapier 0.36); nothing of ours adds to that.
        assert!(physics > 0, "the counter counts");
    }
}
