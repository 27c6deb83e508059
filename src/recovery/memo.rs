//! The memo of a recovery run: plans and re-learnings already done, by their exact inputs, so
//! that a second request with the same inputs gets the first one's result without simulating
//! (A5 is deterministic given its inputs). An experiment's runs share one; the browser keeps it
//! with a stored experiment.

use super::RecoveryRunConfig;
use crate::cosmo_plan::CosmoPlanConfig;
use crate::cpg::GaitFile;
use crate::failure::FailureSet;
use crate::learn::LearnConfig;
use crate::robot::Robot;
use crate::Result;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Plans and re-learnings already done, by their exact inputs (robot, failures, gaits to the
/// bit, seed and budget): both are deterministic, so a second request with the same inputs gets
/// the first one's result without simulating. In an experiment this is common: the fix-joint and
/// free-joint cases of one module set detach into the same robot, and when re-learning did not
/// help before detaching, both carry the same gaits onto it, so everything after detaching is
/// the same work. Shared by parallel runs (the maps are locked only to look up and insert).
#[derive(Debug, Default)]
pub struct RecoveryMemo {
    pub(super) plans: Mutex<HashMap<String, f64>>,
    pub(super) learned: Mutex<HashMap<String, GaitFile>>,
    hits: AtomicUsize,
    misses: AtomicUsize,
}

impl RecoveryMemo {
    /// The exact inputs of a plan or a learning run as a key.
    fn key(
        robot: &Robot,
        failures: &FailureSet,
        gaits: &GaitFile,
        seed: u64,
        what: &str,
    ) -> String {
        let mut k = format!("{what}\n{}\n{failures}\nseed {seed}\n", robot.to_text());
        for (p, g) in &gaits.primitives {
            k.push_str(&format!("{p:?}"));
            for x in &g.params {
                k.push_str(&format!(" {:x}", x.to_bits()));
            }
            k.push('\n');
        }
        k
    }

    /// How many plans and re-learnings it holds.
    pub fn sizes(&self) -> (usize, usize) {
        let plans = self.plans.lock().unwrap_or_else(|e| e.into_inner()).len();
        let learned = self.learned.lock().unwrap_or_else(|e| e.into_inner()).len();
        (plans, learned)
    }

    /// Results served from memory so far.
    pub fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }

    /// Results computed so far.
    pub fn misses(&self) -> usize {
        self.misses.load(Ordering::Relaxed)
    }

    pub(super) fn cached<T: Clone>(&self, map: &Mutex<HashMap<String, T>>, key: &str) -> Option<T> {
        let v = map
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(key)
            .cloned();
        if v.is_some() {
            self.hits.fetch_add(1, Ordering::Relaxed);
        }
        v
    }

    pub(super) fn insert<T>(&self, map: &Mutex<HashMap<String, T>>, key: String, v: T) {
        self.misses.fetch_add(1, Ordering::Relaxed);
        map.lock().unwrap_or_else(|e| e.into_inner()).insert(key, v);
    }

    /// Everything remembered, as JSON text (the browser keeps it with a stored experiment, so a
    /// reload reuses it).
    pub fn to_json(&self) -> String {
        let plans = self.plans.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let learned = self
            .learned
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone();
        serde_json::to_string(&MemoFile {
            plans: plans.into_iter().collect(),
            learned: learned.into_iter().collect(),
        })
        .expect("plain data serialises")
    }

    /// Remember what [`RecoveryMemo::to_json`] wrote (`file` names it in errors), beside what
    /// is remembered already. Empty text (a checkpoint before its first step) remembers nothing.
    pub fn restore(&self, text: &str, file: &str) -> Result<()> {
        if text.is_empty() {
            return Ok(());
        }
        let m: MemoFile = crate::json::read(text, file)?;
        for (i, (_, c)) in m.plans.iter().enumerate() {
            crate::json::finite(*c, file, &format!("plans[{i}]"))?;
        }
        for (i, (_, g)) in m.learned.iter().enumerate() {
            g.validate(&format!("{file}: learned[{i}]"))?;
        }
        self.plans
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .extend(m.plans);
        self.learned
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .extend(m.learned);
        Ok(())
    }

    pub(super) fn get_or<T: Clone>(
        &self,
        map: &Mutex<HashMap<String, T>>,
        key: String,
        compute: impl FnOnce() -> Result<T>,
    ) -> Result<T> {
        if let Some(v) = map.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(v.clone());
        }
        // Computed outside the lock: parallel runs may compute the same thing twice, never
        // wait on each other.
        let v = compute()?;
        self.misses.fetch_add(1, Ordering::Relaxed);
        map.lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, v.clone());
        Ok(v)
    }
}

/// A memo as JSON: its entries sorted by key, so equal memos write equal text.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MemoFile {
    plans: std::collections::BTreeMap<String, f64>,
    learned: std::collections::BTreeMap<String, GaitFile>,
}

/// Which need a memo key is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum NeedKind {
    Plan,
    Learn,
}

/// The memo key of a learning run's inputs (its warm start, else the healthy gaits).
pub(super) fn learn_key(
    r: &Robot,
    f: &FailureSet,
    lc: &LearnConfig,
    gaits: &GaitFile,
    config: &RecoveryRunConfig,
) -> String {
    let warm = lc.warm_start.as_ref().unwrap_or(gaits);
    RecoveryMemo::key(
        r,
        f,
        warm,
        lc.seed,
        &format!(
            "learn {} x {} for {:?}",
            config.particles, config.learn_iterations, config.plan
        ),
    )
}

/// The memo key of a plan's inputs.
pub(super) fn plan_key(
    r: &Robot,
    f: &FailureSet,
    g: &GaitFile,
    c: &CosmoPlanConfig,
    base: &CosmoPlanConfig,
) -> String {
    RecoveryMemo::key(r, f, g, c.rrt.seed, &format!("plan {base:?}"))
}
