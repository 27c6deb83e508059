//! Learning a robot's gaits: the ask/tell loop that learns each primitive with PSO (A1) or
//! CMA-ES over the fitness of [`super::fitness`]. The loop does not evaluate batches itself: the
//! caller hands it an evaluator, which natively runs a batch in parallel (the CLI's rayon pool)
//! and in the browser farms it out to Web Workers. Evaluations are independent, so the result
//! does not depend on how.
//!
//! (About 540 lines of code and 290 of tests: the ask/tell loop, its two optimisers' wiring, the
//! guard's re-simulation and the gait file it writes share the loop's state.)

use super::fitness::{converged, Fitness, FitnessProblem, Guard, DIVERGED_FITNESS};
use crate::cpg::{gait_bounds, GaitFile, HistoryPoint, LearningRecord, Primitive, PrimitiveGait};
use crate::failure::FailureSet;
use crate::optimize::{Cmaes, CmaesParams, Optimizer, Pso, PsoParams};
use crate::robot::Robot;
use crate::sim::{SimParams, ACCURACY_BAR_M};
use crate::Result;
use std::collections::BTreeMap;

/// Which optimiser learns, with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum OptimizerChoice {
    /// Particle swarm optimisation (A1), the thesis's.
    Pso(PsoParams),
    /// CMA-ES, for comparison.
    Cmaes(CmaesParams),
}

impl OptimizerChoice {
    /// Its name in gait files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            OptimizerChoice::Pso(_) => "pso",
            OptimizerChoice::Cmaes(_) => "cmaes",
        }
    }

    fn settings(&self) -> serde_json::Value {
        match self {
            OptimizerChoice::Pso(p) => serde_json::to_value(p),
            OptimizerChoice::Cmaes(p) => serde_json::to_value(p),
        }
        .unwrap_or_default()
    }

    /// Build it over [lower, upper] with `seed`, warm-started at `warm` (vector, fitness).
    pub fn build(
        &self,
        lower: Vec<f64>,
        upper: Vec<f64>,
        seed: u64,
        warm: Option<(&[f64], f64)>,
    ) -> Result<Box<dyn Optimizer>> {
        Ok(match self {
            OptimizerChoice::Pso(p) => {
                let mut o = Pso::new(p.clone(), lower, upper, seed)?;
                if let Some((x, f)) = warm {
                    o = o.with_warm_start(x, f)?;
                }
                Box::new(o)
            }
            OptimizerChoice::Cmaes(p) => {
                let mut o = Cmaes::new(p.clone(), lower, upper, seed)?;
                if let Some((x, f)) = warm {
                    o = o.with_warm_start(x, f)?;
                }
                Box::new(o)
            }
        })
    }
}

/// How to learn.
#[derive(Debug, Clone)]
pub struct LearnConfig {
    /// The primitives to learn (default: all the robot has).
    pub primitives: Vec<Primitive>,
    /// The optimiser (default: PSO with method §5's parameters).
    pub optimizer: OptimizerChoice,
    /// Iterations per primitive. Default 200 (the thesis's).
    pub iterations: usize,
    /// Seed; primitive k (in [`Primitive::ALL`] order) uses `seed + k`.
    pub seed: u64,
    /// Simulated seconds per evaluation. Default 15 (A3).
    pub seconds: f64,
    /// Physics.
    pub params: SimParams,
    /// The fitness's accuracy bar, metres (default [`ACCURACY_BAR_M`], 1 mm): runs whose
    /// hinges separate further score the worst value.
    pub max_hinge_separation_m: f64,
    /// Gaits to warm-start from (method §5): each primitive present there starts the swarm's best.
    pub warm_start: Option<GaitFile>,
    /// The convergence guard (default: on, at [`SimParams::reference`]); `None` turns it off.
    pub guard: Option<Guard>,
}

impl LearnConfig {
    /// The thesis's budget for every primitive of `robot`.
    pub fn new(robot: &Robot) -> LearnConfig {
        LearnConfig {
            primitives: Primitive::for_robot(robot).to_vec(),
            optimizer: OptimizerChoice::Pso(PsoParams::default()),
            iterations: 200,
            seed: 0,
            seconds: 15.0,
            params: SimParams::default(),
            max_hinge_separation_m: ACCURACY_BAR_M,
            warm_start: None,
            guard: Some(Guard::default()),
        }
    }
}

