//! The simulator: the only module that touches rapier. It turns a [`Robot`] into a physics scene
//! (method §2), steps it under a [`Controller`], injects failures (method §7), snapshots and
//! restores the full state (method §6.3, E3.4–E3.5) and detects divergence.
//!
//! Docked halves are merged into one rigid body with a compound collider, so docks are exact;
//! each module's hinge is a revolute impulse joint between the bodies of its two halves, driven
//! by a speed- and torque-limited position servo.
//!
//! (About 900 lines of code: [`Simulation`]'s building, stepping, failures, snapshots,
//! divergence and accuracy all read and write the same private rapier state, so they stay in
//! one file; the parameters, scene, MJCF export and wire format are in their own.)

pub mod mjcf;
mod params;
pub mod scene;
#[cfg(feature = "snapshots")]
mod wire;

pub use params::{DivergenceParams, ServoParams, SimParams, MIN_DT_S};

use crate::cpg::{Controller, HINGE_RANGE};
use crate::failure::{Failure, FailureKind, FailureSet};
use crate::robot::{Robot, MODULE_SIZE_M};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;
use serde::Serialize;
use std::fmt;

/// Floats per pose in pose buffers: x, y, z (metres), then the quaternion qx, qy, qz, qw.
pub const POSE_FLOATS: usize = 7;

/// Why a simulation could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A parameter outside its range.
    #[error("simulation parameter {name} = {value} is out of range: expected {expected}")]
    InvalidParam {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// A failure injection time that is negative or not finite.
    #[error("failure time {0} s is out of range: expected a time ≥ 0 s")]
    InvalidFailureTime(f64),
}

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
    sum_sq_tracking: f64,
    #[serde(skip)]
    tracking_samples: u64,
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

/// A healthy or free hinge gets its range limit in the solver only within this many radians of
/// the range's ends. A limit row costs as much as any other of the joint's seven rows, and it is
/// idle everywhere else; the hinge cannot cover 0.3 rad in the steps before the check sees it
/// (that would take 18 rad/s at dt = 1/60 s). Saves 8 % of the instructions per evaluation.
const LIMIT_MARGIN_RAD: f64 = 0.3;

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

/// The full state of a simulation at one step. Restoring it and stepping on is bit-identical
/// to never having stopped.
#[derive(Clone)]
pub struct Snapshot {
    physics: Physics,
    hinges: Vec<Hinge>,
    setpoints: Vec<f64>,
    step: u64,
    clock_epoch: u64,
    pending: Vec<(u64, Failure)>,
    accuracy: Accuracy,
    diverged: Option<Divergence>,
}

impl Snapshot {
    /// The simulation step the snapshot was taken at.
    pub fn step(&self) -> u64 {
        self.step
    }
}

/// Version of the snapshot bytes (feature `planning`); bump when their wire types change.
const WIRE_VERSION: u32 = 1;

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

