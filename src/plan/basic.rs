//! The basic RRT (A2, method §6.1) in 2D and 3D: a box or a bowl, optional ball-shaped
//! obstacles, an optional goal ball. Each expansion steps from q_near toward q_rand by at most
//! `step` and keeps the new point only if the segment to it stays in free space.

use super::rrt::{Problem, Space};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The region a basic RRT grows in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Region<const K: usize> {
    /// The box [lower, upper].
    Box {
        /// Lower corner.
        #[serde(with = "serde_arrays")]
        lower: [f64; K],
        /// Upper corner.
        #[serde(with = "serde_arrays")]
        upper: [f64; K],
    },
    /// A bowl: the part of the ball (centre, radius) at or below the centre's height along the
    /// last axis (a half-disc in 2D, a hemispherical bowl in 3D, rim at the top).
    Bowl {
        /// The centre of the rim.
        #[serde(with = "serde_arrays")]
        centre: [f64; K],
        /// The radius.
        radius: f64,
    },
}

mod serde_arrays {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, const K: usize>(a: &[f64; K], s: S) -> Result<S::Ok, S::Error> {
        a.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const K: usize>(
        d: D,
    ) -> Result<[f64; K], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        v.try_into()
            .map_err(|v: Vec<f64>| serde::de::Error::invalid_length(v.len(), &"K numbers"))
    }
}

impl<const K: usize> Region<K> {
    /// The region's bounding box.
    pub fn bounds(&self) -> ([f64; K], [f64; K]) {
        match self {
            Region::Box { lower, upper } => (*lower, *upper),
            Region::Bowl { centre, radius } => {
                let mut lo = centre.map(|c| c - radius);
                let mut hi = centre.map(|c| c + radius);
                hi[K - 1] = centre[K - 1];
                lo[K - 1] = centre[K - 1] - radius;
                (lo, hi)
            }
        }
    }

    /// Whether `p` lies in the region.
    pub fn contains(&self, p: &[f64; K]) -> bool {
        match self {
            Region::Box { lower, upper } => (0..K).all(|d| p[d] >= lower[d] && p[d] <= upper[d]),
            Region::Bowl { centre, radius } => {
                p[K - 1] <= centre[K - 1] && super::nn::distance_sq(p, centre) <= radius * radius
            }
        }
    }

    /// A uniform point of the region, by rejection from its bounding box (for the bowl, 4/π ≈
    /// 1.3 draws on average in 2D and 6/π ≈ 1.9 in 3D).
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; K] {
        let (lo, hi) = self.bounds();
        loop {
            let mut p = [0.0; K];
            for d in 0..K {
                p[d] = lo[d] + rng.random::<f64>() * (hi[d] - lo[d]);
            }
            if self.contains(&p) {
                return p;
            }
        }
    }
}

/// A ball-shaped obstacle (a disc in 2D).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ball<const K: usize> {
    /// Centre.
    #[serde(with = "serde_arrays")]
    pub centre: [f64; K],
    /// Radius.
    pub radius: f64,
}

/// A basic RRT problem (A2).
#[derive(Debug, Clone)]
pub struct BasicProblem<const K: usize> {
    /// Where the tree grows.
    pub region: Region<K>,
    /// Obstacles: no vertex and no edge enters one.
    pub obstacles: Vec<Ball<K>>,
    /// The goal ball, if any.
    pub goal: Option<Ball<K>>,
    /// The largest step of one expansion. Default: a twentieth of the region's widest side.
    pub step: f64,
}

impl<const K: usize> BasicProblem<K> {
    /// A problem over `region` with no obstacles and no goal, step 1/20 of its widest side.
    pub fn new(region: Region<K>) -> BasicProblem<K> {
        let (lo, hi) = region.bounds();
        let widest = (0..K).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
        BasicProblem {
            region,
            obstacles: Vec::new(),
            goal: None,
            step: widest / 20.0,
        }
    }

    /// Whether `p` is in the region and outside every obstacle.
    pub fn is_free(&self, p: &[f64; K]) -> bool {
        self.region.contains(p)
            && self
                .obstacles
                .iter()
                .all(|o| super::nn::distance_sq(p, &o.centre) > o.radius * o.radius)
    }

    /// Whether the segment a–b stays free, checked at a resolution of a hundredth of the step.
    fn segment_is_free(&self, a: &[f64; K], b: &[f64; K]) -> bool {
        let length = super::nn::distance_sq(a, b).sqrt();
        let n = ((length / (self.step / 100.0)).ceil() as usize).max(1);
        (0..=n).all(|i| {
            let t = i as f64 / n as f64;
            let mut p = [0.0; K];
            for d in 0..K {
                p[d] = a[d] + t * (b[d] - a[d]);
            }
            self.is_free(&p)
        })
    }
}

/// The one control of the basic RRT: steer straight toward q_rand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Steer;

impl<const K: usize> Space<K> for BasicProblem<K> {
    type State = [f64; K];
    type Control = Steer;

    fn project(&self, s: &[f64; K]) -> [f64; K] {
        *s
    }

    fn sample(&self, rng: &mut ChaCha8Rng) -> [f64; K] {
        self.region.sample(rng)
    }

