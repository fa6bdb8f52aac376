//! Typed reads of HDF5 datasets for the importers, each failure naming the file and the key.

use std::path::Path;

use hdf5::types::TypeDescriptor;
use hdf5::Group;

use crate::DataError;

/// An error at `key` of `file`.
pub fn malformed(file: &Path, key: &str, why: impl Into<String>) -> DataError {
    DataError::Malformed { origin: file.display().to_string(), column: key.into(), why: why.into() }
}

/// Opens an HDF5 file for reading.
pub fn open(file: &Path) -> Result<hdf5::File, DataError> {
    hdf5::File::open(file).map_err(|e| DataError::Io { path: file.to_path_buf(), why: format!("not a readable HDF5 file: {e}") })
}

/// Refuses a dataset that declares more values than its file could hold: a damaged or hostile
/// header would otherwise make the read allocate terabytes (found by fuzzing). 64x the file
/// size leaves room for compressed data; float observations do not compress further.
fn check_size(file: &Path, key: &str, ds: &hdf5::Dataset, value_bytes: usize) -> Result<(), DataError> {
    let file_bytes = std::fs::metadata(file).map(|m| m.len() as u128).unwrap_or(0);
    let declared = ds.shape().iter().fold(1u128, |n, &d| n.saturating_mul(d as u128)).saturating_mul(value_bytes as u128);
    if declared > 64 * file_bytes + (1 << 20) {
        return Err(malformed(file, key, format!("shape {:?} declares {declared} bytes, more than a {file_bytes}-byte file can hold", ds.shape())));
    }
    Ok(())
}

/// The dataset `key` of `group` as f32 values with its shape. Floats of any width are accepted
/// (and rounded to f32); anything else is a dtype error.
pub fn floats(file: &Path, group: &Group, key: &str) -> Result<(Vec<f32>, Vec<usize>), DataError> {
    let ds = group.dataset(key).map_err(|_| malformed(file, key, "missing"))?;
    let dtype = ds.dtype().and_then(|t| t.to_descriptor()).map_err(|e| malformed(file, key, format!("unreadable dtype: {e}")))?;
    if !matches!(dtype, TypeDescriptor::Float(_)) {
        return Err(malformed(file, key, format!("dtype {dtype}, expected floating point")));
    }
    check_size(file, key, &ds, 4)?;
    let values = ds.read_raw::<f32>().map_err(|e| malformed(file, key, e.to_string()))?;
    Ok((values, ds.shape()))
}

/// The dataset `key` of `group` as flags: booleans or integers (non-zero is true).
pub fn flags(file: &Path, group: &Group, key: &str) -> Result<Vec<bool>, DataError> {
    let ds = group.dataset(key).map_err(|_| malformed(file, key, "missing"))?;
    let dtype = ds.dtype().and_then(|t| t.to_descriptor()).map_err(|e| malformed(file, key, format!("unreadable dtype: {e}")))?;
    check_size(file, key, &ds, 8)?;
    let values = match dtype {
        TypeDescriptor::Boolean => ds.read_raw::<bool>(),
        TypeDescriptor::Integer(_) | TypeDescriptor::Unsigned(_) => ds.read_raw::<i64>().map(|v| v.into_iter().map(|x| x != 0).collect()),
        other => return Err(malformed(file, key, format!("dtype {other}, expected booleans"))),
    };
    let values = values.map_err(|e| malformed(file, key, e.to_string()))?;
    if ds.shape().len() != 1 {
        return Err(malformed(file, key, format!("shape {:?}, expected one value per step", ds.shape())));
    }
    Ok(values)
}

/// Checks that `shape` is `[rows, ..]` with one trailing width (or none for `width == 1`).
pub fn rows_of(file: &Path, key: &str, shape: &[usize], rows: usize) -> Result<usize, DataError> {
    let (n, width) = match shape {
        [n] => (*n, 1),
        [n, w] => (*n, *w),
        other => return Err(malformed(file, key, format!("shape {other:?}, expected [steps] or [steps, dim]"))),
    };
    if n != rows {
        return Err(malformed(file, key, format!("{n} rows, expected {rows} (ragged lengths)")));
    }
    Ok(width)
}