/// Where a learning run is, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnProgress {
    /// The primitive being learned.
    pub primitive: Primitive,
    /// Iterations done for it.
    pub iteration: usize,
    /// Of how many.
    pub iterations: usize,
    /// Best fitness so far (units).
    pub best: f64,
    /// Mean fitness of the iteration's batch (units; diverged runs count as their worst).
    pub mean: f64,
    /// Evaluations done in the whole run.
    pub evaluations: u64,
}

/// Evaluates a batch of candidates for a problem: one [`Fitness`] per candidate, in order.
pub type BatchEvaluator<'a> = dyn FnMut(&FitnessProblem, &[Vec<f64>]) -> Vec<Fitness> + 'a;

/// What a [`Learning`] waits for: the evaluation of a warm start, of an iteration's batch, or
/// the guard's re-simulation of its leaders at its `k`-th physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Waiting {
    WarmStart,
    Iteration,
    Verify(usize),
}

/// A scored batch held back from the optimiser while the guard checks its leaders.
struct Pending {
    /// Whether it is the warm start's batch (else an iteration's).
    warm_start: bool,
    candidates: Vec<Vec<f64>>,
    scores: Vec<Fitness>,
    /// Candidates the guard has checked (and kept: rejected ones score the worst).
    checked: Vec<bool>,
    /// The candidates of the check now asked, by index.
    asked: Vec<usize>,
}

/// The primitive being learned.
struct Current {
    primitive: Primitive,
    problem: FitnessProblem,
    /// Built once the warm start (if any) is scored.
    opt: Option<Box<dyn Optimizer>>,
    /// The guard's problems: the same at each of its physics (empty without a guard).
    references: Vec<FitnessProblem>,
    waiting: Waiting,
    batch: Vec<Vec<f64>>,
    pending: Option<Pending>,
    history: Vec<HistoryPoint>,
    diverged: u64,
    inaccurate: u64,
    unconverged: u64,
    checks: u64,
    spent: u64,
    iteration: usize,
}

/// A learning run as a state machine the caller drives: [`Learning::ask`] gives the next batch
/// to evaluate (with its problem), [`Learning::tell`] takes its scores, until `ask` says it is
/// done and [`Learning::finish`] gives the gait file. [`learn`] drives it with an evaluator;
/// the browser drives it from its worker pool. Both run exactly this code, so a run learned in
/// the browser is the native run.
pub struct Learning {
    robot: Robot,
    failures: FailureSet,
    config: LearnConfig,
    bounds: (Vec<f64>, Vec<f64>),
    next_primitive: usize,
    current: Option<Current>,
    primitives: BTreeMap<Primitive, PrimitiveGait>,
    evaluations: u64,
}

impl LearnConfig {
    /// Check every number against [`crate::limits`] (and the physics against its ranges), as
    /// every learning run does before it starts.
    pub fn validate(&self) -> Result<()> {
        use crate::limits::{
            LEARN_ITERATIONS, MAX_HINGE_SEPARATION_MM, PARTICLES, PRIMITIVE_SECONDS,
        };
        LEARN_ITERATIONS.check_count("iterations", self.iterations)?;
        // T_sim, as a plan's T_prim: a nan or an hour-long evaluation is a mistake, not a run.
        PRIMITIVE_SECONDS.check("seconds", self.seconds)?;
        MAX_HINGE_SEPARATION_MM
            .check("max_hinge_separation_mm", self.max_hinge_separation_m * 1e3)?;
        if let OptimizerChoice::Pso(p) = &self.optimizer {
            PARTICLES.check_count("particles", p.particles)?;
        }
        self.params.validate()?;
        Ok(())
    }
}

impl Learning {
    /// Start learning every primitive of `config` for `robot` with `failures`.
    pub fn new(robot: &Robot, failures: &FailureSet, config: &LearnConfig) -> Result<Learning> {
        config.validate()?;
        let mut l = Learning {
            robot: robot.clone(),
            failures: failures.clone(),
            config: config.clone(),
            bounds: gait_bounds(robot.len()),
            next_primitive: 0,
            current: None,
            primitives: BTreeMap::new(),
            evaluations: 0,
        };
        l.start_next()?;
        Ok(l)
    }

