//! A run's record committed beside its report, `results/<name>/runs/<id>.json`, with the keys
//! it answers (content hashes of everything its numbers depend on). A later `eda run`, on
//! another machine and without the stage cache, takes a run whose keys match from there instead
//! of computing it again. So an experiment that takes longer than one sitting is computed a few
//! rows (`eda run --datasets`, locomotion) or seeds (`--seed`, a toy experiment with
//! `report.commit_records`) at a time and its finished runs are committed; the cache, which
//! holds the models, stays a local working folder.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::artifact_cache::{read_json, write_atomic, write_json};
use crate::config::ReportConfig;
use crate::sweep::RunSpec;
use crate::toy_runner::{RunKeys, RunRecord};
use crate::ExperimentError;
#[cfg(feature = "mujoco")]
pub use locomotion::*;

/// For each toy run, its committed record when `results` has one computed from exactly this
/// run (the same name, config, swept values and stage keys), else None: a record of another
/// config is stale and is overwritten when the run is computed. A file that does not parse is
/// an error naming it.
pub fn committed_toy_records(runs: &[RunSpec], results: &Path) -> Result<Vec<Option<RunRecord>>, ExperimentError> {
    runs.iter()
        .map(|run| {
            let same = |record: &RunRecord| record.id == run.id && record.config == run.toy && record.swept == run.swept && record.keys == RunKeys::of(&run.toy, run.dataset_digest.as_deref());
            Ok(read_committed::<RunRecord>(results, &run.id)?.filter(same))
        })
        .collect()
}

/// A toy experiment's runs split by `report.commit_records`: each run's committed record (all
/// None when the experiment does not commit them), and the runs without one, to compute.
pub fn split_committed(runs: &[RunSpec], report: &ReportConfig, results: &Path) -> Result<(Vec<Option<RunRecord>>, Vec<RunSpec>), ExperimentError> {
    let committed = if report.commit_records { committed_toy_records(runs, results)? } else { vec![None; runs.len()] };
    let pending = runs.iter().zip(&committed).filter(|(_, c)| c.is_none()).map(|(r, _)| r.clone()).collect();
    Ok((committed, pending))
}

/// Every run's record in the experiment's order: its committed one, else the next of
/// `computed` (the records of the pending runs, in order). A committed record is also written
/// where `eda report` reads the run folder `out`'s records.
pub fn merge_committed(committed: Vec<Option<RunRecord>>, computed: Vec<RunRecord>, out: &Path) -> Result<Vec<RunRecord>, ExperimentError> {
    let mut computed = computed.into_iter();
    committed
        .into_iter()
        .map(|c| match c {
            Some(record) => {
                write_json(&out.join("runs").join(&record.id).join("result.json"), &record)?;
                Ok(record)
            }
            None => Ok(computed.next().expect("a record of every pending run")),
        })
        .collect()
}

/// Commits each toy record under `results`, atomically; records of other runs stay. Compact
/// JSON: pretty-printed, the two images' 10,368 counts take a line each (120 kB, against 50).
pub fn commit_toy_records(records: &[RunRecord], results: &Path) -> Result<(), ExperimentError> {
    records.iter().try_for_each(|record| {
        let path = committed_path(results, &record.id);
        let text = serde_json::to_vec(record).map_err(|e| ExperimentError::io(&path, e))?;
        write_atomic(&path, &text)
    })
}

/// Where run `id`'s committed record lives under the report folder `results`.
pub fn committed_path(results: &Path, id: &str) -> PathBuf {
    results.join("runs").join(format!("{id}.json"))
}

/// Run `id`'s committed record under `results`, or None when it has none; a file that does not
/// parse is an error naming it.
fn read_committed<T: DeserializeOwned>(results: &Path, id: &str) -> Result<Option<T>, ExperimentError> {
    let path = committed_path(results, id);
    if path.exists() { read_json(&path).map(Some) } else { Ok(None) }
}

/// A locomotion run's committed record, with the evaluation key of each of its methods.
#[cfg(feature = "mujoco")]
mod locomotion {
    use std::collections::BTreeMap;
    use std::path::Path;

    use serde::{Deserialize, Serialize};

    use super::{committed_path, read_committed};
    use crate::artifact_cache::write_json;
    use crate::locomotion_config::{LocomotionRun, Method};
    use crate::locomotion_keys::Keys;
    use crate::locomotion_record::LocomotionRecord;
    use crate::ExperimentError;

    /// What `results/<name>/runs/<id>.json` holds.
    #[derive(Debug, Clone, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct CommittedRecord {
        /// Method -> its evaluation key, for the config the record was computed from.
        pub evals: BTreeMap<Method, String>,
        /// The run's record.
        pub record: LocomotionRecord,
    }

    /// For each run, its committed record when `results` has one computed for exactly this run
    /// (every method's evaluation key equal), else None: a record of another config is stale and
    /// is overwritten when the run is computed. A file that does not parse is an error naming it.
    pub fn committed_records(runs: &[LocomotionRun], results: &Path) -> Result<Vec<Option<LocomotionRecord>>, ExperimentError> {
        runs.iter()
            .map(|run| {
                let Some(committed) = read_committed::<CommittedRecord>(results, &run.id)? else {
                    return Ok(None);
                };
                Ok((committed.evals == Keys::of(&run.config)?.evals && committed.record.id == run.id).then_some(committed.record))
            })
            .collect()
    }

    /// Commits each record of `records` (records of runs of `runs`) under `results`, atomically.
    /// Records of other runs stay: a run with `--seed` or a narrower dataset list leaves the
    /// table's other rows alone.
    pub fn commit_records(runs: &[LocomotionRun], records: &[LocomotionRecord], results: &Path) -> Result<(), ExperimentError> {
        for record in records {
            let run = runs.iter().find(|r| r.id == record.id).expect("a record of one of the runs");
            write_json(&committed_path(results, &record.id), &CommittedRecord { evals: Keys::of(&run.config)?.evals, record: record.clone() })?;
        }
        Ok(())
    }
}
