//! Checkpoints inside a training stage: the model, Adam's state, the step reached and the RNG
//! position, in one file written atomically, so a killed run continues from its last save and
//! ends with the weights an uninterrupted run would have had.
//!
//! Layout: magic `EDATRAIN`, format version (u32 LE), header length (u32 LE), a JSON header
//! (step, RNG seed/stream/word position, section sizes, FNV-1a of the rest), then the model
//! checkpoint ([`crate::checkpoint::encode`]) and Adam's burnpack bytes.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use burn::tensor::Device;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::adam::Adam;
use crate::checkpoint::{decode, encode, fnv1a64, write_atomic, Checkpointable};
use crate::ModelError;

const MAGIC: &[u8; 8] = b"EDATRAIN";
const VERSION: u32 = 1;

/// Where and how often a training loop saves its state.
#[derive(Debug, Clone)]
pub struct TrainingCheckpoint {
    /// The state file; removed when the loop finishes.
    pub path: PathBuf,
    /// Save after every `every` steps.
    pub every: usize,
    /// A request to stop early (a SIGTERM before a time limit, say): once it is set, the loop
    /// saves its state at its next multiple of `granularity` steps and ends with
    /// [`ModelError::Stopped`]; a rerun continues from that state.
    pub stop: Option<StopRequest>,
}

/// See [`TrainingCheckpoint::stop`].
#[derive(Debug, Clone, Copy)]
pub struct StopRequest {
    /// Set when the loop should stop (a signal handler's flag lives for the whole process).
    pub flag: &'static AtomicBool,
    /// Stop only after a multiple of this many steps (a caller's logging window, so a
    /// resumed curve is the uninterrupted one).
    pub granularity: usize,
}

impl TrainingCheckpoint {
    /// The state saved here, if any (see [`load_training_state`]).
    pub fn resume<M: Checkpointable>(&self, device: &Device, learning_rate: f64) -> Result<Option<TrainingState<M>>, ModelError> {
        load_training_state(&self.path, device, learning_rate)
    }

    /// Called after `done` of `total` steps: saves every `every` steps, never after the last one
    /// (the stage's own artifact supersedes it).
    /// On a stop request, saves at the next multiple of its granularity and returns
    /// [`ModelError::Stopped`].
    pub fn save_if_due<M: Checkpointable>(&self, done: usize, total: usize, model: &M, adam: &Adam, rng: &ChaCha8Rng) -> Result<(), ModelError> {
        let stop = self.stop.is_some_and(|s| s.flag.load(Ordering::SeqCst) && done % s.granularity.max(1) == 0);
        if (stop || (self.every > 0 && done % self.every == 0)) && done < total {
            save_training_state(&self.path, model, adam, done, rng)?;
        }
        if stop && done < total {
            return Err(ModelError::Stopped { step: done, path: self.path.clone() });
        }
        Ok(())
    }

    /// Removes the state file once the loop has finished.
    pub fn finish(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    step: usize,
    rng_seed: String,
    rng_stream: u64,
    rng_word_pos: String,
    model_bytes: u64,
    adam_bytes: u64,
    fnv1a64: String,
}


fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A training loop's state after `step` steps.
pub struct TrainingState<M> {
    /// The model being trained.
    pub model: M,
    /// Its optimiser.
    pub adam: Adam,
    /// Steps done.
    pub step: usize,
    /// The loop's RNG, at the position it had after `step` steps.
    pub rng: ChaCha8Rng,
}

/// Saves the state atomically.
pub fn save_training_state<M: Checkpointable>(path: &Path, model: &M, adam: &Adam, step: usize, rng: &ChaCha8Rng) -> Result<(), ModelError> {
    let model_bytes = encode(model, path)?;
    let adam_bytes = adam.state_bytes()?;
    let mut body = model_bytes.clone();
    body.extend_from_slice(&adam_bytes);
    let header = Header {
        step,
        rng_seed: hex(&rng.get_seed()),
        rng_stream: rng.get_stream(),
        rng_word_pos: rng.get_word_pos().to_string(),
        model_bytes: model_bytes.len() as u64,
        adam_bytes: adam_bytes.len() as u64,
        fnv1a64: format!("{:016x}", fnv1a64(&body)),
    };
    let header = serde_json::to_vec(&header).map_err(|e| ModelError::Checkpoint { path: path.into(), why: e.to_string() })?;
    let mut bytes = Vec::with_capacity(16 + header.len() + body.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&header);
    bytes.extend_from_slice(&body);
    write_atomic(path, &bytes)
}

/// Loads the state at `path` onto `device` (an autodiff device for training), or `None` when
/// there is no file. A file that is there but unreadable is an error, never a silent restart.
pub fn load_training_state<M: Checkpointable>(path: &Path, device: &Device, learning_rate: f64) -> Result<Option<TrainingState<M>>, ModelError> {
    use rand::SeedableRng;
    if !path.exists() {
        return Ok(None);
    }
    let fail = |why: String| ModelError::Checkpoint { path: path.to_path_buf(), why };
    let bytes = std::fs::read(path).map_err(|source| ModelError::Io { path: path.to_path_buf(), source })?;
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(fail("not a training-state file (bad magic)".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(fail(format!("format version {version}, this build reads {VERSION}")));
    }
    let header_end = 16 + u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    if bytes.len() < header_end {
        return Err(fail("truncated header".into()));
    }
    let header: Header = serde_json::from_slice(&bytes[16..header_end]).map_err(|e| fail(format!("malformed header: {e}")))?;
    let body = &bytes[header_end..];
    if body.len() as u64 != header.model_bytes + header.adam_bytes || format!("{:016x}", fnv1a64(body)) != header.fnv1a64 {
        return Err(fail("truncated or corrupted".into()));
    }
    let (model_bytes, adam_bytes) = body.split_at(header.model_bytes as usize);
    let model = decode(model_bytes, path, device)?;
    let adam = Adam::with_state(learning_rate, adam_bytes)?;
    let seed: Vec<u8> = (0..32)
        .map(|i| header.rng_seed.get(2 * i..2 * i + 2).and_then(|h| u8::from_str_radix(h, 16).ok()))
        .collect::<Option<_>>()
        .ok_or_else(|| fail("malformed RNG seed".into()))?;
    let mut rng = ChaCha8Rng::from_seed(seed.try_into().expect("32 bytes"));
    rng.set_stream(header.rng_stream);
    rng.set_word_pos(header.rng_word_pos.parse().map_err(|_| fail("malformed RNG position".into()))?);
    Ok(Some(TrainingState { model, adam, step: header.step, rng }))
}