/// Angle of a revolute joint (rad), as rapier's `RevoluteJoint::angle` but with libm's asin so
/// it is the same bits natively and in wasm.
fn joint_angle(joint: &GenericJoint, rot1: &Rotation, rot2: &Rotation) -> f64 {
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
    /// Build the world: ground, one rigid body per group of docked halves, one hinge per
    /// module; `failures` are present from t = 0 (a fix-joint hinge locks at its initial angle).
    pub fn new(
        robot: &Robot,
        failures: &FailureSet,
        params: &SimParams,
    ) -> Result<Simulation, BuildError> {
        params.validate()?;
        let scene = scene::scene(robot);
        let n = robot.len();
        let mut physics = Physics {
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
        };
        let friction = params.friction as f32;

        // Ground: the half-space z ≤ 0. (A 200 m box was measured too: its contacts with a
        // falling arm separated hinges by up to 5 mm where the half-space's stay under 1 mm.)
        let ground_body = physics.bodies.insert(RigidBodyBuilder::fixed());
        let ground = physics.colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z))
                .friction(friction)
                .user_data(u128::MAX),
            ground_body,
            &mut physics.bodies,
        );

        // One body per group of docked halves, with one compound collider of all its boxes:
        // the broad phase then tracks body pairs, not box pairs (the cross: about 23 pairs per
        // step instead of 200 with a collider per box, 95 instead of 122 ms per evaluation).
        let mut bodies = Vec::with_capacity(scene.bodies.len());
        for (b, body) in scene.bodies.iter().enumerate() {
            let handle = physics.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(vec3(body.origin))
                    .can_sleep(false)
                    .ccd_enabled(false),
            );
            let parts: Vec<(Pose, SharedShape)> = body
                .boxes
                .iter()
                .map(|bx| {
                    let he = vec3(bx.half_extents);
                    (
                        Pose::from_parts(vec3(bx.centre), quat(bx.rotation)),
                        SharedShape::cuboid(he.x, he.y, he.z),
                    )
                })
                .collect();
            // Every box of a body has the same density, so the compound's mass is the sum.
            let volume: f64 = body
                .boxes
                .iter()
                .map(|bx| 8.0 * bx.half_extents.iter().product::<f64>())
                .sum();
            physics.colliders.insert_with_parent(
                ColliderBuilder::compound(parts)
                    .density((body.mass_kg / volume) as f32)
                    .friction(friction)
                    .user_data(b as u128),
                handle,
                &mut physics.bodies,
            );
            bodies.push(handle);
        }
        let half_in_body: Vec<Pose> = scene
            .halves
            .iter()
            .map(|h| Pose::from_parts(vec3(h.centre), quat(h.rotation)))
            .collect();
        let body_of_half: Vec<usize> = scene.halves.iter().map(|h| h.body).collect();

        // Contact exclusions (method §2): bodies holding halves of one module or of docked
        // neighbours never touch.
        let nb = bodies.len();
        if nb < 32 {
            // Exact with collision groups: body i is bit i, the ground bit 31, and each body's
            // filter drops the bits of the bodies it must not touch.
            let mut filter = vec![u32::MAX; nb];
            for &[b1, b2] in &scene.excluded_pairs {
                filter[b1] &= !(1u32 << b2);
                filter[b2] &= !(1u32 << b1);
            }
            for (b, &handle) in bodies.iter().enumerate() {
                let groups = InteractionGroups::new(
                    Group::from_bits_truncate(1 << b),
                    Group::from_bits_truncate(filter[b]),
                    InteractionTestMode::And,
                );
                for &c in physics.bodies[handle].colliders() {
                    if let Some(col) = physics.colliders.get_mut(c) {
                        col.set_collision_groups(groups);
                    }
                }
            }
            if let Some(g) = physics.colliders.get_mut(ground) {
                g.set_collision_groups(InteractionGroups::new(
                    Group::GROUP_32,
                    Group::ALL,
                    InteractionTestMode::And,
                ));
            }
        } else {
            // Too many bodies for 32 group bits: a constraint-free joint per excluded pair makes
            // rapier skip their contacts. (A contact hook would work too, but rapier never
            // recycles the contacts of hooked pairs, ground contacts included.)
            for &[b1, b2] in &scene.excluded_pairs {
                let free = GenericJointBuilder::new(JointAxesMask::empty()).contacts_enabled(false);
                physics
                    .impulse_joints
                    .insert(bodies[b1], bodies[b2], free, true);
            }
        }

        // Hinges: a revolute impulse joint per module between the bodies of its halves. (Multibody
        // joints in reduced coordinates were measured too: exact, but slower per step and no
        // closer to converged gaits; see README.md.)
        let servo = &params.servo;
        let mut hinges = Vec::with_capacity(n);
        for h in &scene.hinges {
            let (b1, b2) = (h.body_a, h.body_b);
            if b1 == b2 {
                hinges.push(Hinge {
                    joint: None,
                    body1: b1,
                    body2: b2,
                    state: HingeState::Locked,
                    angle: 0.0,
                    limited: false,
                });
                continue;
            }
            let anchor = vec3(h.anchor);
            let joint = RevoluteJointBuilder::new(vec3(h.axis))
                .local_anchor1(anchor - vec3(scene.bodies[b1].origin))
                .local_anchor2(anchor - vec3(scene.bodies[b2].origin))
                .limits([HINGE_RANGE.0 as f32, HINGE_RANGE.1 as f32])
                .motor_model(MotorModel::ForceBased)
                .motor(
                    0.0,
                    0.0,
                    servo.stiffness_nm_per_rad as f32,
                    servo.damping_nms_per_rad as f32,
                )
                .motor_max_force(servo.max_torque_nm as f32)
                .contacts_enabled(false);
            let handle = physics
                .impulse_joints
                .insert(bodies[b1], bodies[b2], joint, true);
            hinges.push(Hinge {
                joint: Some(handle),
                body1: b1,
                body2: b2,
                state: HingeState::Healthy,
                angle: 0.0,
                limited: true,
            });
        }

        let integration = IntegrationParameters {
            dt: params.dt_s as f32,
            num_solver_iterations: params.solver_iterations,
            num_internal_pgs_iterations: params.pgs_iterations,
            num_internal_stabilization_iterations: params.stabilization_iterations,
            warmstart_joints: params.warmstart_joints,
            length_unit: params.length_unit_m as f32,
            // No CCD at all, not even rapier's automatic CCD of fast bodies against fixed ones:
            // it was seen to drag jointed bodies off their joints, and nothing here moves fast
            // enough to tunnel through a half-space (the shipped runs give the same bits).
            max_ccd_substeps: 0,
            normalized_prediction_distance: (params.contact_prediction_m / params.length_unit_m)
                as f32,
            contact_recycling: params.contact_recycling,
            contact_softness: SpringCoefficients {
                natural_frequency: params.contact_natural_frequency_hz as f32,
                ..SpringCoefficients::contact_defaults()
            },
            static_contact_softness: SpringCoefficients {
                natural_frequency: params.ground_contact_natural_frequency_hz as f32,
                ..SpringCoefficients::contact_static_defaults()
            },
            ..IntegrationParameters::default()
        };
        let mut sim = Simulation {
            params: params.clone(),
            modules: n,
            physics,
            pipeline: PhysicsPipeline::new(),
            ccd_solver: CCDSolver::new(),
            integration,
            gravity: Vector::new(0.0, 0.0, -params.gravity_m_s2 as f32),
            ground,
            bodies,
            body_of_half,
            half_in_body,
            hinges,
            setpoints: vec![0.0; n],
            targets: vec![0.0; n],
            step: 0,
            clock_epoch: 0,
            pending: Vec::new(),
            accuracy: Accuracy::default(),
            diverged: None,
        };
        for f in failures.iter() {
            sim.inject(*f);
        }
        Ok(sim)
    }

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

    /// Servo: move each healthy setpoint toward the controller's target within the speed limit,
    /// and keep range limits in the solver only near the ends of the range.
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
            if h.state != HingeState::Healthy {
                continue;
            }
            let target = self.targets[m].clamp(HINGE_RANGE.0, HINGE_RANGE.1);
            let delta = (target - self.setpoints[m]).clamp(-max_delta, max_delta);
            self.setpoints[m] += delta;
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

    /// After a step: accuracy figures and divergence checks.
    fn measure(&mut self) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::{Gait, Primitive, SineCpg};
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
