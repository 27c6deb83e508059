//! Nearest neighbours for the RRT (method §6.1: "a KD-tree, O(log n)"): kiddo's k-d tree over the
//! projected vertex positions, and the brute-force search every such structure is tested
//! against.

use kiddo::float::kdtree::KdTree;
use kiddo::SquaredEuclidean;

/// Points per k-d tree leaf. kiddo panics when more points than this share one coordinate on
/// the splitting axis; the RRT never adds the same point twice (see [`Neighbours::add`]), and 32
/// leaves room for points that share an x or a y, such as a robot walking straight.
const BUCKET: usize = 32;

/// The vertices of a tree, by position, for nearest-neighbour queries.
#[derive(Debug, Clone)]
pub struct Neighbours<const K: usize> {
    tree: KdTree<f64, u64, K, BUCKET, u32>,
    points: Vec<[f64; K]>,
}

impl<const K: usize> Default for Neighbours<K> {
    fn default() -> Self {
        Neighbours::new()
    }
}

impl<const K: usize> Neighbours<K> {
    /// An empty set.
    pub fn new() -> Neighbours<K> {
        Neighbours {
            tree: KdTree::new(),
            points: Vec::new(),
        }
    }

    /// Add a point; its id is the number of points added before it. A point equal to one
    /// already present is recorded (ids stay dense) but not put in the k-d tree a second time:
    /// the earlier one answers queries for both.
    pub fn add(&mut self, p: [f64; K]) -> usize {
        let id = self.points.len();
        let duplicate = id > 0 && {
            let n = self.tree.nearest_one::<SquaredEuclidean>(&p);
            n.distance == 0.0 && self.points[n.item as usize] == p
        };
        if !duplicate {
            self.tree.add(&p, id as u64);
        }
        self.points.push(p);
        id
    }

    /// How many points were added.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether none were.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The point with this id.
    pub fn point(&self, id: usize) -> [f64; K] {
        self.points[id]
    }

    /// The id of the point nearest `q` (Euclidean) and its squared distance; `None` when empty.
    /// Among points at the same distance the tree picks one; the choice is deterministic.
    pub fn nearest(&self, q: &[f64; K]) -> Option<(usize, f64)> {
        if self.points.is_empty() {
            return None;
        }
        let n = self.tree.nearest_one::<SquaredEuclidean>(q);
        Some((n.item as usize, n.distance))
    }
}

/// Squared Euclidean distance.
pub fn distance_sq<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    (0..K).map(|d| (a[d] - b[d]) * (a[d] - b[d])).sum()
}

/// The reference: the nearest point by looking at every one (first of equals), with its squared
/// distance.
pub fn brute_force_nearest<const K: usize>(
    points: &[[f64; K]],
    q: &[f64; K],
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, p) in points.iter().enumerate() {
        let d = distance_sq(p, q);
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((i, d));
        }
    }
    best
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_kd_tree_agrees_with_brute_force_in_2d(
            points in prop::collection::vec((0.0..100.0f64, 0.0..100.0f64), 1..400),
            queries in prop::collection::vec((-10.0..110.0f64, -10.0..110.0f64), 1..20),
        ) {
            let points: Vec<[f64; 2]> = points.into_iter().map(|(x, y)| [x, y]).collect();
            let mut nn = Neighbours::<2>::new();
            for p in &points {
                nn.add(*p);
            }
            for (x, y) in queries {
                let q = [x, y];
                let (i, d) = nn.nearest(&q).unwrap();
                let (_, bd) = brute_force_nearest(&points, &q).unwrap();
                // Same distance (the point itself may differ only among equals).
                prop_assert_eq!(d, bd);
                prop_assert_eq!(distance_sq(&points[i], &q), bd);
            }
        }

        #[test]
        fn the_kd_tree_agrees_with_brute_force_in_3d(
            points in prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64), 1..300),
            q in (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64),
        ) {
            let points: Vec<[f64; 3]> = points.into_iter().map(|(x, y, z)| [x, y, z]).collect();
            let mut nn = Neighbours::<3>::new();
            for p in &points {
                nn.add(*p);
            }
            let q = [q.0, q.1, q.2];
            let (_, d) = nn.nearest(&q).unwrap();
            prop_assert_eq!(d, brute_force_nearest(&points, &q).unwrap().1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_equal_points_and_shared_coordinates_do_not_break_the_tree() {
        let mut nn = Neighbours::<2>::new();
        for _ in 0..100 {
            nn.add([5.0, 5.0]);
        }
        for i in 0..100 {
            nn.add([5.0, i as f64]);
        }
        assert_eq!(nn.len(), 200);
        assert_eq!(nn.nearest(&[5.0, 5.1]).unwrap().0, 0);
        assert_eq!(nn.point(150), [5.0, 50.0]);
        assert!(Neighbours::<2>::new().nearest(&[0.0, 0.0]).is_none());
    }
}