    /// Move on to the next primitive (or to the end).
    fn start_next(&mut self) -> Result<()> {
        self.current = None;
        let Some(&primitive) = self.config.primitives.get(self.next_primitive) else {
            return Ok(());
        };
        self.next_primitive += 1;
        let c = &self.config;
        let problem =
            FitnessProblem::new(&self.robot, &self.failures, &c.params, primitive, c.seconds)
                .with_max_hinge_separation(c.max_hinge_separation_m);
        let warm = c
            .warm_start
            .as_ref()
            .and_then(|w| w.primitives.get(&primitive))
            .map(|w| w.params.clone());
        let references = c
            .guard
            .iter()
            .flat_map(|g| &g.params)
            .map(|params| {
                FitnessProblem::new(&self.robot, &self.failures, params, primitive, c.seconds)
                    .with_max_hinge_separation(c.max_hinge_separation_m)
            })
            .collect();
        let mut cur = Current {
            primitive,
            problem,
            opt: None,
            references,
            waiting: Waiting::WarmStart,
            batch: Vec::new(),
            pending: None,
            history: Vec::with_capacity(c.iterations),
            diverged: 0,
            inaccurate: 0,
            unconverged: 0,
            checks: 0,
            spent: 0,
            iteration: 0,
        };
        match warm {
            // Re-score the warm start under this problem first (the failures may be new).
            Some(w) => cur.batch = vec![w],
            None => {
                cur.opt = Some(self.build(primitive, None)?);
                cur.waiting = Waiting::Iteration;
                cur.batch = cur
                    .opt
                    .as_mut()
                    .map(|o| o.ask().map(|b| b.to_vec()))
                    .transpose()?
                    .unwrap_or_default();
            }
        }
        self.current = Some(cur);
        Ok(())
    }

    fn build(
        &self,
        primitive: Primitive,
        warm: Option<(&[f64], f64)>,
    ) -> Result<Box<dyn Optimizer>> {
        let k = Primitive::ALL
            .iter()
            .position(|p| *p == primitive)
            .unwrap_or(0) as u64;
        let (lo, hi) = &self.bounds;
        self.config.optimizer.build(
            lo.clone(),
            hi.clone(),
            self.config.seed.wrapping_add(k),
            warm,
        )
    }

    /// The next batch to evaluate and its problem, or `None` when the run is done.
    pub fn ask(&self) -> Option<(&FitnessProblem, &[Vec<f64>])> {
        self.current.as_ref().map(|c| {
            let problem = match c.waiting {
                Waiting::Verify(k) => &c.references[k],
                _ => &c.problem,
            };
            (problem, c.batch.as_slice())
        })
    }

    /// Take the scores of the batch [`Learning::ask`] gave, in order. Returns the progress
    /// after an iteration (`None` after scoring a warm start or a guard's check).
    pub fn tell(&mut self, scores: &[Fitness]) -> Result<Option<LearnProgress>> {
        let Some(mut cur) = self.current.take() else {
            return Err(crate::optimize::OptimizeError::TellWithoutAsk.into());
        };
        if scores.len() != cur.batch.len() {
            let expected = cur.batch.len();
            self.current = Some(cur);
            return Err(crate::optimize::OptimizeError::Dimension {
                expected,
                found: scores.len(),
            }
            .into());
        }
        match cur.waiting {
            Waiting::Verify(k) => {
                let Some(mut p) = cur.pending.take() else {
                    unreachable!("a check is asked only for a pending batch");
                };
                cur.checks += scores.len() as u64;
                let mut kept = Vec::with_capacity(p.asked.len());
                for (&i, r) in p.asked.iter().zip(scores) {
                    // The check must stand on its own and give the same progress.
                    if r.stands() && converged(p.scores[i].value, r.value) {
                        kept.push(i);
                    } else {
                        p.scores[i] = Fitness {
                            value: DIVERGED_FITNESS,
                            diverged: false,
                            inaccurate: false,
                            unconverged: true,
                        };
                        cur.unconverged += 1;
                    }
                }
                p.asked.clear();
                if k + 1 < cur.references.len() && !kept.is_empty() {
                    // The survivors go on to the guard's next physics.
                    cur.batch = kept.iter().map(|&i| p.candidates[i].clone()).collect();
                    p.asked = kept;
                    cur.pending = Some(p);
                    cur.waiting = Waiting::Verify(k + 1);
                    self.current = Some(cur);
                    return Ok(None);
                }
                self.check_or_commit(cur, p)
            }
            w => {
                let warm_start = w == Waiting::WarmStart;
                if warm_start {
                    self.evaluations += 1;
                } else {
                    cur.diverged += scores.iter().filter(|s| s.diverged).count() as u64;
                    cur.inaccurate += scores.iter().filter(|s| s.inaccurate).count() as u64;
                    cur.spent += cur.batch.len() as u64;
                }
                let n = scores.len();
                let p = Pending {
                    warm_start,
                    candidates: std::mem::take(&mut cur.batch),
                    scores: scores.to_vec(),
                    checked: vec![false; n],
                    asked: Vec::new(),
                };
                self.check_or_commit(cur, p)
            }
        }
    }

