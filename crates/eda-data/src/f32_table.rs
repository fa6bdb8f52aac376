//! A Parquet table of named f32 vector columns with one JSON metadata entry: the storage of
//! derived artifacts such as alignment sets, for crates that should not depend on Arrow.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, FixedSizeListArray, Float32Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;

use crate::DataError;

/// One column: a name, the vector width of each row, and the values row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct F32Column {
    /// The column name.
    pub name: String,
    /// Values per row (at least 1).
    pub width: usize,
    /// `[rows, width]`, row-major.
    pub values: Vec<f32>,
}

/// Writes `batch` with `schema` to `path` atomically (temporary file in the same folder, then rename).
pub(crate) fn write_batch_atomic(path: &Path, schema: Arc<Schema>, columns: Vec<ArrayRef>) -> Result<(), DataError> {
    let io = |why: String| DataError::Io { path: path.to_path_buf(), why };
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| io(e.to_string()))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("table");
    let temporary = path.with_file_name(format!(".tmp-{}-{name}", std::process::id()));
    let result = (|| {
        let file = File::create(&temporary).map_err(|e| io(e.to_string()))?;
        let mut writer = ArrowWriter::try_new(file, schema, None).map_err(|e| io(e.to_string()))?;
        writer.write(&batch).map_err(|e| io(e.to_string()))?;
        writer.close().map_err(|e| io(e.to_string()))?;
        std::fs::rename(&temporary, path).map_err(|e| io(e.to_string()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// A fixed-size-list field of non-null f32.
pub(crate) fn f32_list_field(name: &str, width: usize) -> Field {
    Field::new(name, DataType::FixedSizeList(Arc::new(Field::new("item", DataType::Float32, false)), width as i32), false)
}

/// `values` as fixed-size lists of `width`.
pub(crate) fn f32_lists(values: Vec<f32>, width: usize) -> FixedSizeListArray {
    let field = Arc::new(Field::new("item", DataType::Float32, false));
    FixedSizeListArray::new(field, width as i32, Arc::new(Float32Array::from(values)), None)
}

/// The values of column `name` of `batch`, checked to be f32 lists of `width` (`None`: any).
pub(crate) fn read_f32_lists(batch: &RecordBatch, name: &str, width: Option<usize>, origin: &str) -> Result<(usize, Vec<f32>), DataError> {
    let bad = |why: String| DataError::Malformed { origin: origin.into(), column: name.into(), why };
    let array = batch.column_by_name(name).ok_or_else(|| bad("missing column".into()))?;
    let list = array.as_any().downcast_ref::<FixedSizeListArray>().ok_or_else(|| bad(format!("expected fixed-size lists of f32, got {}", array.data_type())))?;
    let found = list.value_length() as usize;
    if let Some(width) = width.filter(|&w| w != found) {
        return Err(bad(format!("vectors of {found} values, the metadata says {width}")));
    }
    let values = list.values().as_any().downcast_ref::<Float32Array>().ok_or_else(|| bad(format!("expected f32 values, got {}", list.values().data_type())))?;
    Ok((found, values.values().to_vec()))
}

/// The metadata entry `meta_key` and the record batches of the Parquet file at `path`.
pub(crate) fn read_batches(path: &Path, meta_key: &str) -> Result<(String, Vec<RecordBatch>), DataError> {
    let io = |why: String| DataError::Io { path: path.to_path_buf(), why };
    let file = File::open(path).map_err(|e| io(e.to_string()))?;
    let file_bytes = file.metadata().map(|m| m.len()).unwrap_or(0);
    // The parquet crate panics on some malformed footers (an unknown enum value in its thrift
    // decoder, found by fuzzing): a damaged file is an error here, not a crash.
    let decoded = std::panic::catch_unwind(move || {
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| io(format!("not a Parquet file: {e}")))?;
        // A damaged footer can declare billions of rows; refuse what the file cannot hold
        // (found by fuzzing: the read allocated without bound). 1024x leaves room for any
        // real compression of these columns.
        let metadata = builder.metadata();
        let leaves = metadata.file_metadata().schema_descr().num_columns() as i128;
        let declared = metadata.row_groups().iter().map(|g| (g.total_byte_size() as i128).max(g.num_rows() as i128 * leaves)).sum::<i128>();
        if declared > 1024 * file_bytes as i128 + (16 << 20) {
            return Err(io(format!("the metadata declares {declared} bytes of data, more than a {file_bytes}-byte file can hold")));
        }
        let meta = builder.schema().metadata().get(meta_key).cloned().ok_or_else(|| DataError::Malformed {
            origin: path.display().to_string(),
            column: "metadata".into(),
            why: format!("no `{meta_key}` entry"),
        })?;
        let reader = builder.with_batch_size(1 << 16).build().map_err(|e| io(e.to_string()))?;
        let batches = reader.collect::<Result<Vec<_>, _>>().map_err(|e| io(e.to_string()))?;
        Ok((meta, batches))
    });
    decoded.unwrap_or_else(|_| Err(io("malformed Parquet file (its decoder gave up)".into())))
}

/// Writes equally long f32 vector columns and `meta` (JSON) under `meta_key`, atomically.
pub fn write_f32_table(path: &Path, meta_key: &str, meta: &str, columns: Vec<F32Column>) -> Result<(), DataError> {
    let origin = path.display().to_string();
    let rows = columns.first().map(|c| c.values.len() / c.width.max(1)).unwrap_or(0);
    for c in &columns {
        if c.width == 0 || c.values.len() != rows * c.width {
            return Err(DataError::Malformed { origin, column: c.name.clone(), why: format!("{} values are not {rows} rows of {}", c.values.len(), c.width) });
        }
    }
    let fields: Vec<Field> = columns.iter().map(|c| f32_list_field(&c.name, c.width)).collect();
    let schema = Arc::new(Schema::new(fields).with_metadata(HashMap::from([(meta_key.to_string(), meta.to_string())])));
    let arrays: Vec<ArrayRef> = columns.into_iter().map(|c| Arc::new(f32_lists(c.values, c.width)) as ArrayRef).collect();
    write_batch_atomic(path, schema, arrays)
}

/// Reads the metadata entry `meta_key` and every column of a file written by
/// [`write_f32_table`]; every value must be finite.
pub fn read_f32_table(path: &Path, meta_key: &str) -> Result<(String, Vec<F32Column>), DataError> {
    let origin = path.display().to_string();
    let (meta, batches) = read_batches(path, meta_key)?;
    let names: Vec<String> = batches.first().map(|b| b.schema().fields().iter().map(|f| f.name().clone()).collect()).unwrap_or_default();
    let mut columns: Vec<F32Column> = names.into_iter().map(|name| F32Column { name, width: 0, values: Vec::new() }).collect();
    for batch in &batches {
        for column in &mut columns {
            let (width, values) = read_f32_lists(batch, &column.name, None, &origin)?;
            column.width = width;
            column.values.extend(values);
        }
    }
    for column in &columns {
        if let Some(i) = column.values.iter().position(|v| !v.is_finite()) {
            return Err(DataError::Malformed { origin: origin.clone(), column: column.name.clone(), why: format!("non-finite value {} at flat index {i}", column.values[i]) });
        }
    }
    Ok((meta, columns))
}
