//! The simulator through its public API: walking, failures, snapshots, divergence, accuracy.

#![cfg(not(target_arch = "wasm32"))]

use cosmo::cpg::{Controller, Gait, Primitive, SineCpg};
use cosmo::failure::{Failure, FailureKind, FailureSet};
use cosmo::learn::{simulate, SimulateRequest};
use cosmo::robot::{builtin, ModuleId, Robot};
use cosmo::sim::{BuildError, SimParams, Simulation, POSE_FLOATS};

fn cross() -> Robot {
    builtin("cross").unwrap().unwrap()
}

/// Holds every hinge at a fixed angle, except that `module` follows `angle_of(t)`.
struct Hold {
    module: usize,
    angle_of: fn(f64) -> f64,
}

impl Controller for Hold {
    fn targets(&mut self, t_s: f64, out: &mut [f64]) {
        out.fill(0.0);
        out[self.module] = (self.angle_of)(t_s);
    }
}

#[test]
fn healthy_cross_walks_with_the_default_gait_within_the_accuracy_bars() {
    let mut req = SimulateRequest::new(cross());
    req.params.track_penetration = true;
    let r = simulate(&req).unwrap();
    assert!(!r.diverged, "{:?}", r.divergence);
    assert!(
        r.progress > 1.0,
        "the cross should walk forward, went {} units",
        r.progress
    );
    assert_eq!(r.steps, (15.0 / req.params.dt_s).round() as u64);
    // method §2 accuracy bars.
    assert!(r.accuracy.max_hinge_separation_m < 1e-3, "{:?}", r.accuracy);
    assert!(r.accuracy.max_penetration_m < 3e-3, "{:?}", r.accuracy);
    // The servo tracks: reported, and small on average.
    assert!(r.accuracy.rms_tracking_error_rad > 0.0);
    assert!(r.accuracy.rms_tracking_error_rad < 0.15, "{:?}", r.accuracy);
}

#[test]
fn the_backward_primitive_moves_the_cross_backward() {
    // Backward only: sideways the default wave does not move the cross at converged physics
    // (−0.08 units to the left in 8 s; at 1/60 s × 9 × 1 it went +0.59 on solver error,
    // docs/physics.md).
    let mut req = SimulateRequest::new(cross());
    req.primitive = Primitive::Backward;
    req.seconds = 8.0;
    let r = simulate(&req).unwrap();
    assert!(r.progress > 0.3, "backward: {} units", r.progress);
}

#[test]
fn fix_joint_keeps_its_angle_and_free_joint_falls_under_gravity() {
    // Module 2 is the tip of the forward arm: lift its outer half to −0.8 rad (negative lifts it
    // off the ground), break it at 2 s, then ask it to go to +0.3 rad. A healthy hinge follows,
    // a fixed one stays, a free one falls back to the ground.
    let r = cross();
    let run = |kind: Option<FailureKind>| {
        let mut sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
        if let Some(kind) = kind {
            let f = FailureSet::new(
                vec![Failure {
                    module: ModuleId(2),
                    kind,
                }],
                &r,
            )
            .unwrap();
            sim.schedule_failures(&f, 2.0).unwrap();
        }
        let mut c = Hold {
            module: 2,
            angle_of: |t| if t < 2.0 { -0.8 } else { 0.3 },
        };
        assert!(sim.run(&mut c, 2.0).is_none());
        let before = sim.hinge_angle(2);
        assert!(sim.run(&mut c, 1.5).is_none());
        (before, sim.hinge_angle(2), sim)
    };
    let (before, healthy_after, _) = run(None);
    assert!(before.abs() > 0.5, "the arm tip lifted: {before}");
    assert!(
        (healthy_after - 0.3).abs() < 0.1,
        "healthy follows: {healthy_after}"
    );

    let (before, fixed_after, sim) = run(Some(FailureKind::Fix));
    assert!(
        (fixed_after - before).abs() < 0.01,
        "fixed stays: {before} → {fixed_after}"
    );
    assert!(matches!(
        sim.hinge_states().nth(2),
        Some(cosmo::sim::HingeState::Fixed { .. })
    ));

    let (before, free_after, _) = run(Some(FailureKind::Free));
    assert!(
        before < -0.5 && free_after.abs() < 0.1,
        "free falls flat: {before} → {free_after}"
    );
}

