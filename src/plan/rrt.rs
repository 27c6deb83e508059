//! The rapidly-exploring random tree, one loop for every planner here: the basic RRT (A2), the
//! differential-drive robot (E2.9) and the CoSMO robot (A4, section 3.3). In the manner of
//! OMPL, the loop sees a [`Problem`] (sampling, projection, controls, a propagator and a
//! validity check) and never the simulator behind it.
//!
//! One iteration (A4): sample q_rand; take the vertex nearest it (k-d tree, [`Neighbours`]);
//! then up to `max_expansions` times: propagate every control from the current vertex, keep the
//! valid result closest to q_rand, add it with an edge labelled by its control and continue from
//! it. The first move from q_near always takes its best result (as A2); later ones stop as soon
//! as the best result is no closer to q_rand than the vertex it starts from.
//!
//! Deterministic problems (a control's outcome depends only on the state it starts from, as a
//! primitive simulated from a snapshot does) are memoised: the outcome of each control from a
//! vertex is computed once, and choosing a control that already led to a vertex moves to that
//! vertex (a revisit, free of the expansion budget) instead of adding the same state twice.
//! Where the thesis's tree would hold duplicates, this one grows on from them.
//!
//! (About 600 lines of code and 100 of tests: the one loop, its problem trait, its memo and its
//! report are read together; nearest neighbours, the problems and coverage are in their own files.)

use super::nn::{distance_sq, Neighbours};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// What an RRT plans in, the space side of OMPL's split: everything but the propagator. `K`
/// is the dimension of the space the tree grows in (2 for robots on a floor). The ask/tell
/// [`Search`] needs only this; whoever answers its requests propagates.
pub trait Space<const K: usize> {
    /// A state: a point, a pose, a full simulation snapshot.
    type State;
    /// A control (a wheel-speed pair, a motion primitive).
    type Control: Copy + PartialEq + std::fmt::Debug;

    /// Where a state is in the space the tree grows in: nearest neighbours, distances to
    /// q_rand and coverage all use this projection.
    fn project(&self, state: &Self::State) -> [f64; K];

    /// A point q_rand, uniform over the space.
    fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; K];

    /// The controls tried at each expansion, in a fixed order (ties go to the first).
    fn controls(&self) -> &[Self::Control];

    /// The validity check of a resulting state (inside the space, collision free).
    fn is_valid(&self, state: &Self::State) -> bool;

    /// Whether a control's outcome depends only on the state it starts from (not on the target),
    /// so the loop may memoise it. Default: no.
    fn deterministic(&self) -> bool {
        false
    }

    /// Whether a projected point lies in the goal region. Default: there is no goal.
    fn in_goal(&self, _point: &[f64; K]) -> bool {
        false
    }

    /// A point of the goal region, for goal-biased sampling. Default: none.
    fn goal_point(&self) -> Option<[f64; K]> {
        None
    }
}

/// A space with its propagator: what [`plan`] needs.
pub trait Problem<const K: usize>: Space<K> {
    /// The propagator: apply each of `controls` from `from` (toward `target`, for problems that
    /// steer), one result per control in order; `None` where the motion itself failed (hit an
    /// obstacle on the way, diverged). May evaluate the controls in parallel.
    fn propagate(
        &self,
        from: &Self::State,
        target: &[f64; K],
        controls: &[Self::Control],
    ) -> Vec<Option<Self::State>>;
}

/// The RRT's tunables.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RrtParams {
    /// Iterations (samples of q_rand). Default 300, the thesis's.
    pub max_iterations: usize,
    /// Expansions chained per iteration. Default 10 (A4); 1 is the basic RRT's single step.
    pub max_expansions: usize,
    /// Probability of sampling the goal point instead of a uniform q_rand. Default 0: the
    /// thesis's planners sample uniformly.
    pub goal_bias: f64,
    /// Seed of q_rand.
    pub seed: u64,
}

