//! Content-addressed stage artifacts: each stage's output lives under a hash of exactly the
//! config fields it depends on, so a sweep over beta reuses the behavior model it shares.
//! Files are written atomically (temporary file + rename), so a present file is a whole file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::ExperimentError;

/// FNV-1a over the canonical JSON of `fields`, as 16 hex digits.
pub fn stage_key(stage: &str, fields: &impl Serialize) -> String {
    let json = serde_json::to_string(fields).expect("stage fields serialise to JSON");
    format!("{:016x}", eda_models::checkpoint::fnv1a64(format!("{stage}:{json}").as_bytes()))
}

/// The cache folder of one experiment output folder.
#[derive(Debug, Clone)]
pub struct ArtifactCache {
    root: PathBuf,
}

impl ArtifactCache {
    /// The cache under `out/cache`.
    pub fn new(out: &Path) -> Self {
        Self::at(out.join("cache"))
    }

    /// The cache in the folder `root`.
    pub fn at(root: PathBuf) -> Self {
        Self { root }
    }

    /// The path of `stage`'s artifact `key` with extension `ext`.
    pub fn path(&self, stage: &str, key: &str, ext: &str) -> PathBuf {
        self.root.join(format!("{stage}-{key}.{ext}"))
    }

    /// The cache folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Creates the folder.
    pub fn create(&self) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(&self.root).map_err(|e| ExperimentError::io(&self.root, e))
    }
}

impl ArtifactCache {
    /// The checksum manifest: every finished artifact's name and FNV-1a 64 digest.
    pub fn manifest_path(&self) -> PathBuf {
        self.root.join("manifest.json")
    }

    /// The finished artifacts: everything but in-stage states (`.partial`), wall times
    /// (`.seconds`), temporary files and the manifest itself, sorted by name.
    fn artifacts(&self) -> Result<Vec<String>, ExperimentError> {
        let entries = std::fs::read_dir(&self.root).map_err(|e| ExperimentError::io(&self.root, e))?;
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| !n.starts_with('.') && !n.ends_with(".partial") && !n.ends_with(".seconds") && n != "manifest.json")
            .collect();
        names.sort();
        Ok(names)
    }

    /// Writes the checksum manifest of the artifacts present now (after a run).
    pub fn write_manifest(&self) -> Result<(), ExperimentError> {
        let mut digests = std::collections::BTreeMap::new();
        for name in self.artifacts()? {
            let path = self.root.join(&name);
            let bytes = std::fs::read(&path).map_err(|e| ExperimentError::io(&path, e))?;
            digests.insert(name, format!("{:016x}", eda_models::checkpoint::fnv1a64(&bytes)));
        }
        write_json(&self.manifest_path(), &digests)
    }

    /// Checks every artifact against the manifest: returns the number checked, or an error
    /// naming the first file that is missing, changed or not in the manifest.
    pub fn verify(&self) -> Result<usize, ExperimentError> {
        let manifest = self.manifest_path();
        let digests: std::collections::BTreeMap<String, String> = read_json(&manifest)?;
        for (name, digest) in &digests {
            let path = self.root.join(name);
            let bytes = std::fs::read(&path).map_err(|e| ExperimentError::io(&path, format!("listed in {} but unreadable: {e}", manifest.display())))?;
            let actual = format!("{:016x}", eda_models::checkpoint::fnv1a64(&bytes));
            if &actual != digest {
                return Err(ExperimentError::io(&path, format!("checksum {actual}, the manifest says {digest}: the file changed or is damaged")));
            }
        }
        if let Some(extra) = self.artifacts()?.into_iter().find(|n| !digests.contains_key(n)) {
            return Err(ExperimentError::io(&self.root.join(extra), "not in the manifest (written after the last finished run)"));
        }
        Ok(digests.len())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    eda_models::checkpoint::write_atomic(path, bytes).map_err(|e| ExperimentError::io(path, e))
}

/// Writes `value` as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), ExperimentError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| ExperimentError::io(path, e))?;
    write_atomic(path, text.as_bytes())
}

/// Reads JSON written by [`write_json`].
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| ExperimentError::io(path, format!("malformed: {e}")))
}

/// Writes 2D points as little-endian f32, atomically.
pub fn write_points(path: &Path, points: &[f32]) -> Result<(), ExperimentError> {
    let bytes: Vec<u8> = points.iter().flat_map(|v| v.to_le_bytes()).collect();
    write_atomic(path, &bytes)
}

/// Reads points written by [`write_points`], checking their number.
pub fn read_points(path: &Path, expected: usize) -> Result<Vec<f32>, ExperimentError> {
    let bytes = std::fs::read(path).map_err(|e| ExperimentError::io(path, e))?;
    if bytes.len() != expected * 2 * 4 {
        return Err(ExperimentError::io(path, format!("{} bytes, expected {} points", bytes.len(), expected)));
    }
    Ok(bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A metric read back from the cache must equal the one computed in memory, bit for bit, or
    /// a resumed run's report differs from an uninterrupted one (serde_json's default float
    /// parser is not correctly rounded; the workspace enables `float_roundtrip`).
    #[test]
    fn json_artifacts_round_trip_f64_bitwise() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let values: Vec<f64> = (0..20_000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                f64::from_bits(x >> 2) * if x & 1 == 0 { 1e-300 } else { 1.0 }
            })
            .filter(|v| v.is_finite())
            .chain([0.1 + 0.2, 1.0 / 3.0, 0.7912345678901234, f64::MIN_POSITIVE, 5e-324])
            .collect();
        let path = std::env::temp_dir().join(format!("eda-json-roundtrip-{}.json", std::process::id()));
        write_json(&path, &values).unwrap();
        let back: Vec<f64> = read_json(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(back.len(), values.len());
        let mismatches = values.iter().zip(&back).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        assert_eq!(mismatches, 0, "{mismatches} of {} values changed in the round trip", values.len());
    }
}

/// Records a stage's wall time (seconds, as text).
pub fn write_seconds(path: &Path, seconds: f64) -> Result<(), ExperimentError> {
    write_atomic(path, format!("{seconds:.1}\n").as_bytes())
}

/// A stage's recorded wall time; `None` when it was not recorded.
pub fn read_seconds(path: &Path) -> Option<f64> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}
