//! The simulator: the only module that touches rapier. It turns a [`Robot`] into a physics scene
//! (method §2), steps it under a [`Controller`], injects failures (method §7), snapshots and
//! restores the full state (method §6.3, E3.4–E3.5) and detects divergence.
//!
//! Docked halves are merged into one rigid body with a compound collider, so docks are exact;
//! each module's hinge is a revolute impulse joint between the bodies of its two halves, driven
//! by a speed- and torque-limited position servo.
//!
//! [`Simulation`] and the rapier state it holds are defined here; each of its concerns has its
//! own file over that state: `build` (the scene into rapier), `step` (stepping and the servo),
//! `hinge` (hinge states, failures and mending), `measure` (positions, poses, accuracy and
//! divergence) and `snapshot` (the full state, to continue from). The parameters, scene, MJCF
//! export and wire format are in their own files too.

mod build;
mod hinge;
mod measure;
pub mod mjcf;
mod params;
pub mod scene;
mod snapshot;
mod step;
#[cfg(feature = "snapshots")]
mod wire;

pub use build::BuildError;
pub use hinge::HingeState;
pub use measure::{Accuracy, ContactStats, Divergence, DivergenceKind, ACCURACY_BAR_M};
pub use params::{DivergenceParams, ServoParams, SimParams, MIN_DT_S};
pub use snapshot::{Snapshot, SnapshotError};

use crate::failure::Failure;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;
#[cfg(feature = "snapshots")]
use serde::Serialize;
#[cfg(feature = "snapshots")]
use snapshot::WIRE_VERSION;

/// Floats per pose in pose buffers: x, y, z (metres), then the quaternion qx, qy, qz, qw.
pub const POSE_FLOATS: usize = 7;

#[derive(Debug, Clone)]
struct Hinge {
    joint: Option<ImpulseJointHandle>,
    /// The bodies of half A and half B.
    body1: usize,
    body2: usize,
    state: HingeState,
    /// The angle after the last step, in radians.
    angle: f64,
    /// Whether the joint's range limit is in the solver.
    limited: bool,
}

/// The part of the state rapier owns: everything a snapshot must copy.
#[derive(Clone)]
#[cfg_attr(feature = "snapshots", derive(Serialize, serde::Deserialize))]
struct Physics {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
}

/// A robot in the physics world.
pub struct Simulation {
    params: SimParams,
    modules: usize,
    physics: Physics,
    pipeline: PhysicsPipeline,
    ccd_solver: CCDSolver,
    integration: IntegrationParameters,
    gravity: Vector,
    ground: ColliderHandle,
    bodies: Vec<RigidBodyHandle>,
    body_of_half: Vec<usize>,
    /// Pose of each half's frame (the module centre, oriented as the module) in its body frame.
    half_in_body: Vec<Pose>,
    hinges: Vec<Hinge>,
    setpoints: Vec<f64>,
    targets: Vec<f64>,
    step: u64,
    clock_epoch: u64,
    pending: Vec<(u64, Failure)>,
    accuracy: Accuracy,
    diverged: Option<Divergence>,
}

fn vec3(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn quat(q: [f64; 4]) -> Rotation {
    Rotation::from_xyzw(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32)
}

impl Simulation {
    /// The parameters it was built with.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Number of modules.
    pub fn modules(&self) -> usize {
        self.modules
    }

    /// Number of rigid bodies of the robot (docked halves merged).
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Number of hinges that can move (modules whose halves are in different bodies).
    pub fn hinge_count(&self) -> usize {
        self.hinges.iter().filter(|h| h.joint.is_some()).count()
    }

    /// The state of each module's hinge.
    pub fn hinge_states(&self) -> impl Iterator<Item = HingeState> + '_ {
        self.hinges.iter().map(|h| h.state)
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated time, in seconds.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.params.dt_s
    }

    /// Restart the controller's clock: from now on controllers see t = 0 (a new primitive).
    pub fn restart_clock(&mut self) {
        self.clock_epoch = self.step;
    }

    /// The divergence, once the simulation has diverged.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// Accuracy figures so far.
    pub fn accuracy(&self) -> &Accuracy {
        &self.accuracy
    }
}
