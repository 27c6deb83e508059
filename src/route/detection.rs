//! The detector's measurement (method §11.3): every single-module failure of a robot, both
//! kinds, on walks in seeded perturbed worlds at seeded failure times, and healthy walks in the
//! same kind of worlds for false alarms. No planning: each walk is one primitive's gait for a
//! while. The walks are listed first ([`DetectionStudy::walks`], each fully specified and
//! independent, so a caller runs them in parallel), then each is run ([`run_walk`]) and the
//! outcomes summed up ([`summarise`]).

use super::{Detection, Detector, DetectorParams, Perturbed, Servos, World};
use crate::cpg::{Gait, SineCpg};
use crate::cpg::{GaitFile, Primitive};
use crate::failure::{Failure, FailureKind, FailureSet};
use crate::robot::{ModuleId, Robot};
use crate::sim::{HingeState, SimParams, Simulation};
use crate::Result;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// What to measure. The defaults are the published study's.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionStudy {
    /// Seed of the worlds, the failure times and the noise.
    pub seed: u64,
    /// Walks per single failure (module and kind), each in its own world with its own
    /// primitive (cycling through the robot's). Default 4.
    pub walks_per_failure: usize,
    /// Healthy walks, for false alarms. Default 50.
    pub healthy_walks: usize,
    /// Seconds of each walk. Default 20.
    pub seconds: f64,
    /// The failure time is drawn uniform in this range (s). Default 4 to 10.
    pub fail_at_s: [f64; 2],
    /// Each world's friction is drawn uniform in this range. Default 0.7 to 1.3.
    pub friction: [f64; 2],
    /// Each world's servo gain factor is drawn uniform in this range. Default 0.8 to 1.2.
    pub servo_gain: [f64; 2],
    /// Each world's setpoint noise (rad) is drawn uniform in this range. Default 0 to 0.05.
    pub noise_rad: [f64; 2],
    /// The model's physics.
    pub params: SimParams,
    /// The detector measured.
    pub detector: DetectorParams,
}

impl Default for DetectionStudy {
    fn default() -> Self {
        DetectionStudy {
            seed: 0,
            walks_per_failure: 4,
            healthy_walks: 50,
            seconds: 20.0,
            fail_at_s: [4.0, 10.0],
            friction: [0.7, 1.3],
            servo_gain: [0.8, 1.2],
            noise_rad: [0.0, 0.05],
            params: SimParams::default(),
            detector: DetectorParams::default(),
        }
    }
}

/// One walk of the study.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyWalk {
    /// The primitive walked.
    pub primitive: Primitive,
    /// The world.
    pub world: World,
    /// The failure ("3:fix"), or "" for a healthy walk.
    pub failure: String,
    /// When it happens (s).
    pub fail_at_s: f64,
    /// The seed of the world's noise.
    pub seed: u64,
}

/// What the detector made of one walk.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkOutcome {
    /// The walk.
    pub walk: StudyWalk,
    /// Every alarm, in order.
    pub alarms: Vec<Detection>,
}

/// A walk without planning, to measure the detector: one gait for a while in a world, failures
/// at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionWalk {
    /// The model's physics (the world's is this with [`World::params`]).
    pub params: SimParams,
    /// The world walked in.
    pub world: World,
    /// What breaks.
    pub failures: FailureSet,
    /// When (s).
    pub fail_at_s: f64,
    /// How long the walk is (s).
    pub seconds: f64,
    /// The seed of the world's noise.
    pub seed: u64,
    /// The detector.
    pub detector: DetectorParams,
}

/// What a failure looks like to a detector on a walk: the robot walks `gait` as `walk` says and
/// the detector's alarms come back. Over every single failure and healthy walks, this is the
/// detector's measurement (docs/results.md, "On the move").
pub fn detect_on_walk(robot: &Robot, gait: &Gait, walk: &DetectionWalk) -> Result<Vec<Detection>> {
    walk.world.validate()?;
    crate::limits::SIMULATE_SECONDS.check("seconds", walk.seconds)?;
    crate::limits::SIMULATE_SECONDS.check("fail_at", walk.fail_at_s)?;
    let dt = walk.params.dt_s;
    let mut sim = Simulation::new(
        robot,
        &FailureSet::healthy(),
        &walk.world.params(&walk.params),
    )?;
    sim.schedule_failures(&walk.failures, walk.fail_at_s)?;
    let mut noise = walk.world.noise(robot.len(), dt, walk.seed);
    let mut servos = Servos::new(&sim);
    let mut det = Detector::new(&sim, walk.detector.clone());
    let mut cpg = SineCpg::new(gait.clone());
    let steps = libm::round(walk.seconds / dt) as u64;
    let mut alarms = Vec::new();
    for _ in 0..steps {
        let mut c = Perturbed {
            inner: &mut cpg,
            noise: &mut noise,
        };
        if sim.step(&mut c).is_err() {
            break;
        }
        alarms.extend(det.observe(sim.time_s(), servos.read(&sim)));
    }
    Ok(alarms)
}