#[test]
fn a_live_hinge_cycles_through_fix_free_and_mended_while_the_robot_runs() {
    // The app's click cycle on one running simulation: healthy → fix-joint → free-joint →
    // healthy, each change at the current time. Module 2 (the forward arm's tip) is asked for
    // −0.8 rad (lifted) throughout.
    use cosmo::sim::HingeState;
    let r = cross();
    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
    let mut c = Hold {
        module: 2,
        angle_of: |_| -0.8,
    };
    assert!(sim.run(&mut c, 1.5).is_none());
    let lifted = sim.hinge_angle(2);
    assert!(lifted < -0.6, "healthy lifts: {lifted}");
    // Fix-joint: stays where it is even when asked elsewhere.
    sim.set_hinge(2, Some(FailureKind::Fix));
    c.angle_of = |_| 0.5;
    assert!(sim.run(&mut c, 1.0).is_none());
    assert!(
        (sim.hinge_angle(2) - lifted).abs() < 0.01,
        "fixed stays: {}",
        sim.hinge_angle(2)
    );
    assert!(matches!(
        sim.hinge_states().nth(2),
        Some(HingeState::Fixed { .. })
    ));
    // Fix-joint made free: released, it falls flat.
    sim.set_hinge(2, Some(FailureKind::Free));
    assert_eq!(sim.hinge_states().nth(2), Some(HingeState::Free));
    assert!(sim.run(&mut c, 1.5).is_none());
    assert!(
        sim.hinge_angle(2).abs() < 0.1,
        "free falls: {}",
        sim.hinge_angle(2)
    );
    // Mended: the servo takes it where it is asked again.
    c.angle_of = |_| -0.8;
    sim.set_hinge(2, None);
    assert_eq!(sim.hinge_states().nth(2), Some(HingeState::Healthy));
    assert!(sim.run(&mut c, 1.5).is_none());
    assert!(
        (sim.hinge_angle(2) + 0.8).abs() < 0.1,
        "mended follows: {}",
        sim.hinge_angle(2)
    );
    // A failure scheduled for later is dropped by a state set now.
    let f = FailureSet::parse("2:fix", &r).unwrap();
    sim.schedule_failures(&f, sim.time_s() + 0.5).unwrap();
    sim.set_hinge(2, None);
    assert!(sim.run(&mut c, 1.0).is_none());
    assert_eq!(sim.hinge_states().nth(2), Some(HingeState::Healthy));
}

#[test]
fn fix_joint_from_the_start_holds_the_initial_angle() {
    let r = cross();
    let all_fixed: Vec<Failure> = (0..r.len())
        .map(|m| Failure {
            module: ModuleId(m),
            kind: FailureKind::Fix,
        })
        .collect();
    let f = FailureSet::new(all_fixed, &r).unwrap();
    let mut req = SimulateRequest::new(r);
    req.failures = f;
    req.seconds = 4.0;
    let rep = simulate(&req).unwrap();
    assert!(!rep.diverged);
    // Every hinge locked at 0: the default gait cannot move the robot.
    assert!(rep.progress.abs() < 0.05, "{}", rep.progress);
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let r = cross();
    let gait = Gait::travelling_wave(&r, Primitive::Forward);
    let params = SimParams::default();
    let failures = FailureSet::parse("5:free", &r).unwrap();
    let poses = |sim: &Simulation| {
        let mut v = vec![0f32; sim.body_count() * POSE_FLOATS];
        sim.body_poses(&mut v);
        v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>()
    };

    // Straight through: 2 s, with a failure scheduled at 1.5 s.
    let mut straight = Simulation::new(&r, &FailureSet::healthy(), &params).unwrap();
    straight.schedule_failures(&failures, 1.5).unwrap();
    let mut cpg = SineCpg::new(gait.clone());
    straight.run(&mut cpg, 2.0);

    // 1 s, snapshot, wander off for 0.7 s, restore, then the remaining 1 s.
    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &params).unwrap();
    sim.schedule_failures(&failures, 1.5).unwrap();
    let mut cpg = SineCpg::new(gait.clone());
    sim.run(&mut cpg, 1.0);
    let snap = sim.snapshot();
    assert_eq!(snap.step(), (1.0 / params.dt_s).round() as u64);
    sim.run(&mut cpg, 0.7);
    assert_ne!(poses(&sim), poses(&straight));
    sim.restore(&snap);
    sim.run(&mut cpg, 1.0);

    assert_eq!(sim.steps(), straight.steps());
    assert_eq!(poses(&sim), poses(&straight));
    assert_eq!(
        sim.position().map(f64::to_bits),
        straight.position().map(f64::to_bits)
    );
    assert_eq!(
        sim.hinge_states().collect::<Vec<_>>(),
        straight.hinge_states().collect::<Vec<_>>()
    );
}

#[test]
fn divergence_is_reported_as_a_value_and_stops_the_run() {
    let r = cross();
    // An absurd gravity flings the robot into the ground and apart.
    let params = SimParams {
        gravity_m_s2: 1e6,
        ..SimParams::default()
    };
    let mut req = SimulateRequest::new(r.clone());
    req.params = params.clone();
    let rep = simulate(&req).unwrap();
    assert!(rep.diverged);
    let d = rep.divergence.unwrap();
    assert!(
        rep.steps < 1800 && d.step == rep.steps,
        "stopped at the divergence: {d}"
    );
    assert!(d.to_string().contains("diverged at t ="));

    // A diverged simulation refuses to step and keeps its state.
    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &params).unwrap();
    let mut cpg = SineCpg::new(Gait::travelling_wave(&r, Primitive::Forward));
    assert!(sim.run(&mut cpg, 15.0).is_some());
    let steps = sim.steps();
    assert!(sim.step(&mut cpg).is_err());
    assert_eq!(sim.steps(), steps);
}

