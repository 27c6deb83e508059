//! Failure spaces (E2.2, method §7): every failure state of an m-module robot with at most r
//! broken modules, each broken in one of k ways, in a stable order, counted, ranked and sampled.
//!
//! The count is E2.2's Σ_{i=0}^{r} C(m, i)·k^i (the healthy robot included). The order: by the
//! number of broken modules, then the set of broken modules in lexicographic order, then their
//! kinds counted as base-k digits with the first module's kind the most significant.

use super::{Failure, FailureError, FailureKind};
use crate::robot::ModuleId;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// The largest robot a failure space is built for: with 64 modules and two kinds the count is
/// below 3⁶⁴ ≈ 3.4 × 10³⁰, well inside a u128.
pub const MAX_MODULES: usize = 64;

/// The failure states of a robot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FailureSpace {
    modules: usize,
    kinds: Vec<FailureKind>,
    max_broken: usize,
}

fn binomial(n: usize, k: usize) -> u128 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    // Exact: each partial product is C(n − k + i, i), an integer.
    (1..=k as u128).fold(1u128, |acc, i| acc * (n as u128 - k as u128 + i) / i)
}

impl FailureSpace {
    /// The space of `modules` modules, each broken as one of `kinds` (distinct, at least one),
    /// at most `max_broken` at once (at most all of them).
    pub fn new(
        modules: usize,
        kinds: &[FailureKind],
        max_broken: usize,
    ) -> Result<FailureSpace, FailureError> {
        let mut k = kinds.to_vec();
        k.sort();
        k.dedup();
        if k.is_empty() || k.len() != kinds.len() {
            return Err(FailureError::Space(format!(
                "failure kinds {kinds:?}: expected one or more distinct kinds (fix, free)"
            )));
        }
        if modules > MAX_MODULES {
            return Err(FailureError::Space(format!(
                "a failure space of {modules} modules: at most {MAX_MODULES} are supported"
            )));
        }
        if max_broken > modules {
            return Err(FailureError::Space(format!(
                "at most {max_broken} broken modules, but the robot has {modules}"
            )));
        }
        Ok(FailureSpace {
            modules,
            kinds: k,
            max_broken,
        })
    }

    /// The kinds, in order.
    pub fn kinds(&self) -> &[FailureKind] {
        &self.kinds
    }

    /// States with exactly `broken` broken modules: C(m, i)·k^i.
    pub fn count_with(&self, broken: usize) -> u128 {
        if broken > self.max_broken {
            return 0;
        }
        binomial(self.modules, broken) * (self.kinds.len() as u128).pow(broken as u32)
    }

    /// Every state (E2.2), the healthy one included.
    pub fn count(&self) -> u128 {
        (0..=self.max_broken).map(|i| self.count_with(i)).sum()
    }

    /// The state at `index` in the stable order, or `None` past the end.
    pub fn state(&self, mut index: u128) -> Option<Vec<Failure>> {
        let k = self.kinds.len() as u128;
        for broken in 0..=self.max_broken {
            let here = self.count_with(broken);
            if index >= here {
                index -= here;
                continue;
            }
            let per_set = k.pow(broken as u32);
            let (mut set_rank, mut kind_rank) = (index / per_set, index % per_set);
            // Unrank the module set (lexicographic combinations).
            let mut modules = Vec::with_capacity(broken);
            let mut next = 0;
            for left in (1..=broken).rev() {
                loop {
                    let with_next = binomial(self.modules - next - 1, left - 1);
                    if set_rank < with_next {
                        break;
                    }
                    set_rank -= with_next;
                    next += 1;
                }
                modules.push(next);
                next += 1;
            }
            let mut kinds = vec![0usize; broken];
            for slot in kinds.iter_mut().rev() {
                *slot = (kind_rank % k) as usize;
                kind_rank /= k;
            }
            return Some(
                modules
                    .into_iter()
                    .zip(kinds)
                    .map(|(m, kind)| Failure {
                        module: ModuleId(m),
                        kind: self.kinds[kind],
                    })
                    .collect(),
            );
        }
        None
    }

