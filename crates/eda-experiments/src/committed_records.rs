//! A locomotion run's record committed beside its report, `results/<name>/runs/<id>.json`, with
//! the evaluation keys it answers (content hashes of everything each method's score depends
//! on). A later `eda run`, on another machine and without the stage cache, takes a run whose
//! keys match from there instead of computing it again. So a table that takes longer than one
//! sitting is computed a few rows at a time (`eda run --datasets`) and its finished rows are
//! committed; the cache, which holds the models, stays a local working folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, write_json};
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

/// Where run `id`'s committed record lives under the report folder `results`.
pub fn committed_path(results: &Path, id: &str) -> PathBuf {
    results.join("runs").join(format!("{id}.json"))
}

/// For each run, its committed record when `results` has one computed for exactly this run
/// (every method's evaluation key equal), else None: a record of another config is stale and
/// is overwritten when the run is computed. A file that does not parse is an error naming it.
pub fn committed_records(runs: &[LocomotionRun], results: &Path) -> Result<Vec<Option<LocomotionRecord>>, ExperimentError> {
    runs.iter()
        .map(|run| {
            let path = committed_path(results, &run.id);
            if !path.exists() {
                return Ok(None);
            }
            let committed: CommittedRecord = read_json(&path)?;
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
