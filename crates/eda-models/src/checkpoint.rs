//! Versioned, checksummed, atomically written model checkpoints.
//!
//! Layout: the 8-byte magic `EDACKPT\0`, the format version (u32 LE), the header length (u32
//! LE), a JSON header `{kind, config, payload_bytes, payload_fnv1a64}`, then the parameters as
//! burnpack bytes. Loading rebuilds the model from the header's config and applies the
//! parameters, so a file of another model, another shape, another version, a truncated or a
//! corrupted file is an error that names the file, never a panic.

use std::io::Write;
use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{Bdm, BdmConfig, EpsNet, EpsNetConfig, GaussianPolicy, GaussianPolicyConfig, Gmm, GmmConfig, ModelError};

/// The checkpoint format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"EDACKPT\0";

/// A model that can be saved: a kind tag and a config that rebuilds its shapes.
pub trait Checkpointable: Module + Sized {
    /// The tag stored in the file, checked on load.
    const KIND: &'static str;
    /// The configuration stored beside the parameters.
    type Config: Serialize + DeserializeOwned;
    /// This model's configuration.
    fn checkpoint_config(&self) -> &Self::Config;
    /// A model of the right shapes (its weights are then overwritten).
    fn from_checkpoint_config(config: Self::Config, device: &Device) -> Result<Self, ModelError>;
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    kind: String,
    config: serde_json::Value,
    payload_bytes: u64,
    payload_fnv1a64: String,
}

/// FNV-1a, 64 bit: enough to catch truncation and bit rot, no dependency. Also the project's
/// content hash for cache keys and dataset digests.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, synced, renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelError> {
    let io = |source| ModelError::Io { path: path.to_path_buf(), source };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let mut tmp = PathBuf::from(path);
    tmp.set_file_name(format!(".{}.tmp-{}", path.file_name().and_then(|n| n.to_str()).unwrap_or("file"), std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// The bytes of a checkpoint of `model`; `path` only names errors.
pub fn encode<M: Checkpointable>(model: &M, path: &Path) -> Result<Vec<u8>, ModelError> {
    let fail = |why: String| ModelError::Checkpoint { path: path.to_path_buf(), why };
    let payload = model.clone().into_record().into_bytes().map_err(|e| fail(format!("cannot encode parameters: {e}")))?;
    let payload: &[u8] = &payload;
    let header = Header {
        kind: M::KIND.into(),
        config: serde_json::to_value(model.checkpoint_config()).map_err(|e| fail(e.to_string()))?,
        payload_bytes: payload.len() as u64,
        payload_fnv1a64: format!("{:016x}", fnv1a64(payload)),
    };
    let header = serde_json::to_vec(&header).map_err(|e| fail(e.to_string()))?;
    let mut bytes = Vec::with_capacity(16 + header.len() + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&header);
    bytes.extend_from_slice(payload);
    Ok(bytes)
}

/// Saves `model` to `path` (atomically).
pub fn save<M: Checkpointable>(model: &M, path: &Path) -> Result<(), ModelError> {
    write_atomic(path, &encode(model, path)?)
}

/// Loads a model of type `M` from `path` onto `device`.
pub fn load<M: Checkpointable>(path: &Path, device: &Device) -> Result<M, ModelError> {
    let bytes = std::fs::read(path).map_err(|source| ModelError::Io { path: path.to_path_buf(), source })?;
    decode(&bytes, path, device)
}

/// Decodes checkpoint `bytes` (read from `path`, which names errors) onto `device`.
pub fn decode<M: Checkpointable>(bytes: &[u8], path: &Path, device: &Device) -> Result<M, ModelError> {
    let fail = |why: String| ModelError::Checkpoint { path: path.to_path_buf(), why };
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(fail("not an EDA checkpoint (bad magic bytes)".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(fail(format!("format version {version}, this build reads version {FORMAT_VERSION}")));
    }
    let header_len = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    let header_end = 16usize.checked_add(header_len).filter(|&e| e <= bytes.len()).ok_or_else(|| fail("truncated header".into()))?;
    let header: Header = serde_json::from_slice(&bytes[16..header_end]).map_err(|e| fail(format!("malformed header: {e}")))?;
    if header.kind != M::KIND {
        return Err(fail(format!("holds a `{}`, expected a `{}`", header.kind, M::KIND)));
    }
    let payload = &bytes[header_end..];
    if payload.len() as u64 != header.payload_bytes {
        return Err(fail(format!("truncated or padded: {} parameter bytes, header says {}", payload.len(), header.payload_bytes)));
    }
    if format!("{:016x}", fnv1a64(payload)) != header.payload_fnv1a64 {
        return Err(fail("checksum mismatch: the file is corrupted".into()));
    }
    let config: M::Config = serde_json::from_value(header.config).map_err(|e| fail(format!("config: {e}")))?;
    let model = M::from_checkpoint_config(config, device).map_err(|e| fail(e.to_string()))?;
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(payload.to_vec())).map_err(|e| fail(format!("parameters: {e}")))?;
    model.try_load_record(record).map_err(|e| fail(format!("parameters do not fit the model: {e}")))
}

macro_rules! checkpointable {
    ($model:ty, $config:ty, $kind:literal, $getter:ident) => {
        impl Checkpointable for $model {
            const KIND: &'static str = $kind;
            type Config = $config;
            fn checkpoint_config(&self) -> &Self::Config {
                self.$getter()
            }
            fn from_checkpoint_config(config: Self::Config, device: &Device) -> Result<Self, ModelError> {
                <$model>::new(config, 0, device)
            }
        }
    };
}

checkpointable!(Bdm, BdmConfig, "bdm", config);
checkpointable!(EpsNet, EpsNetConfig, "eps_net", config);
checkpointable!(GaussianPolicy, GaussianPolicyConfig, "gaussian_policy", config);
checkpointable!(Gmm, GmmConfig, "gmm", config);
