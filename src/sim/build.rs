//! Building a simulation (method §2): the scene's bodies, compound colliders, contact
//! exclusions and servo-driven hinges, put into rapier.

use super::{quat, scene, vec3, Accuracy, Hinge, HingeState, Physics, SimParams, Simulation};
use crate::cpg::HINGE_RANGE;
use crate::failure::FailureSet;
use crate::robot::Robot;
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;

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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::Controller;
    use std::collections::BTreeSet;

    /// A line of `n` modules on their sides (vertical hinges), `n + 1` bodies.
    fn line(n: usize) -> Robot {
        let mut text = format!("name line-{n}\n");
        for k in 0..n {
            text += &format!("module m{k} {k} 0 0 rolled\n");
        }
        for k in 1..n {
            text += &format!("dock m{} m{k}\n", k - 1);
        }
        crate::robot::parse_robot(&text, "line.robot").unwrap()
    }

    /// Folds a line into a meander on the ground: hinges +90°, +90°, −90°, −90°, ... turn it
    /// back and forth, and two bodies one body apart along the line (halves of docked
    /// neighbours, an excluded pair) come to lie side by side, flush.
    struct Meander;

    impl Controller for Meander {
        fn targets(&mut self, t_s: f64, out: &mut [f64]) {
            let a = HINGE_RANGE.1 * (t_s / 2.0).min(1.0);
            for (k, o) in out.iter_mut().enumerate() {
                *o = if k % 4 < 2 { a } else { -a };
            }
        }
    }

    /// Body pairs with an active contact now (body indices; the ground as `usize::MAX`).
    fn touching(sim: &Simulation) -> BTreeSet<[usize; 2]> {
        let body = |c: ColliderHandle| {
            usize::try_from(sim.physics.colliders[c].user_data).unwrap_or(usize::MAX)
        };
        sim.physics
            .narrow_phase
            .contact_pairs()
            .filter(|p| p.has_any_active_contact())
            .map(|p| (body(p.collider1), body(p.collider2)))
            .map(|(a, b)| [a.min(b), a.max(b)])
            .collect()
    }

    /// The distance between the colliders of bodies `a` and `b` now (m).
    fn gap(sim: &Simulation, a: usize, b: usize) -> f32 {
        let collider =
            |b: usize| &sim.physics.colliders[sim.physics.bodies[sim.bodies[b]].colliders()[0]];
        let (ca, cb) = (collider(a), collider(b));
        let d =
            rapier3d::parry::query::distance(ca.position(), ca.shape(), cb.position(), cb.shape());
        d.unwrap().distance
    }

    /// Excluded pairs never touch, on the path for few bodies (collision-group bits: a line
    /// of 12 modules, 13 bodies) and on the path for more than 31 (a constraint-free joint per
    /// pair: 34 modules, 35 bodies), while the line folds into a meander that lays excluded
    /// pairs side by side. The test has teeth: excluded pairs come within a millimetre of each
    /// other, and the contacts counted are real (the ground's are among them).
    #[test]
    fn excluded_pairs_never_touch_with_few_bodies_or_many() {
        for n in [12, 34] {
            let robot = line(n);
            let s = scene::scene(&robot);
            assert_eq!(s.bodies.len() > 31, n > 31);
            let excluded: BTreeSet<[usize; 2]> = s.excluded_pairs.iter().copied().collect();
            let mut sim =
                Simulation::new(&robot, &FailureSet::healthy(), &SimParams::default()).unwrap();
            let (mut seen, mut closest) = (0, f32::INFINITY);
            for _ in 0..30 {
                assert!(
                    sim.run(&mut Meander, 0.1).is_none(),
                    "{} diverged",
                    robot.name
                );
                let now = touching(&sim);
                seen += now.len();
                let wrong: Vec<_> = now.intersection(&excluded).collect();
                assert!(
                    wrong.is_empty(),
                    "{}: excluded pairs in contact: {wrong:?}",
                    robot.name
                );
                for &[a, b] in &excluded {
                    closest = closest.min(gap(&sim, a, b));
                }
            }
            assert!(seen >= 30, "{}: no contacts seen", robot.name);
            assert!(
                closest < 1e-3,
                "{}: no excluded pair came side by side: {closest} m",
                robot.name
            );
        }
    }
}