impl Default for RrtParams {
    fn default() -> Self {
        RrtParams {
            max_iterations: 300,
            max_expansions: 10,
            goal_bias: 0.0,
            seed: 0,
        }
    }
}

/// When to stop besides the iteration budget.
#[derive(Debug, Default, Clone, Copy)]
pub struct Termination<'a> {
    /// Stop as soon as a vertex lies in the goal region.
    pub stop_at_goal: bool,
    /// Stop when this flag is set (checked between iterations and expansions).
    pub cancel: Option<&'a AtomicBool>,
}

/// How a plan ended: normal outcomes, not errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(tag = "status", rename_all = "snake_case", deny_unknown_fields)]
pub enum Status {
    /// A vertex reached the goal region (and the termination asked to stop there).
    Reached {
        /// The vertex in the goal region.
        vertex: usize,
    },
    /// The iteration budget ran out.
    Exhausted,
    /// The cancel flag was set.
    Cancelled,
}

/// One tree vertex.
#[derive(Debug, Clone)]
pub struct Vertex<S, C, const K: usize> {
    /// The state (for the CoSMO planner, a full simulation snapshot).
    pub state: S,
    /// Its projection.
    pub point: [f64; K],
    /// The vertex it was reached from and the control that did it; `None` for the root.
    pub parent: Option<(usize, C)>,
    /// The iteration that added it (0 for the root).
    pub iteration: usize,
}

/// What a plan did, for progress reports and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanStats {
    /// Iterations run.
    pub iterations: usize,
    /// Expansions that added a vertex.
    pub expansions: usize,
    /// Controls propagated (for the CoSMO planner: primitive simulations).
    pub propagations: usize,
    /// Expansions that chose a control already propagated from their vertex and moved to the
    /// vertex it led to, at no cost (memoised problems only).
    pub revisits: usize,
    /// Results rejected by the propagator or the validity check.
    pub invalid: usize,
}

/// The memoised outcome of one control from a vertex: the projection of its valid result
/// (`None`: invalid) and the vertex it led to, once one was added.
type Outcome<const K: usize> = (Option<[f64; K]>, Option<usize>);

/// Per vertex, the outcomes of every control, once propagated.
type ExpansionMemo<const K: usize> = Option<Vec<Outcome<K>>>;

/// Told the tree after every iteration.
pub type Progress<'a, S, C, const K: usize> = dyn FnMut(&Tree<S, C, K>) + 'a;

/// An RRT: its vertices and how it grew.
#[derive(Debug, Clone)]
pub struct Tree<S, C, const K: usize> {
    /// The vertices; 0 is the root.
    pub vertices: Vec<Vertex<S, C, K>>,
    /// What the plan did.
    pub stats: PlanStats,
    /// How it ended.
    pub status: Status,
    nn: Neighbours<K>,
    /// Memoised outcomes per vertex: per control, the projection of its valid result (`None`:
    /// invalid) and the vertex it led to, if one was added.
    memo: Vec<ExpansionMemo<K>>,
}

impl<S, C: Copy, const K: usize> Tree<S, C, K> {
    /// The vertex nearest `point`, by projection.
    pub fn nearest(&self, point: &[f64; K]) -> usize {
        // The root is always there.
        self.nn.nearest(point).map_or(0, |(i, _)| i)
    }

    /// The vertices from the root to `vertex`, root first.
    pub fn path_to(&self, vertex: usize) -> Vec<usize> {
        let mut path = vec![vertex];
        let mut v = vertex;
        while let Some((p, _)) = self.vertices[v].parent {
            path.push(p);
            v = p;
        }
        path.reverse();
        path
    }

    /// The controls from the root to `vertex`, in order.
    pub fn controls_to(&self, vertex: usize) -> Vec<C> {
        self.path_to(vertex)
            .iter()
            .filter_map(|&v| self.vertices[v].parent.map(|(_, c)| c))
            .collect()
    }

