//! The route study (method §11.5): for every single failure of a robot (fix and free), routes
//! to goals in seeded perturbed worlds with the failure at a seeded time, walked once with
//! recovery on the move (the detector on, the broken robot's gaits from a library or
//! re-learned) and once carrying on (no detector: the healthy gaits and re-planning on drift
//! only), and healthy routes to the same goals as the baseline. The cases are listed first
//! ([`RouteStudy::cases`]), each fully specified and independent, so a caller runs them in any
//! order, in shards, and resumes; [`summarise_routes`] sums up their outcomes.

use super::detection::uniform;
use super::{NotReached, RouteConfig, RouteDetection, RouteReport, World};
use crate::failure::{Failure, FailureKind, FailureSet};
use crate::robot::{ModuleId, Robot};
use crate::sim::SimParams;
use crate::Result;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How a case's robot copes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RouteMode {
    /// Nothing breaks.
    Healthy,
    /// The detector names the failure and the route plans on with the broken robot's gaits.
    Recover,
    /// No detector: the healthy gaits, re-planning on drift only.
    CarryOn,
}

/// The study's settings. Defaults: the goals (30 units ahead and to the side), the
/// failure in 15–45 s, the detector study's worlds, and the route defaults.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteStudy {
    /// Seed of the worlds, the failure times and the routes.
    pub seed: u64,
    /// The goals.
    pub goals: Vec<[f64; 2]>,
    /// The failure time is drawn uniform in this range (s).
    pub fail_at_s: [f64; 2],
    /// Each world's friction, drawn uniform in this range.
    pub friction: [f64; 2],
    /// Each world's servo gain factor, drawn uniform in this range.
    pub servo_gain: [f64; 2],
    /// Each world's setpoint noise (rad), drawn uniform in this range.
    pub noise_rad: [f64; 2],
    /// RRT iterations per plan.
    pub iterations: usize,
    /// Chained expansions per iteration.
    pub expansions: usize,
    /// T_prim (s).
    pub seconds: f64,
    /// The model's physics.
    pub params: SimParams,
    /// Primitives a route may walk before it gives up (a route's default, 40: 200 s of 5 s
    /// primitives, enough for the cross's 30 units but not the dog's). Files from before it was
    /// a setting read as 40.
    #[serde(default = "default_max_primitives")]
    pub max_primitives: usize,
}

fn default_max_primitives() -> usize {
    RouteConfig::default().max_primitives
}

impl Default for RouteStudy {
    fn default() -> Self {
        let r = RouteConfig::default();
        RouteStudy {
            seed: 0,
            goals: vec![[30.0, 0.0], [0.0, 30.0]],
            fail_at_s: [15.0, 45.0],
            friction: [0.7, 1.3],
            servo_gain: [0.8, 1.2],
            noise_rad: [0.0, 0.05],
            iterations: r.rrt.max_iterations,
            expansions: r.rrt.max_expansions,
            seconds: r.primitive_seconds,
            params: SimParams::default(),
            max_primitives: r.max_primitives,
        }
    }
}

/// One route of the study.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteCase {
    /// Its number in the study.
    pub index: usize,
    /// How its robot copes.
    pub mode: RouteMode,
    /// The goal.
    pub goal: [f64; 2],
    /// The failure ("3:fix"; "" when healthy).
    pub failure: String,
    /// When it happens (s).
    pub fail_at_s: f64,
    /// The world.
    pub world: World,
    /// The route's seed.
    pub seed: u64,
}

/// What one route of the study did.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteCaseResult {
    /// The case.
    pub case: RouteCase,
    /// Whether it got there.
    pub reached: bool,
    /// Why not.
    pub not_reached: Option<NotReached>,
    /// Walk time to the goal or to giving up (s).
    pub time_s: f64,
    /// Distance left (units).
    pub distance: f64,
    /// Primitives walked.
    pub legs: usize,
    /// Re-plans.
    pub replans: usize,
    /// The detector's alarms.
    pub detections: Vec<RouteDetection>,
}

impl RouteCaseResult {
    /// The result of `case` from its route's report.
    pub fn of(case: &RouteCase, r: &RouteReport) -> RouteCaseResult {
        RouteCaseResult {
            case: case.clone(),
            reached: r.reached,
            not_reached: r.not_reached.clone(),
            time_s: r.time_s,
            distance: r.distance,
            legs: r.legs.len(),
            replans: r.replans(),
            detections: r.detections.clone(),
        }
    }
}

impl RouteStudy {
    /// Every case for `robot`: per goal the healthy route, then per single failure (modules
    /// whose hinge can move, fix then free) one route recovering and one carrying on, in the
    /// same world with the failure at the same time.
    pub fn cases(&self, robot: &Robot) -> Result<Vec<RouteCase>> {
        let movable = super::detection::movable_modules(robot, &self.params)?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut cases = Vec::new();
        let world = |rng: &mut ChaCha8Rng| -> Result<World> {
            let w = World {
                friction: uniform(rng, self.friction),
                servo_gain: uniform(rng, self.servo_gain),
                noise_rad: uniform(rng, self.noise_rad),
            };
            w.validate()?;
            Ok(w)
        };
        for &goal in &self.goals {
            let w = world(&mut rng)?;
            cases.push(RouteCase {
                index: cases.len(),
                mode: RouteMode::Healthy,
                goal,
                failure: String::new(),
                fail_at_s: 0.0,
                world: w,
                seed: rng.random(),
            });
            for kind in [FailureKind::Fix, FailureKind::Free] {
                for &m in &movable {
                    let failure = FailureSet::new(
                        vec![Failure {
                            module: ModuleId(m),
                            kind,
                        }],
                        robot,
                    )?
                    .to_string();
                    let (w, fail_at_s, seed) = (
                        world(&mut rng)?,
                        uniform(&mut rng, self.fail_at_s),
                        rng.random(),
                    );
                    for mode in [RouteMode::Recover, RouteMode::CarryOn] {
                        cases.push(RouteCase {
                            index: cases.len(),
                            mode,
                            goal,
                            failure: failure.clone(),
                            fail_at_s,
                            world: w,
                            seed,
                        });
                    }
                }
            }
        }
        Ok(cases)
    }