    /// The guard: while the batch's best candidate above the primitive's best is unchecked,
    /// ask for the next `per_round` such candidates at the guard's first physics (and the
    /// survivors at the next, in [`Learning::tell`]); then hand the batch to the optimiser.
    fn check_or_commit(
        &mut self,
        mut cur: Current,
        mut p: Pending,
    ) -> Result<Option<LearnProgress>> {
        if let (Some(guard), false) = (&self.config.guard, cur.references.is_empty()) {
            let best = cur
                .opt
                .as_ref()
                .and_then(|o| o.best())
                .map_or(f64::NEG_INFINITY, |b| b.fitness);
            let mut leaders: Vec<usize> = (0..p.scores.len())
                .filter(|&i| p.scores[i].stands() && p.scores[i].value > best)
                .collect();
            // Best first; ties in batch order (a stable sort), so the order is the bits'.
            leaders.sort_by(|&a, &b| p.scores[b].value.total_cmp(&p.scores[a].value));
            if leaders.first().is_some_and(|&i| !p.checked[i]) {
                p.asked = leaders
                    .into_iter()
                    .filter(|&i| !p.checked[i])
                    .take(guard.per_round.max(1))
                    .collect();
                for &i in &p.asked {
                    p.checked[i] = true;
                }
                cur.batch = p.asked.iter().map(|&i| p.candidates[i].clone()).collect();
                cur.pending = Some(p);
                cur.waiting = Waiting::Verify(0);
                self.current = Some(cur);
                return Ok(None);
            }
        }
        self.commit(cur, p)
    }

    /// Tell the optimiser a batch's final scores.
    fn commit(&mut self, mut cur: Current, mut p: Pending) -> Result<Option<LearnProgress>> {
        if p.warm_start {
            let warm = p.candidates.pop().unwrap_or_default();
            let mut opt = self.build(cur.primitive, Some((&warm, p.scores[0].value)))?;
            cur.batch = opt.ask()?.to_vec();
            cur.opt = Some(opt);
            cur.waiting = Waiting::Iteration;
            self.current = Some(cur);
            return Ok(None);
        }
        let values: Vec<f64> = p.scores.iter().map(|s| s.value).collect();
        let Some(opt) = cur.opt.as_mut() else {
            unreachable!("an optimiser exists once the warm start is scored");
        };
        opt.tell(&values)?;
        let best = opt.best().map_or(DIVERGED_FITNESS, |b| b.fitness);
        let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
        cur.history.push(HistoryPoint { best, mean });
        cur.iteration += 1;
        cur.waiting = Waiting::Iteration;
        let progress = LearnProgress {
            primitive: cur.primitive,
            iteration: cur.iteration,
            iterations: self.config.iterations,
            best,
            mean,
            evaluations: self.evaluations + cur.spent,
        };
        if cur.iteration < self.config.iterations {
            cur.batch = opt.ask()?.to_vec();
            self.current = Some(cur);
        } else {
            self.evaluations += cur.spent;
            if let Some(best) = opt.best().cloned() {
                self.primitives.insert(
                    cur.primitive,
                    PrimitiveGait {
                        params: best.params,
                        fitness: Some(best.fitness),
                        evaluations: cur.spent,
                        diverged: cur.diverged,
                        inaccurate: cur.inaccurate,
                        unconverged: cur.unconverged,
                        checks: cur.checks,
                        history: cur.history,
                    },
                );
            }
            self.start_next()?;
        }
        Ok(Some(progress))
    }