    /// The edges (parent, child, control), in the order they were added.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, C)> + '_ {
        self.vertices
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.parent.map(|(p, c)| (p, i, c)))
    }

    fn add(&mut self, state: S, point: [f64; K], parent: Option<(usize, C)>, it: usize) -> usize {
        let id = self.nn.add(point);
        self.vertices.push(Vertex {
            state,
            point,
            parent,
            iteration: it,
        });
        self.memo.push(None);
        id
    }
}

/// Grow a tree from `root` (A2 with `max_expansions` = 1, A4 with 10), reporting each finished
/// iteration to `progress` with the tree so far: a [`Search`] whose requests are answered by
/// `problem`'s propagator.
pub fn plan<P: Problem<K>, const K: usize>(
    problem: &P,
    root: P::State,
    params: &RrtParams,
    termination: Termination<'_>,
    progress: &mut Progress<'_, P::State, P::Control, K>,
) -> Tree<P::State, P::Control, K> {
    let mut search = Search::new(problem, root, params);
    loop {
        let cancelled = termination
            .cancel
            .is_some_and(|c| c.load(Ordering::Relaxed));
        match search.ask(problem, termination.stop_at_goal, cancelled) {
            Ask::Done => break,
            Ask::Iterated => progress(search.tree()),
            Ask::Propagate(r) => {
                let results = problem.propagate(
                    &search.tree().vertices[r.vertex].state,
                    &r.target,
                    &problem.controls()[r.controls.clone()],
                );
                search.tell(problem, results);
            }
        }
    }
    search.into_tree()
}

/// What a [`Search`] wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Ask<const K: usize> {
    /// Propagations: answer with [`Search::tell`].
    Propagate(Request<K>),
    /// An iteration has just finished (report progress, check for cancelling); ask again.
    Iterated,
    /// The loop has ended.
    Done,
}

/// A propagation a [`Search`] waits for: the controls `controls` (indices into the space's
/// controls, in order) from vertex `vertex`, toward `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct Request<const K: usize> {
    /// The vertex to propagate from.
    pub vertex: usize,
    /// Which controls: all of them, or the one whose memoised state must be computed again.
    pub controls: std::ops::Range<usize>,
    /// q_rand, for problems that steer.
    pub target: [f64; K],
}

/// Where a search is in its loop.
#[derive(Debug, Clone, Copy)]
enum Phase<const K: usize> {
    /// Before the next iteration's q_rand.
    Sample,
    /// About to expand `current` (in the iteration's state).
    Expand,
    /// Waiting for every control from `current`.
    AwaitAll,
    /// Waiting for one control's state again: control `c`, its memoised projection `point`.
    AwaitOne { c: usize, point: [f64; K] },
    /// The loop has ended.
    Done,
}

/// The RRT as an ask/tell state machine, for propagators that answer asynchronously (the
/// primitives of an expansion simulated in Web Workers). [`plan`] drives it synchronously, so
/// both grow the same tree, bit for bit. `ask` runs the loop until it needs propagations and
/// returns what it needs; `tell` hands it their results.
#[derive(Debug, Clone)]
pub struct Search<S, C, const K: usize> {
    tree: Tree<S, C, K>,
    rng: ChaCha8Rng,
    params: RrtParams,
    phase: Phase<K>,
    /// The iteration under way (from 1).
    iteration: usize,
    q_rand: [f64; K],
    current: usize,
    /// Expansions that added a vertex in this iteration, and moves made (adding or revisiting).
    added: usize,
    moves: usize,
    /// The current vertex's distance² to q_rand before the move being decided.
    here: f64,
    /// Iterations finished (each one that ends, and the one that reaches the goal), and how
    /// many of them `ask` has reported.
    completed: usize,
    reported: usize,
    /// The flag the last `ask` saw.
    stop_at_goal: bool,
    /// States from the last `tell` of every control, taken as they are added.
    fresh: Vec<Option<S>>,
}