#[test]
fn bad_parameters_are_clear_errors() {
    let r = cross();
    let p = SimParams {
        dt_s: 0.0,
        ..SimParams::default()
    };
    let e = Simulation::new(&r, &FailureSet::healthy(), &p)
        .err()
        .unwrap();
    assert!(matches!(e, BuildError::InvalidParam { name: "dt_s", .. }));
    assert!(e.to_string().contains("dt_s = 0"));
    let mut p = SimParams::default();
    p.servo.max_torque_nm = f64::NAN;
    assert!(Simulation::new(&r, &FailureSet::healthy(), &p).is_err());

    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
    assert!(sim.schedule_failures(&FailureSet::healthy(), -1.0).is_err());
    let mut req = SimulateRequest::new(r);
    req.gait = Some(Gait::new(vec![0.0, 0.5, 0.0, 0.0], 1).unwrap());
    let e = simulate(&req).unwrap_err();
    assert!(e.to_string().contains("need 36"), "{e}");
}

#[test]
fn the_servo_respects_its_speed_limit() {
    let r = cross();
    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
    let mut c = Hold {
        module: 0,
        angle_of: |_| 1.5,
    };
    let max_step = sim.params().servo.max_speed_rad_s * sim.params().dt_s;
    let mut last = sim.setpoint(0);
    let half_a_second = (0.5 / sim.params().dt_s).round() as usize;
    for _ in 0..half_a_second {
        sim.step(&mut c).unwrap();
        let s = sim.setpoint(0);
        assert!(s - last <= max_step + 1e-12);
        last = s;
    }
    // Half a second at 2π/3 rad/s: π/3 rad.
    assert!((last - std::f64::consts::FRAC_PI_3).abs() < 1e-9, "{last}");
}

#[test]
fn every_shipped_robot_and_primitive_keeps_the_accuracy_bars() {
    // The matrix of README.md ("Step size and solver iterations") at the defaults: every
    // shipped robot, every primitive, 15 s of the default gait.
    for name in cosmo::robot::builtin_names() {
        let r = builtin(name).unwrap().unwrap();
        for &p in Primitive::for_robot(&r) {
            let mut req = SimulateRequest::new(r.clone());
            req.primitive = p;
            req.params.track_penetration = true;
            let e = cosmo::learn::evaluate(&req).unwrap();
            assert!(!e.diverged, "{name} {p}");
            assert!(
                e.accuracy.max_hinge_separation_m < 1e-3,
                "{name} {p}: {:?}",
                e.accuracy
            );
            assert!(
                e.accuracy.max_penetration_m < 4e-3,
                "{name} {p}: {:?}",
                e.accuracy
            );
        }
    }
}

#[test]
fn hinges_stay_within_their_range() {
    // Module 1 raises the forward arm's tip upright; the tip's own hinge (module 2) is free, so
    // gravity folds its outer half over until the range limit (in the solver only near the
    // ends) stops it.
    let r = cross();
    let free = FailureSet::parse("2:free", &r).unwrap();
    let mut sim = Simulation::new(&r, &free, &SimParams::default()).unwrap();
    let mut c = Hold {
        module: 1,
        angle_of: |_| -1.5,
    };
    let mut widest: f64 = 0.0;
    for _ in 0..240 {
        sim.step(&mut c).unwrap();
        widest = widest.max(sim.hinge_angle(2).abs());
    }
    assert!(
        widest > 1.4,
        "the free hinge folded to the end of its range: {widest}"
    );
    assert!(widest < std::f64::consts::FRAC_PI_2 + 0.02, "{widest}");
}

#[test]
fn docks_never_separate() {
    // Docked halves share one rigid body: after a walk, every pair of docked halves still sits
    // exactly one module apart, as at the start.
    let r = builtin("lizard").unwrap().unwrap();
    let mut sim = Simulation::new(&r, &FailureSet::healthy(), &SimParams::default()).unwrap();
    let mut cpg = SineCpg::new(Gait::travelling_wave(&r, Primitive::Forward));
    assert!(sim.run(&mut cpg, 5.0).is_none());
    let mut poses = vec![0f32; 2 * r.len() * POSE_FLOATS];
    sim.half_poses(&mut poses);
    let centre = |m: usize, half: usize| {
        let o = (2 * m + half) * POSE_FLOATS;
        [poses[o], poses[o + 1], poses[o + 2]]
    };
    let mut moved = 0.0f32;
    for d in &r.docks {
        let (ha, hb) = (
            r.face_half(d.a, d.dir).unwrap(),
            r.face_half(d.b, d.dir.opposite()).unwrap(),
        );
        let idx = |h: cosmo::robot::Half| usize::from(h == cosmo::robot::Half::B);
        let (a, b) = (centre(d.a.0, idx(ha)), centre(d.b.0, idx(hb)));
        let dist = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        assert!((dist - 0.105).abs() < 1e-5, "dock {:?}: {dist} m apart", d);
        moved = moved.max((a[0] - r.modules[d.a.0].cell.x as f32 * 0.105).abs());
    }
    assert!(moved > 0.01, "the robot moved, so the check is not vacuous");
}