    /// Iterations done and in all (every primitive).
    pub fn iterations(&self) -> (usize, usize) {
        let per = self.config.iterations;
        let done_before = self.next_primitive.saturating_sub(1) * per;
        match &self.current {
            Some(c) => (
                done_before + c.iteration,
                self.config.primitives.len() * per,
            ),
            None => (
                self.config.primitives.len() * per,
                self.config.primitives.len() * per,
            ),
        }
    }

    /// The gait file of the run (every primitive learned so far, with its record).
    pub fn finish(self) -> GaitFile {
        let config = &self.config;
        GaitFile {
            robot: self.robot.name.clone(),
            failures: self.failures.to_string(),
            learning: Some(LearningRecord {
                optimizer: config.optimizer.name().to_string(),
                settings: config.optimizer.settings(),
                iterations: config.iterations,
                seed: config.seed,
                seconds: config.seconds,
                dt_s: config.params.dt_s,
                solver_iterations: config.params.solver_iterations,
                physics: serde_json::to_value(&config.params).ok(),
                guard: config
                    .guard
                    .as_ref()
                    .and_then(|g| serde_json::to_value(g).ok()),
                max_hinge_separation_m: Some(config.max_hinge_separation_m),
                warm_start: config.warm_start.as_ref().map(|w| w.robot.clone()),
            }),
            primitives: self.primitives,
        }
    }
}