impl<S, C: Copy, const K: usize> Search<S, C, K> {
    /// A search from `root`.
    pub fn new<P: Space<K, State = S, Control = C>>(
        space: &P,
        root: S,
        params: &RrtParams,
    ) -> Search<S, C, K> {
        let root_point = space.project(&root);
        let mut tree = Tree {
            vertices: Vec::new(),
            stats: PlanStats::default(),
            status: Status::Exhausted,
            nn: Neighbours::new(),
            memo: Vec::new(),
        };
        tree.add(root, root_point, None, 0);
        Search {
            tree,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            params: params.clone(),
            phase: Phase::Sample,
            iteration: 0,
            q_rand: [0.0; K],
            current: 0,
            added: 0,
            moves: 0,
            here: 0.0,
            completed: 0,
            reported: 0,
            stop_at_goal: false,
            fresh: Vec::new(),
        }
    }

    /// The tree so far.
    pub fn tree(&self) -> &Tree<S, C, K> {
        &self.tree
    }

    /// The tree, once done (or to stop early).
    pub fn into_tree(self) -> Tree<S, C, K> {
        self.tree
    }

    /// Iterations finished so far.
    pub fn completed(&self) -> usize {
        self.completed
    }

    /// The iteration under way (or the last one, once done).
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// Whether the loop has ended.
    pub fn is_done(&self) -> bool {
        matches!(self.phase, Phase::Done)
    }

    /// What the search needs next: propagations, or to report a finished iteration, or nothing
    /// (it has ended: budget spent, the goal reached with `stop_at_goal`, or `cancelled`;
    /// cancelling takes effect between iterations and between the moves of one). Asking again
    /// before telling returns the same request.
    pub fn ask<P: Space<K, State = S, Control = C>>(
        &mut self,
        space: &P,
        stop_at_goal: bool,
        cancelled: bool,
    ) -> Ask<K> {
        let n = space.controls().len();
        self.stop_at_goal = stop_at_goal;
        loop {
            if self.completed > self.reported {
                self.reported = self.completed;
                return Ask::Iterated;
            }
            match self.phase {
                Phase::Done => return Ask::Done,
                Phase::AwaitAll => {
                    return Ask::Propagate(Request {
                        vertex: self.current,
                        controls: 0..n,
                        target: self.q_rand,
                    })
                }
                Phase::AwaitOne { c, .. } => {
                    return Ask::Propagate(Request {
                        vertex: self.current,
                        controls: c..c + 1,
                        target: self.q_rand,
                    })
                }
                Phase::Sample => {
                    if self.iteration >= self.params.max_iterations {
                        self.phase = Phase::Done;
                        continue;
                    }
                    if cancelled {
                        self.tree.status = Status::Cancelled;
                        self.phase = Phase::Done;
                        continue;
                    }
                    self.iteration += 1;
                    let goal = space.goal_point();
                    // A2 line 3 / A4 line 3: q_rand. The bias draw is made only when there is a
                    // bias, so a zero bias leaves the sequence of samples as plain uniform
                    // sampling.
                    self.q_rand = match goal {
                        Some(g)
                            if self.params.goal_bias > 0.0
                                && self.rng.random::<f64>() < self.params.goal_bias =>
                        {
                            g
                        }
                        _ => space.sample(&mut self.rng),
                    };
                    self.current = self.tree.nearest(&self.q_rand);
                    self.tree.stats.iterations = self.iteration;
                    self.added = 0;
                    self.moves = 0;
                    self.phase = Phase::Expand;
                }
                Phase::Expand => {
                    if self.added >= self.params.max_expansions {
                        self.end_iteration();
                        continue;
                    }
                    if self.moves > 0 && cancelled {
                        self.tree.status = Status::Cancelled;
                        self.phase = Phase::Done;
                        continue;
                    }
                    self.here = distance_sq(&self.tree.vertices[self.current].point, &self.q_rand);
                    if space.deterministic() && self.tree.memo[self.current].is_some() {
                        // The best valid control by the distance of its result to q_rand.
                        self.fresh.clear();
                        let choice = best_of_memo(&self.tree.memo[self.current], &self.q_rand);
                        self.choose(space, choice, stop_at_goal);
                    } else {
                        self.phase = Phase::AwaitAll;
                    }
                }
            }
        }
    }

