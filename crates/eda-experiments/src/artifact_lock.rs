//! One writer per artifact among all processes sharing a cache folder, on one machine or on a
//! cluster's shared filesystem (issue 27).
//!
//! A stage claims its artifact before computing it: an advisory lock (`flock`) on
//! `.locks/<stage>-<key>.lock` in the cache, held until the artifact is published (by atomic
//! rename, as every artifact is). Whoever waits for the lock finds the artifact published when
//! it gets it, and computes nothing. The kernel releases the lock when its holder dies, however
//! it dies (an NFS server does when the dead client's lease expires), so a lock never outlives
//! its holder: that is the stale-lock rule. The holder writes who it is into the lock file and
//! empties it on release, so whoever takes a lock that is not empty knows that the last holder
//! ended without publishing; it says so in the log and in `.locks/recovered.log`, and continues
//! from the stage's in-stage state, as a resumed run does.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::artifact_cache::ArtifactCache;
use crate::progress_log::Log;
use crate::ExperimentError;

/// A held claim on one artifact; released (and emptied) when dropped.
pub(crate) struct ArtifactLock {
    file: File,
}

impl Drop for ArtifactLock {
    fn drop(&mut self) {
        // Emptied before the unlock: an empty lock file means "released cleanly".
        let _ = self.file.set_len(0);
        let _ = self.file.unlock();
    }
}

/// Who holds a lock: host, process and since when (seconds since the Unix epoch).
fn holder() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown-host".into());
    let since = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let task = std::env::var("SLURM_JOB_ID").map(|id| format!(" slurm_job={id}")).unwrap_or_default();
    format!("host={host} pid={}{task} since={since}", std::process::id())
}

impl ArtifactCache {
    /// The lock file of `stage`'s artifact `key`.
    pub(crate) fn lock_path(&self, stage: &str, key: &str) -> PathBuf {
        self.root().join(".locks").join(format!("{stage}-{key}.lock"))
    }

    /// Claims `stage`'s artifact `key`, whose presence is marked by `done` (the file its stage
    /// publishes last): `None` when it is published (now, or by the process this one waited
    /// for), else the lock, held until dropped. `run` names the asking run in the log.
    pub(crate) fn claim(&self, stage: &str, key: &str, done: &Path, run: &str, log: &Log) -> Result<Option<ArtifactLock>, ExperimentError> {
        if done.exists() {
            return Ok(None);
        }
        let path = self.lock_path(stage, key);
        let io = |e: std::io::Error| ExperimentError::io(&path, e);
        std::fs::create_dir_all(path.parent().expect("a lock file has a folder")).map_err(io)?;
        let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut current = String::new();
                let _ = file.read_to_string(&mut current);
                let holder = if current.trim().is_empty() { "just claimed" } else { current.trim() };
                log.line(format!("[{run}] {stage}: waiting for {}, computed by another process ({holder})", done.display()));
                file.lock().map_err(io)?;
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        let lock = ArtifactLock { file };
        if done.exists() {
            return Ok(None);
        }
        let mut file = &lock.file;
        let mut previous = String::new();
        file.rewind().and_then(|_| file.read_to_string(&mut previous)).map_err(io)?;
        let me = holder();
        if !previous.trim().is_empty() {
            let line = format!("{me} took over {stage}-{key} from {}, which ended without publishing it", previous.trim());
            log.line(format!("[{run}] {stage}: {line}; continuing from its in-stage state"));
            let recovered = path.with_file_name("recovered.log");
            let mut record = OpenOptions::new().create(true).append(true).open(&recovered).map_err(|e| ExperimentError::io(&recovered, e))?;
            writeln!(record, "{line}").map_err(|e| ExperimentError::io(&recovered, e))?;
        }
        file.set_len(0).and_then(|_| file.rewind()).and_then(|_| writeln!(file, "{me}")).and_then(|_| file.sync_all()).map_err(io)?;
        Ok(Some(lock))
    }
}