    /// Every state, in order.
    pub fn iter(&self) -> impl Iterator<Item = Vec<Failure>> + '_ {
        (0..self.count()).filter_map(move |i| self.state(i))
    }

    /// `n` distinct states drawn uniformly with `seed` (all of them if `n` is at least the
    /// count), as indices in ascending order. Floyd's algorithm: n draws, whatever the count.
    pub fn sample(&self, n: u128, seed: u64) -> Vec<u128> {
        let total = self.count();
        if n >= total {
            return (0..total).collect();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut chosen = BTreeSet::new();
        for j in (total - n)..total {
            let t = rng.random_range(0..=j);
            if !chosen.insert(t) {
                chosen.insert(j);
            }
        }
        chosen.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use FailureKind::{Fix, Free};

    #[test]
    fn counts_match_e2_2() {
        assert_eq!(FailureSpace::new(16, &[Fix], 3).unwrap().count(), 697);
        assert_eq!(FailureSpace::new(9, &[Fix, Free], 4).unwrap().count(), 2851);
        assert_eq!(FailureSpace::new(9, &[Free], 0).unwrap().count(), 1);
        assert_eq!(
            FailureSpace::new(9, &[Fix, Free], 9).unwrap().count(),
            3u128.pow(9)
        );
        assert_eq!(
            FailureSpace::new(64, &[Fix, Free], 64).unwrap().count(),
            3u128.pow(64)
        );
    }

    #[test]
    fn the_order_is_stable_complete_and_without_repeats() {
        let s = FailureSpace::new(5, &[Fix, Free], 3).unwrap();
        let all: Vec<Vec<Failure>> = s.iter().collect();
        assert_eq!(all.len() as u128, s.count());
        assert!(all[0].is_empty(), "healthy first");
        let show = |v: &Vec<Failure>| {
            v.iter()
                .map(|f| format!("{}:{}", f.module, f.kind))
                .collect::<Vec<_>>()
                .join(",")
        };
        assert_eq!(show(&all[1]), "0:fix");
        assert_eq!(show(&all[2]), "0:free");
        assert_eq!(show(&all[11]), "0:fix,1:fix");
        assert_eq!(show(&all[12]), "0:fix,1:free");
        assert_eq!(show(&all[14]), "0:free,1:free");
        assert_eq!(show(all.last().unwrap()), "2:free,3:free,4:free");
        let distinct: BTreeSet<String> = all.iter().map(show).collect();
        assert_eq!(distinct.len(), all.len());
        for v in &all {
            assert!(v.windows(2).all(|w| w[0].module < w[1].module));
        }
        assert!(s.state(s.count()).is_none());
    }

    #[test]
    fn sampling_is_seeded_distinct_and_in_range() {
        let s = FailureSpace::new(16, &[Fix, Free], 3).unwrap();
        let a = s.sample(50, 7);
        assert_eq!(a, s.sample(50, 7));
        assert_ne!(a, s.sample(50, 8));
        assert_eq!(a.len(), 50);
        assert!(a.windows(2).all(|w| w[0] < w[1]));
        assert!(a.iter().all(|&i| i < s.count()));
        assert_eq!(s.sample(10_000, 1).len() as u128, s.count());
        // Uniform over states, not over sizes: 4480 of the 4993 states have three broken
        // modules (C(16, 3)·2³), and so do about that share of the draws.
        let big = s.sample(2000, 3);
        let three = big
            .iter()
            .filter(|&&i| s.state(i).unwrap().len() == 3)
            .count();
        let expect = 2000.0 * s.count_with(3) as f64 / s.count() as f64;
        assert!(
            (three as f64 - expect).abs() < 0.1 * expect,
            "{three} vs {expect}"
        );
    }

    #[test]
    fn bad_spaces_are_errors() {
        assert!(FailureSpace::new(9, &[], 1).is_err());
        assert!(FailureSpace::new(9, &[Fix, Fix], 1).is_err());
        let e = FailureSpace::new(3, &[Fix], 4).unwrap_err();
        assert!(e.to_string().contains("has 3"), "{e}");
        assert!(FailureSpace::new(65, &[Fix], 1).is_err());
    }
}
