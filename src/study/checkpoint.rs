//! The checkpoint of a running experiment: its finished units, kept as each one finishes, so
//! that a run killed part way (a batch job's time limit, a reboot, a closed laptop) resumes
//! where it stopped and ends with the results of one uninterrupted run, byte for byte. The
//! browser keeps the same in IndexedDB; the CLI in a file (`cosmo experiment --checkpoint`).

use super::{ExperimentRun, RunResult, Shard};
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