/// The modules of `robot` whose hinge can move (not locked by a loop of docks).
pub(super) fn movable_modules(robot: &Robot, params: &SimParams) -> Result<Vec<usize>> {
    let sim = Simulation::new(robot, &FailureSet::healthy(), params)?;
    Ok(sim
        .hinge_states()
        .enumerate()
        .filter(|(_, s)| *s != HingeState::Locked)
        .map(|(m, _)| m)
        .collect())
}

/// Draw uniform in [lo, hi].
pub(super) fn uniform(rng: &mut ChaCha8Rng, r: [f64; 2]) -> f64 {
    r[0] + rng.random::<f64>() * (r[1] - r[0])
}

impl DetectionStudy {
    /// Every walk of the study for `robot`: its failures (modules whose hinge can move, fix then
    /// free, `walks_per_failure` each), then its healthy walks.
    pub fn walks(&self, robot: &Robot) -> Result<Vec<StudyWalk>> {
        let movable = movable_modules(robot, &self.params)?;
        let primitives = Primitive::for_robot(robot);
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut walks = Vec::new();
        let draw = |rng: &mut ChaCha8Rng, failure: String, i: usize| -> Result<StudyWalk> {
            let world = World {
                friction: uniform(rng, self.friction),
                servo_gain: uniform(rng, self.servo_gain),
                noise_rad: uniform(rng, self.noise_rad),
            };
            world.validate()?;
            Ok(StudyWalk {
                primitive: primitives[i % primitives.len()],
                world,
                failure,
                fail_at_s: uniform(rng, self.fail_at_s),
                seed: rng.random(),
            })
        };
        for kind in [FailureKind::Fix, FailureKind::Free] {
            for &m in &movable {
                let f = FailureSet::new(
                    vec![Failure {
                        module: ModuleId(m),
                        kind,
                    }],
                    robot,
                )?;
                for i in 0..self.walks_per_failure {
                    walks.push(draw(&mut rng, f.to_string(), i)?);
                }
            }
        }
        for i in 0..self.healthy_walks {
            walks.push(draw(&mut rng, String::new(), i)?);
        }
        Ok(walks)
    }
}

/// Run one walk of the study with `robot`'s `gaits`.
pub fn run_walk(
    robot: &Robot,
    gaits: &GaitFile,
    study: &DetectionStudy,
    walk: &StudyWalk,
) -> Result<WalkOutcome> {
    let gait = gaits.gait(walk.primitive, robot.len())?;
    let alarms = detect_on_walk(
        robot,
        &gait,
        &DetectionWalk {
            params: study.params.clone(),
            world: walk.world,
            failures: FailureSet::parse(&walk.failure, robot)?,
            fail_at_s: walk.fail_at_s,
            seconds: study.seconds,
            seed: walk.seed,
            detector: study.detector.clone(),
        },
    )?;
    Ok(WalkOutcome {
        walk: walk.clone(),
        alarms,
    })
}

/// The study's figures, from its outcomes.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionSummary {
    /// Walks with a failure.
    pub failure_walks: usize,
    /// Of those, where the first alarm after the failure named its module and kind, and no
    /// alarm came before it.
    pub correct: usize,
    /// Where the first alarm named another module or kind.
    pub wrong: usize,
    /// Where no alarm came.
    pub missed: usize,
    /// Failure walks with an alarm before the failure (counted as false alarms too).
    pub early_alarms: usize,
    /// Median delay of the correct detections (s).
    pub median_delay_s: f64,
    /// Their worst delay (s).
    pub worst_delay_s: f64,
    /// Healthy walks.
    pub healthy_walks: usize,
    /// Healthy walks with any alarm.
    pub false_alarms: usize,
    /// Correct share per kind: fix, then free (correct, walks).
    pub by_kind: [(usize, usize); 2],
}