    /// The route of `case` for `robot`.
    pub fn config(&self, robot: &Robot, case: &RouteCase) -> Result<RouteConfig> {
        let d = RouteConfig::default();
        let mut c = RouteConfig {
            goal: case.goal,
            primitive_seconds: self.seconds,
            params: self.params.clone(),
            world: case.world,
            failures: FailureSet::parse(&case.failure, robot)?,
            fail_at_s: case.fail_at_s,
            max_primitives: self.max_primitives,
            detector: match case.mode {
                RouteMode::CarryOn => None,
                _ => d.detector.clone(),
            },
            ..d
        };
        c.rrt.max_iterations = self.iterations;
        c.rrt.max_expansions = self.expansions;
        c.rrt.seed = case.seed;
        c.validate()?;
        Ok(c)
    }
}

/// Per mode: routes, reached, and the median walk time of those that reached (s).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSummary {
    /// The mode.
    pub mode: RouteMode,
    /// Routes finished.
    pub routes: usize,
    /// Of those, reached.
    pub reached: usize,
    /// Median time to the goal of those that reached (s); 0 if none.
    pub median_time_s: f64,
}

/// Sum up results per mode (healthy, recover, carry on).
pub fn summarise_routes(results: &[RouteCaseResult]) -> Vec<ModeSummary> {
    [RouteMode::Healthy, RouteMode::Recover, RouteMode::CarryOn]
        .into_iter()
        .map(|mode| {
            let of: Vec<&RouteCaseResult> =
                results.iter().filter(|r| r.case.mode == mode).collect();
            let mut times: Vec<f64> = of.iter().filter(|r| r.reached).map(|r| r.time_s).collect();
            times.sort_by(f64::total_cmp);
            let n = times.len();
            ModeSummary {
                mode,
                routes: of.len(),
                reached: n,
                median_time_s: match n {
                    0 => 0.0,
                    _ if n % 2 == 1 => times[n / 2],
                    _ => (times[n / 2 - 1] + times[n / 2]) / 2.0,
                },
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_study_sets_its_routes_walking_budget_and_older_files_read_as_the_default() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let study = RouteStudy {
            max_primitives: 120,
            ..RouteStudy::default()
        };
        let case = &study.cases(&robot).unwrap()[0];
        assert_eq!(study.config(&robot, case).unwrap().max_primitives, 120);
        let mut v = serde_json::to_value(&study).unwrap();
        v.as_object_mut().unwrap().remove("max_primitives");
        let old: RouteStudy = serde_json::from_value(v).unwrap();
        assert_eq!(old.max_primitives, 40);
        assert_eq!(old.max_primitives, RouteConfig::default().max_primitives);
        let bad = RouteStudy {
            max_primitives: 0,
            ..RouteStudy::default()
        };
        assert!(bad.config(&robot, case).is_err());
    }

    #[test]
    fn the_study_pairs_each_failure_recovering_and_carrying_on_in_one_world() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let study = RouteStudy::default();
        let cases = study.cases(&robot).unwrap();
        // Per goal: healthy, then 9 modules × 2 kinds × 2 modes.
        assert_eq!(cases.len(), 2 * (1 + 9 * 2 * 2));
        assert!(cases.iter().enumerate().all(|(i, c)| c.index == i));
        assert_eq!(cases[0].mode, RouteMode::Healthy);
        let (r, c) = (&cases[1], &cases[2]);
        assert_eq!((r.mode, c.mode), (RouteMode::Recover, RouteMode::CarryOn));
        assert_eq!((&r.failure, r.world, r.seed), (&c.failure, c.world, c.seed));
        assert_eq!(r.failure, "0:fix");
        assert_eq!(cases[19].failure, "0:free");
        assert_eq!(cases, study.cases(&robot).unwrap());
        // Carrying on has no detector; recovering has one.
        assert!(study.config(&robot, c).unwrap().detector.is_none());
        assert!(study.config(&robot, r).unwrap().detector.is_some());
        let result = |case: &RouteCase, reached, time_s| RouteCaseResult {
            case: case.clone(),
            reached,
            not_reached: None,
            time_s,
            distance: 0.0,
            legs: 1,
            replans: 0,
            detections: Vec::new(),
        };
        let s = summarise_routes(&[
            result(&cases[0], true, 40.0),
            result(&cases[1], true, 50.0),
            result(&cases[3], true, 70.0),
            result(&cases[5], false, 90.0),
            result(&cases[2], false, 99.0),
        ]);
        assert_eq!(
            (s[0].routes, s[0].reached, s[0].median_time_s),
            (1, 1, 40.0)
        );
        assert_eq!(
            (s[1].routes, s[1].reached, s[1].median_time_s),
            (3, 2, 60.0)
        );
        assert_eq!((s[2].routes, s[2].reached, s[2].median_time_s), (1, 0, 0.0));
    }
}
