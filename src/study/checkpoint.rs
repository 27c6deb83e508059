//! The checkpoint of a running experiment: its finished units, kept as each one finishes (and
//! the plans and re-learnings of the units under way, in its memo, as each one finishes), so
//! that a run killed part way (a batch job's time limit, a reboot, a closed laptop) resumes
//! where it stopped and ends with the results of one uninterrupted run, byte for byte. The CLI
//! keeps it in a file (`cosmo experiment --checkpoint`); the browser keeps the same in IndexedDB,
//! as each unit finishes.

use super::{ExperimentResults, ExperimentRun, RunResult, Shard};
use crate::json::JsonError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a run of (a shard of) an experiment has finished.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// The experiment it belongs to, with its overrides and robot ([`ExperimentRun::key`]).
    pub key: String,
    /// The shard it runs.
    pub shard: Shard,
    /// The healthy runs' coverages (percent) by run; null: not finished.
    pub healthy: Vec<Option<f64>>,
    /// The finished recovery runs, by unit ([`ExperimentRun`]'s numbering).
    pub runs: BTreeMap<usize, RunResult>,
    /// The plans and re-learnings done so far ([`crate::recovery::RecoveryMemo::to_json`]),
    /// so a resumed run reuses them.
    pub memo: String,
}

impl Checkpoint {
    /// An empty checkpoint of `run`'s shard `shard`.
    pub fn new(run: &ExperimentRun, shard: Shard) -> Checkpoint {
        Checkpoint {
            key: run.key(),
            shard,
            healthy: vec![None; run.experiment().runs],
            runs: BTreeMap::new(),
            memo: String::new(),
        }
    }

    /// Read a checkpoint (`file` names it in errors).
    pub fn from_json(text: &str, file: &str) -> Result<Checkpoint, JsonError> {
        crate::json::read(text, file)
    }

    /// The checkpoint as JSON (what [`Checkpoint::from_json`] reads back).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("plain data serialises") + "\n"
    }

    /// Check that it is a checkpoint of `run`'s shard `shard` (read from `file`): the same
    /// experiment, overrides, physics and robot, and the same shard; its runs are units of it.
    pub fn check_for(
        &self,
        run: &ExperimentRun,
        shard: Shard,
        file: &str,
    ) -> Result<(), JsonError> {
        if self.key != run.key() {
            return Err(JsonError::at(
                file,
                "key",
                format!(
                    "'{}' is another experiment's (this one, with its overrides and robot, is '{}'): \
                     remove the checkpoint to start afresh",
                    self.key,
                    run.key()
                ),
            ));
        }
        if self.shard != shard {
            return Err(JsonError::at(
                file,
                "shard",
                format!(
                    "{}/{}, but this run is shard {}/{}",
                    self.shard.index, self.shard.count, shard.index, shard.count
                ),
            ));
        }
        let runs = run.experiment().runs;
        if self.healthy.len() != runs {
            return Err(JsonError::at(
                file,
                "healthy",
                format!("{} runs, the experiment has {runs}", self.healthy.len()),
            ));
        }
        for (i, h) in self.healthy.iter().enumerate() {
            if let Some(c) = h {
                crate::limits::PERCENT
                    .check("coverage_percent", *c)
                    .map_err(|e| JsonError::at(file, format!("healthy[{i}]"), e.to_string()))?;
            }
        }
        for &u in self.runs.keys() {
            if u < runs || u >= run.units() || !shard.owns(u - runs) {
                return Err(JsonError::at(
                    file,
                    format!("runs.{u}"),
                    format!(
                        "not a recovery unit of shard {}/{}",
                        shard.index, shard.count
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Checkpoint {
    /// Take the healthy runs from `from`, results with the same healthy plans
    /// (`cosmo experiment --healthy-only` of the same file, or any results of it): the same
    /// seed and planning budget (iterations, expansions, T_prim), robot, physics and healthy
    /// gaits (recorded), and at least this experiment's healthy runs (run r has seed + r, so
    /// the first runs of a longer set are this one's). The cases, the re-learning budget and
    /// the threshold may differ: they do not enter a healthy plan. A healthy run this
    /// checkpoint already holds must agree. So the shards of a split, and experiments of other
    /// cases or re-learning budgets, share one set of healthy plans instead of each computing
    /// them again; the results are the same. Returns how many it took.
    pub fn take_healthy(
        &mut self,
        run: &ExperimentRun,
        from: &ExperimentResults,
    ) -> Result<usize, String> {
        let want = run.results();
        let plans = |e: &super::Experiment| {
            let b = &e.budget;
            (
                e.seed,
                b.plan_iterations,
                b.max_expansions,
                b.primitive_seconds.to_bits(),
            )
        };
        if plans(&from.experiment) != plans(&want.experiment) {
            return Err(
                "its healthy plans are not this experiment's (another seed, plan iterations, \
                 expansions or primitive seconds)"
                    .into(),
            );
        }
        if (from.robot.as_str(), from.modules) != (want.robot.as_str(), want.modules) {
            return Err(format!(
                "it is of the robot '{}' ({} modules), this experiment's is '{}' ({})",
                from.robot, from.modules, want.robot, want.modules
            ));
        }
        if from.physics != want.physics {
            return Err("it ran at other physics".into());
        }
        match &from.gaits {
            None => {
                return Err(
                    "it does not record its healthy gaits (written before results did)".into(),
                )
            }
            Some(g) if Some(g) != want.gaits.as_ref() => {
                return Err(format!(
                    "it ran other healthy gaits ({g}; this experiment's are {})",
                    want.gaits.as_deref().unwrap_or("?")
                ))
            }
            Some(_) => {}
        }
        if from.healthy.len() < self.healthy.len() {
            return Err(format!(
                "it has {} healthy runs, this experiment needs {}",
                from.healthy.len(),
                self.healthy.len()
            ));
        }
        let mut taken = 0;
        for h in &from.healthy {
            let Some(slot) = self.healthy.get_mut(h.run) else {
                continue;
            };
            match slot {
                Some(c) if c.to_bits() != h.coverage_percent.to_bits() => {
                    return Err(format!(
                        "healthy run {}: {} %, but the checkpoint has {c} %",
                        h.run, h.coverage_percent
                    ))
                }
                Some(_) => {}
                None => {
                    *slot = Some(h.coverage_percent);
                    taken += 1;
                }
            }
        }
        Ok(taken)
    }
}

/// How a run of an experiment resumes and keeps its checkpoint.
pub struct Resume<'a> {
    /// What an interrupted run finished (checked by [`Checkpoint::check_for`]), or none.
    pub from: Option<Checkpoint>,
    /// Hears the checkpoint after every unit finishes (to store it); none: no checkpoint is
    /// kept (nor the memo serialised for one).
    pub store: Option<&'a (dyn Fn(&Checkpoint) + Sync)>,
}

impl Resume<'static> {
    /// Start afresh and keep no checkpoint.
    pub fn none() -> Resume<'static> {
        Resume {
            from: None,
            store: None,
        }
    }
}