    /// The results of the last request, one per control asked for, in order (`None` where the
    /// motion failed). Ignored when nothing was asked.
    pub fn tell<P: Space<K, State = S, Control = C>>(
        &mut self,
        space: &P,
        results: Vec<Option<S>>,
    ) {
        // The goal test of an added vertex uses the flag the last ask saw.
        let stop_at_goal = self.stop_at_goal;
        match self.phase {
            Phase::AwaitAll => {
                self.tree.stats.propagations += results.len();
                let results: Vec<Option<S>> = results
                    .into_iter()
                    .map(|r| r.filter(|s| space.is_valid(s)))
                    .collect();
                self.tree.stats.invalid += results.iter().filter(|r| r.is_none()).count();
                let outcomes: Vec<Outcome<K>> = results
                    .iter()
                    .map(|r| (r.as_ref().map(|s| space.project(s)), None))
                    .collect();
                let memo = Some(outcomes);
                let choice = best_of_memo(&memo, &self.q_rand);
                if space.deterministic() {
                    self.tree.memo[self.current] = memo;
                }
                self.fresh = results;
                self.choose(space, choice, stop_at_goal);
            }
            Phase::AwaitOne { c, point } => {
                // A memoised outcome without its state: propagated again, which gives the same
                // state (deterministic problem).
                self.tree.stats.propagations += 1;
                match results.into_iter().next().flatten() {
                    Some(state) => self.add(space, c, point, state, stop_at_goal),
                    None => self.end_iteration(),
                }
            }
            _ => {}
        }
    }

    /// Act on the chosen control (`None`: no valid one) from `current`.
    fn choose<P: Space<K, State = S, Control = C>>(
        &mut self,
        space: &P,
        choice: Option<(usize, [f64; K])>,
        stop_at_goal: bool,
    ) {
        let Some((c, point)) = choice else {
            return self.end_iteration();
        };
        if self.moves > 0 && distance_sq(&point, &self.q_rand) >= self.here {
            return self.end_iteration();
        }
        self.moves += 1;
        // A memoised control that already led to a vertex: move there, free of the expansion
        // budget (tree edges lead away from the root, so this ends).
        if let Some(Some(outcomes)) = self.tree.memo.get(self.current) {
            if let Some(next) = outcomes[c].1 {
                self.tree.stats.revisits += 1;
                self.current = next;
                self.phase = Phase::Expand;
                return;
            }
        }
        match self.fresh.get_mut(c).and_then(Option::take) {
            Some(state) => self.add(space, c, point, state, stop_at_goal),
            None => self.phase = Phase::AwaitOne { c, point },
        }
    }

    fn add<P: Space<K, State = S, Control = C>>(
        &mut self,
        space: &P,
        c: usize,
        point: [f64; K],
        state: S,
        stop_at_goal: bool,
    ) {
        let control = space.controls()[c];
        let v = self
            .tree
            .add(state, point, Some((self.current, control)), self.iteration);
        if let Some(Some(outcomes)) = self.tree.memo.get_mut(self.current) {
            outcomes[c].1 = Some(v);
        }
        self.tree.stats.expansions += 1;
        self.added += 1;
        if stop_at_goal && space.in_goal(&point) {
            self.tree.status = Status::Reached { vertex: v };
            self.completed += 1;
            self.phase = Phase::Done;
            return;
        }
        self.current = v;
        self.phase = Phase::Expand;
    }

    fn end_iteration(&mut self) {
        self.fresh.clear();
        self.completed += 1;
        self.phase = Phase::Sample;
    }
}

