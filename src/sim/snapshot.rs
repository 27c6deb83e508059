//! Snapshots (method §6.3, E3.4–E3.5): the full state of a simulation (rapier's bodies,
//! colliders, joints, broad and narrow phase with their warm-start impulses, plus the servo
//! setpoints, the clock and pending failures), so that continuing from one is bit-identical to
//! never having stopped. Their bytes are in `wire`.

use super::{Accuracy, Divergence, Hinge, Physics, Simulation};
use crate::failure::{Failure, FailureSet};

/// The full state of a simulation at one step. Restoring it and stepping on is bit-identical
/// to never having stopped.
#[derive(Clone)]
pub struct Snapshot {
    pub(super) physics: Physics,
    pub(super) hinges: Vec<Hinge>,
    pub(super) setpoints: Vec<f64>,
    pub(super) step: u64,
    pub(super) clock_epoch: u64,
    pub(super) pending: Vec<(u64, Failure)>,
    pub(super) accuracy: Accuracy,
    pub(super) diverged: Option<Divergence>,
}

impl Snapshot {
    /// The simulation step the snapshot was taken at.
    pub fn step(&self) -> u64 {
        self.step
    }
}

/// Version of the snapshot bytes (feature `planning`); bump when their wire types change.
pub(super) const WIRE_VERSION: u32 = 1;

/// Why bytes are not a snapshot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    /// They do not decode.
    #[error("not a simulation snapshot: {0}")]
    Malformed(String),
    /// Written by another version of the format.
    #[error("snapshot format version {0}, expected {WIRE_VERSION}")]
    Version(u32),
}

impl Simulation {
    /// The full state, to continue from later (method §6.3).
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            physics: self.physics.clone(),
            hinges: self.hinges.clone(),
            setpoints: self.setpoints.clone(),
            step: self.step,
            clock_epoch: self.clock_epoch,
            pending: self.pending.clone(),
            accuracy: self.accuracy.clone(),
            diverged: self.diverged.clone(),
        }
    }

    /// Go back to a snapshot of this simulation.
    pub fn restore(&mut self, s: &Snapshot) {
        self.physics.clone_from(&s.physics);
        self.hinges.clone_from(&s.hinges);
        self.setpoints.clone_from(&s.setpoints);
        self.step = s.step;
        self.clock_epoch = s.clock_epoch;
        self.pending.clone_from(&s.pending);
        self.accuracy.clone_from(&s.accuracy);
        self.diverged.clone_from(&s.diverged);
    }

    /// Take the bodies' state from a snapshot of another world of the same robot (other
    /// friction, servo gains or failures, as a route's walking world is to its planner) and keep
    /// this simulation's model of it: its friction on every collider, its servo gains (the
    /// servos take them at every step), each hinge as `model` says (a hinge the model thinks
    /// healthy is mended, one it thinks broken is broken now) and no failure scheduled.
    pub fn adopt(&mut self, s: &Snapshot, model: &FailureSet) {
        self.restore(s);
        self.pending.clear();
        let friction = self.params.friction as f32;
        for (_, c) in self.physics.colliders.iter_mut() {
            c.set_friction(friction);
        }
        for m in 0..self.hinges.len() {
            let kind = model.iter().find(|f| f.module.0 == m).map(|f| f.kind);
            self.set_hinge(m, kind);
        }
    }
}