    fn controls(&self) -> &[Steer] {
        &[Steer]
    }

    fn is_valid(&self, s: &[f64; K]) -> bool {
        self.is_free(s)
    }

    fn in_goal(&self, p: &[f64; K]) -> bool {
        self.goal
            .is_some_and(|g| super::nn::distance_sq(p, &g.centre) <= g.radius * g.radius)
    }

    fn goal_point(&self) -> Option<[f64; K]> {
        self.goal.map(|g| g.centre)
    }
}

impl<const K: usize> Problem<K> for BasicProblem<K> {
    // A2, "new state": q_near + step · (q_rand − q_near)/|q_rand − q_near|, or q_rand itself
    // when it is nearer than a step.
    fn propagate(&self, from: &[f64; K], target: &[f64; K], c: &[Steer]) -> Vec<Option<[f64; K]>> {
        let d = super::nn::distance_sq(from, target).sqrt();
        let to = if d <= self.step {
            *target
        } else {
            let mut p = [0.0; K];
            for i in 0..K {
                p[i] = from[i] + (target[i] - from[i]) * self.step / d;
            }
            p
        };
        let ok = d > 0.0 && self.segment_is_free(from, &to);
        c.iter().map(|_| ok.then_some(to)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::rrt::{plan, RrtParams, Status, Termination};
    use super::*;

    fn params(iterations: usize, seed: u64) -> RrtParams {
        RrtParams {
            max_iterations: iterations,
            max_expansions: 1,
            goal_bias: 0.0,
            seed,
        }
    }

    #[test]
    fn reaches_a_goal_in_an_empty_box() {
        let mut p = BasicProblem::new(Region::Box {
            lower: [0.0, 0.0],
            upper: [100.0, 100.0],
        });
        p.goal = Some(Ball {
            centre: [90.0, 90.0],
            radius: 5.0,
        });
        let t = Termination {
            stop_at_goal: true,
            cancel: None,
        };
        let tree = plan(&p, [10.0, 10.0], &params(2000, 1), t, &mut |_| {});
        let Status::Reached { vertex } = tree.status else {
            panic!("{:?} after {:?}", tree.status, tree.stats)
        };
        let path = tree.path_to(vertex);
        assert_eq!(path[0], 0);
        for w in path.windows(2) {
            let d = super::super::nn::distance_sq(
                &tree.vertices[w[0]].point,
                &tree.vertices[w[1]].point,
            );
            assert!(d.sqrt() <= p.step + 1e-9);
        }
    }

    #[test]
    fn never_adds_a_vertex_or_edge_inside_an_obstacle() {
        let mut p = BasicProblem::new(Region::Box {
            lower: [0.0; 3],
            upper: [100.0; 3],
        });
        p.obstacles = vec![
            Ball {
                centre: [50.0, 50.0, 50.0],
                radius: 20.0,
            },
            Ball {
                centre: [20.0, 70.0, 30.0],
                radius: 10.0,
            },
        ];
        let tree = plan(
            &p,
            [5.0; 3],
            &params(1500, 2),
            Termination::default(),
            &mut |_| {},
        );
        assert!(tree.vertices.len() > 500, "{:?}", tree.stats);
        assert!(tree.stats.invalid > 0, "the obstacles were met");
        for v in &tree.vertices {
            assert!(p.is_free(&v.state), "{:?}", v.state);
        }
        for (a, b, _) in tree.edges() {
            assert!(p.segment_is_free(&tree.vertices[a].state, &tree.vertices[b].state));
        }
    }

    #[test]
    fn a_bowl_holds_every_sample_and_vertex() {
        for seed in 0..3 {
            let region = Region::Bowl {
                centre: [0.0, 0.0, 10.0],
                radius: 10.0,
            };
            let p = BasicProblem::new(region.clone());
            let tree = plan(
                &p,
                [0.0, 0.0, 5.0],
                &params(300, seed),
                Termination::default(),
                &mut |_| {},
            );
            assert!(tree.vertices.len() > 100);
            for v in &tree.vertices {
                assert!(region.contains(&v.state));
            }
            let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
            for _ in 0..100 {
                let s = region.sample(&mut rng);
                let r2 = s[0] * s[0] + s[1] * s[1] + (s[2] - 10.0) * (s[2] - 10.0);
                assert!(s[2] <= 10.0 && r2 <= 100.0, "{s:?}");
            }
        }
        // Same seed, same tree.
        let p = BasicProblem::new(Region::Box {
            lower: [0.0, 0.0],
            upper: [1.0, 1.0],
        });
        let a = plan(
            &p,
            [0.5, 0.5],
            &params(100, 7),
            Termination::default(),
            &mut |_| {},
        );
        let b = plan(
            &p,
            [0.5, 0.5],
            &params(100, 7),
            Termination::default(),
            &mut |_| {},
        );
        let pts = |t: &super::super::rrt::Tree<[f64; 2], Steer, 2>| {
            t.vertices.iter().map(|v| v.point).collect::<Vec<_>>()
        };
        assert_eq!(pts(&a), pts(&b));
    }
}