/// Learn every primitive of `config` for `robot` with `failures`, evaluating each batch with
/// `evaluate_batch(problem, batch)`, which must return one [`Fitness`] per candidate, in order.
pub fn learn(
    robot: &Robot,
    failures: &FailureSet,
    config: &LearnConfig,
    evaluate_batch: &mut BatchEvaluator<'_>,
    progress: &mut dyn FnMut(LearnProgress),
) -> Result<GaitFile> {
    let mut run = Learning::new(robot, failures, config)?;
    while let Some((problem, batch)) = run.ask() {
        let scores = evaluate_batch(problem, batch);
        if let Some(p) = run.tell(&scores)? {
            progress(p);
        }
    }
    Ok(run.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::Gait;
    use crate::learn::fitness::{ProblemSpec, GUARD_TOLERANCE_UNITS};

    #[test]
    fn a_tiny_learning_run_improves_and_records_its_history() {
        let robot = crate::robot::builtin("caterpillar").unwrap().unwrap();
        let mut config = LearnConfig::new(&robot);
        config.primitives = vec![Primitive::Forward];
        config.optimizer = OptimizerChoice::Pso(PsoParams {
            particles: 4,
            ..PsoParams::default()
        });
        config.iterations = 3;
        config.seconds = 2.0;
        config.seed = 9;
        let mut reports = 0;
        let file = learn(
            &robot,
            &FailureSet::healthy(),
            &config,
            &mut |p, b| p.evaluate_all(b),
            &mut |_| reports += 1,
        )
        .unwrap();
        assert_eq!(reports, 3);
        let g = &file.primitives[&Primitive::Forward];
        assert_eq!(g.evaluations, 12);
        assert_eq!(g.history.len(), 3);
        assert!(g.history.windows(2).all(|w| w[1].best >= w[0].best));
        assert_eq!(g.fitness, Some(g.history[2].best));
        // The recorded fitness is what re-simulating the gait gives, bit for bit.
        let problem = FitnessProblem::new(
            &robot,
            &FailureSet::healthy(),
            &config.params,
            Primitive::Forward,
            2.0,
        );
        assert_eq!(
            problem.evaluate(&g.params).value.to_bits(),
            g.fitness.unwrap().to_bits()
        );
    }

    #[test]
    fn the_stepwise_run_is_the_loop_and_a_problem_travels_as_its_spec() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let failures = FailureSet::parse("2:fix", &robot).unwrap();
        let mut config = LearnConfig::new(&robot);
        config.primitives = vec![Primitive::Left, Primitive::Forward];
        config.optimizer = OptimizerChoice::Pso(PsoParams {
            particles: 3,
            ..PsoParams::default()
        });
        config.iterations = 2;
        config.seconds = 1.0;
        config.seed = 4;
        config.warm_start = crate::assets::shipped_gaits("cross").map(|g| g.unwrap());
        // The guard's checks are asks of their own (tested below); without it the count of
        // asks is fixed.
        config.guard = None;
        let looped = learn(
            &robot,
            &failures,
            &config,
            &mut |p, b| p.evaluate_all(b),
            &mut |_| {},
        )
        .unwrap();
        // Driven by hand, each batch scored by a problem rebuilt from its spec (as a worker
        // does), with the batch's candidates scored in reverse order.
        let mut run = Learning::new(&robot, &failures, &config).unwrap();
        let mut asks = 0;
        while let Some((problem, batch)) = run.ask() {
            asks += 1;
            let spec = problem.spec();
            let json = serde_json::to_string(&spec).unwrap();
            let back: ProblemSpec = serde_json::from_str(&json).unwrap();
            assert_eq!(back, spec);
            let remote = FitnessProblem::from_spec(&back).unwrap();
            let mut scores: Vec<Fitness> = batch.iter().rev().map(|x| remote.evaluate(x)).collect();
            scores.reverse();
            run.tell(&scores).unwrap();
        }
        // Two primitives: a warm start and two iterations each.
        assert_eq!(asks, 6);
        assert_eq!(run.iterations(), (4, 4));
        assert_eq!(
            serde_json::to_string(&run.finish()).unwrap(),
            serde_json::to_string(&looped).unwrap()
        );
        // A wrong number of scores is an error, and the batch stays asked.
        let mut run = Learning::new(&robot, &failures, &config).unwrap();
        assert!(run.tell(&[]).is_err());
        assert!(run.ask().is_some());
    }

    #[test]
    fn invalid_or_diverging_gaits_score_the_worst() {
        let robot = crate::robot::builtin("snake").unwrap().unwrap();
        let p = FitnessProblem::new(
            &robot,
            &FailureSet::healthy(),
            &SimParams::default(),
            Primitive::Forward,
            1.0,
        );
        let f = p.evaluate(&[0.0; 3]);
        assert!(f.diverged && f.value == DIVERGED_FITNESS);
        let exploding = SimParams {
            gravity_m_s2: 1e6,
            ..SimParams::default()
        };
        let p = FitnessProblem::new(
            &robot,
            &FailureSet::healthy(),
            &exploding,
            Primitive::Forward,
            1.0,
        );
        let f = p.evaluate(Gait::travelling_wave(&robot, Primitive::Forward).params());
        assert!(f.diverged && f.value == DIVERGED_FITNESS, "{f:?}");
    }

    #[test]
    fn a_run_past_the_accuracy_bar_scores_the_worst_and_is_counted() {
        let robot = crate::robot::builtin("cross").unwrap().unwrap();
        let gait = Gait::travelling_wave(&robot, Primitive::Forward);
        let loose = FitnessProblem::new(
            &robot,
            &FailureSet::healthy(),
            &SimParams::default(),
            Primitive::Forward,
            2.0,
        );
        let f = loose.evaluate(gait.params());
        assert!(
            !f.diverged && !f.inaccurate && f.value > DIVERGED_FITNESS,
            "{f:?}"
        );
        // The same run against a bar no iterative solver keeps (1 µm).
        let strict = loose.with_max_hinge_separation(1e-6);
        let g = strict.evaluate(gait.params());
        assert!(
            g.inaccurate && !g.diverged && g.value == DIVERGED_FITNESS,
            "{g:?}"
        );
    }

    fn guarded_config(robot: &Robot, guard: Option<Guard>) -> LearnConfig {
        let mut config = LearnConfig::new(robot);
        config.primitives = vec![Primitive::Forward];
        config.optimizer = OptimizerChoice::Pso(PsoParams {
            particles: 4,
            ..PsoParams::default()
        });
        config.iterations = 3;
        config.seconds = 3.0;
        config.seed = 5;
        config.guard = guard;
        config
    }

    #[test]
    fn the_guard_rejects_bests_the_reference_physics_does_not_reproduce() {
        let robot = crate::robot::builtin("caterpillar").unwrap().unwrap();
        let run = |guard| {
            learn(
                &robot,
                &FailureSet::healthy(),
                &guarded_config(&robot, guard),
                &mut |p, b| p.evaluate_all(b),
                &mut |_| {},
            )
            .unwrap()
            .primitives[&Primitive::Forward]
                .clone()
        };
        let free = run(None);
        assert!(free.fitness.unwrap() > GUARD_TOLERANCE_UNITS, "{free:?}");
        assert_eq!((free.unconverged, free.checks), (0, 0));
        // A "reference" on ice: nothing that moves holds there, so every best that moves more
        // than the tolerance is rejected and scored the worst.
        let ice = Guard {
            params: vec![SimParams {
                friction: 0.0,
                ..SimParams::default()
            }],
            per_round: 2,
        };
        let guarded = run(Some(ice));
        assert!(guarded.unconverged > 0 && guarded.checks >= guarded.unconverged);
        let best = guarded.fitness.unwrap();
        assert!(
            best <= GUARD_TOLERANCE_UNITS || best == DIVERGED_FITNESS,
            "a best the reference does not reproduce: {best}"
        );
        // A guard at the learning physics itself reproduces every best: nothing rejected, the
        // same gait as without a guard.
        let same = run(Some(Guard {
            params: vec![SimParams::default()],
            per_round: 2,
        }));
        assert_eq!(same.unconverged, 0);
        assert!(same.checks > 0);
        assert_eq!(same.params, free.params);
        assert_eq!(same.fitness, free.fitness);
    }

    #[test]
    fn the_guard_asks_its_checks_at_the_reference_then_at_half_its_step() {
        let robot = crate::robot::builtin("caterpillar").unwrap().unwrap();
        let config = guarded_config(&robot, Some(Guard::default()));
        let mut run = Learning::new(&robot, &FailureSet::healthy(), &config).unwrap();
        let (mut plain, mut first, mut second) = (0, 0, 0);
        // The candidates asked at the reference (and kept), to check the half step's.
        let mut kept_at_reference: Vec<Vec<f64>> = Vec::new();
        while let Some((problem, batch)) = run.ask() {
            let spec = problem.spec();
            let batch = batch.to_vec();
            let scores = problem.evaluate_all(&batch);
            if spec.params == SimParams::reference() {
                first += batch.len();
                assert!(batch.len() <= 2, "at most per_round candidates per check");
                kept_at_reference = batch.clone();
            } else if spec.params == SimParams::reference_half_step() {
                second += batch.len();
                // Only what the reference kept goes on, and it was just asked there.
                assert!(batch.iter().all(|c| kept_at_reference.contains(c)));
            } else {
                assert_eq!(spec.params, SimParams::default());
                assert_eq!(batch.len(), 4);
                plain += 1;
            }
            run.tell(&scores).unwrap();
        }
        assert_eq!(plain, 3);
        // The first iteration's leader is always checked.
        assert!(first >= 1 && second <= first, "{first} {second}");
        let g = &run.finish().primitives[&Primitive::Forward];
        assert_eq!(g.evaluations, 12);
        assert_eq!(g.checks, (first + second) as u64);
    }

    /// A second physics that nothing survives: every candidate the reference keeps is then
    /// rejected at the second, so each check costs two re-simulations and nothing stands.
    #[test]
    fn a_candidate_must_hold_at_every_physics_of_the_guard() {
        let robot = crate::robot::builtin("caterpillar").unwrap().unwrap();
        let ice = SimParams {
            friction: 0.0,
            ..SimParams::default()
        };
        let guard = Guard {
            params: vec![SimParams::default(), ice],
            per_round: 2,
        };
        let g = learn(
            &robot,
            &FailureSet::healthy(),
            &guarded_config(&robot, Some(guard)),
            &mut |p, b| p.evaluate_all(b),
            &mut |_| {},
        )
        .unwrap()
        .primitives[&Primitive::Forward]
            .clone();
        // At the learning physics itself every check passes, so each candidate checked there is
        // asked on ice too, where what moves is rejected.
        assert!(g.unconverged > 0, "{g:?}");
        assert!(
            g.checks.is_multiple_of(2) && g.checks >= 2 * g.unconverged,
            "{g:?}"
        );
        let best = g.fitness.unwrap();
        assert!(
            best <= GUARD_TOLERANCE_UNITS || best == DIVERGED_FITNESS,
            "{best}"
        );
    }

    #[test]
    fn the_tolerance_is_half_a_unit_or_fifteen_percent() {
        assert!(converged(0.4, 0.0));
        assert!(!converged(0.6, 0.0));
        assert!(converged(11.4, 10.0));
        assert!(!converged(11.6, 10.0));
        assert!(!converged(11.89, -0.07));
    }
}