/// Sum up outcomes.
pub fn summarise(outcomes: &[WalkOutcome]) -> DetectionSummary {
    let mut s = DetectionSummary {
        failure_walks: 0,
        correct: 0,
        wrong: 0,
        missed: 0,
        early_alarms: 0,
        median_delay_s: 0.0,
        worst_delay_s: 0.0,
        healthy_walks: 0,
        false_alarms: 0,
        by_kind: [(0, 0); 2],
    };
    let mut delays = Vec::new();
    for o in outcomes {
        if o.walk.failure.is_empty() {
            s.healthy_walks += 1;
            s.false_alarms += usize::from(!o.alarms.is_empty());
            continue;
        }
        s.failure_walks += 1;
        let (module, kind) = parse_single(&o.walk.failure);
        let k = usize::from(kind == FailureKind::Free);
        s.by_kind[k].1 += 1;
        let early = o.alarms.iter().any(|a| a.time_s < o.walk.fail_at_s);
        s.early_alarms += usize::from(early);
        match o.alarms.iter().find(|a| a.time_s >= o.walk.fail_at_s) {
            None => s.missed += 1,
            Some(a) if !early && a.module == module && a.kind == kind => {
                s.correct += 1;
                s.by_kind[k].0 += 1;
                delays.push(a.time_s - o.walk.fail_at_s);
            }
            Some(_) => s.wrong += 1,
        }
    }
    delays.sort_by(f64::total_cmp);
    if !delays.is_empty() {
        let n = delays.len();
        s.median_delay_s = if n % 2 == 1 {
            delays[n / 2]
        } else {
            (delays[n / 2 - 1] + delays[n / 2]) / 2.0
        };
        s.worst_delay_s = delays[n - 1];
    }
    s
}

/// "3:fix" as (3, Fix); the study writes only single failures.
fn parse_single(text: &str) -> (usize, FailureKind) {
    let (m, k) = text.split_once(':').unwrap_or((text, "fix"));
    (
        m.parse().unwrap_or(usize::MAX),
        if k == "free" {
            FailureKind::Free
        } else {
            FailureKind::Fix
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_study_lists_every_single_failure_and_sums_up_its_outcomes() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let study = DetectionStudy {
            walks_per_failure: 1,
            healthy_walks: 3,
            ..DetectionStudy::default()
        };
        let walks = study.walks(&robot).unwrap();
        // 9 modules × 2 kinds, then the healthy walks.
        assert_eq!(walks.len(), 9 * 2 + 3);
        assert_eq!(walks[0].failure, "0:fix");
        assert_eq!(walks[9].failure, "0:free");
        assert!(walks[18..].iter().all(|w| w.failure.is_empty()));
        assert!(walks.iter().all(
            |w| (0.7..=1.3).contains(&w.world.friction) && (4.0..=10.0).contains(&w.fail_at_s)
        ));
        assert_eq!(walks, study.walks(&robot).unwrap());
        let alarm = |module, kind, time_s| Detection {
            module,
            kind,
            time_s,
        };
        let outcome = |w: &StudyWalk, alarms| WalkOutcome {
            walk: w.clone(),
            alarms,
        };
        let at = |i: usize, dt: f64| walks[i].fail_at_s + dt;
        let s = summarise(&[
            // Right; the wrong kind; the wrong module; nothing; right but after an early alarm.
            outcome(&walks[0], vec![alarm(0, FailureKind::Fix, at(0, 1.0))]),
            outcome(&walks[1], vec![alarm(1, FailureKind::Free, at(1, 0.2))]),
            outcome(&walks[2], vec![alarm(5, FailureKind::Fix, at(2, 0.0))]),
            outcome(&walks[9], vec![]),
            outcome(
                &walks[10],
                vec![
                    alarm(4, FailureKind::Fix, 0.5),
                    alarm(1, FailureKind::Free, at(10, 0.3)),
                ],
            ),
            outcome(&walks[18], vec![]),
            outcome(&walks[19], vec![alarm(3, FailureKind::Free, 2.0)]),
        ]);
        assert_eq!(
            (
                s.failure_walks,
                s.correct,
                s.wrong,
                s.missed,
                s.early_alarms
            ),
            (5, 1, 3, 1, 1)
        );
        assert_eq!((s.healthy_walks, s.false_alarms), (2, 1));
        assert_eq!(s.by_kind, [(1, 3), (0, 2)]);
        assert_eq!((s.median_delay_s, s.worst_delay_s), (1.0, 1.0));
    }
}