/// The control whose valid outcome is nearest `target` (first of equals) and that outcome.
fn best_of_memo<const K: usize>(
    memo: &ExpansionMemo<K>,
    target: &[f64; K],
) -> Option<(usize, [f64; K])> {
    let mut best: Option<(usize, [f64; K], f64)> = None;
    for (c, (p, _)) in memo.as_ref()?.iter().enumerate() {
        let Some(p) = p else { continue };
        let d = distance_sq(p, target);
        if best.is_none_or(|(_, _, bd)| d < bd) {
            best = Some((c, *p, d));
        }
    }
    best.map(|(c, p, _)| (c, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point on a 1-unit grid that moves one cell per control: deterministic.
    struct Grid;

    impl Space<2> for Grid {
        type State = [i32; 2];
        type Control = u8;
        fn project(&self, s: &[i32; 2]) -> [f64; 2] {
            [s[0] as f64, s[1] as f64]
        }
        fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; 2] {
            [rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)]
        }
        fn controls(&self) -> &[u8] {
            &[0, 1, 2, 3]
        }
        fn is_valid(&self, s: &[i32; 2]) -> bool {
            s[0].abs() <= 10 && s[1].abs() <= 10 && *s != [1, 1]
        }
        fn deterministic(&self) -> bool {
            true
        }
        fn in_goal(&self, p: &[f64; 2]) -> bool {
            *p == [5.0, 5.0]
        }
    }

    impl Problem<2> for Grid {
        fn propagate(&self, from: &[i32; 2], _: &[f64; 2], cs: &[u8]) -> Vec<Option<[i32; 2]>> {
            cs.iter()
                .map(|c| {
                    let d = [[1, 0], [-1, 0], [0, 1], [0, -1]][*c as usize];
                    Some([from[0] + d[0], from[1] + d[1]])
                })
                .collect()
        }
    }

    #[test]
    fn memoised_trees_never_repeat_an_edge_and_chain_single_moves() {
        let params = RrtParams {
            max_iterations: 200,
            ..RrtParams::default()
        };
        let tree = plan(&Grid, [0, 0], &params, Termination::default(), &mut |_| {});
        // No control is taken twice from one vertex (a state may still be reached by two
        // paths: on this grid, right then up and up then right).
        let mut seen = std::collections::BTreeSet::new();
        for (i, v) in tree.vertices.iter().enumerate() {
            assert!(Grid.is_valid(&v.state));
            if let Some(edge) = v.parent {
                assert!(seen.insert(edge), "vertex {i} repeats {edge:?}");
            }
        }
        assert!(tree.stats.revisits > 0);
        assert_eq!(tree.vertices.len(), tree.stats.expansions + 1);
        // Paths are chains of single moves from the root.
        let far = tree.nearest(&[9.0, -9.0]);
        let path = tree.path_to(far);
        assert_eq!(path[0], 0);
        assert_eq!(tree.controls_to(far).len(), path.len() - 1);
        for w in path.windows(2) {
            let (a, b) = (tree.vertices[w[0]].state, tree.vertices[w[1]].state);
            assert_eq!((a[0] - b[0]).abs() + (a[1] - b[1]).abs(), 1);
        }
    }

    #[test]
    fn stops_at_the_goal_and_on_cancel() {
        let params = RrtParams {
            max_iterations: 10_000,
            ..RrtParams::default()
        };
        let t = Termination {
            stop_at_goal: true,
            cancel: None,
        };
        let tree = plan(&Grid, [0, 0], &params, t, &mut |_| {});
        let Status::Reached { vertex } = tree.status else {
            panic!("{:?}", tree.status)
        };
        assert_eq!(tree.vertices[vertex].state, [5, 5]);
        let flag = AtomicBool::new(false);
        let mut seen = 0;
        let tree = plan(
            &Grid,
            [0, 0],
            &params,
            Termination {
                stop_at_goal: false,
                cancel: Some(&flag),
            },
            &mut |_| {
                seen += 1;
                if seen == 3 {
                    flag.store(true, Ordering::Relaxed);
                }
            },
        );
        assert_eq!(tree.status, Status::Cancelled);
        assert_eq!(tree.stats.iterations, 3);
    }
}
