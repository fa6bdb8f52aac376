//! The Parquet round trip is lossless and keeps the metadata; malformed sets and files are
//! refused with errors that name the file and the column.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, Float64Array, RecordBatch, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta, META_KEY};
use parquet::arrow::ArrowWriter;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eda-transitions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn meta() -> TransitionsMeta {
    TransitionsMeta { environment: "hopper".into(), source: "test".into(), seed: 7, observation_dim: 3, action_dim: 2 }
}

fn columns(n: usize, seed: u64) -> TransitionColumns {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut floats = |k: usize| (0..k).map(|_| rng.random_range(-10.0f32..10.0)).collect::<Vec<_>>();
    let mut c = TransitionColumns {
        observations: floats(3 * n),
        actions: floats(2 * n),
        next_observations: floats(3 * n),
        rewards: floats(n),
        terminals: (0..n).map(|i| i % 7 == 6).collect(),
        timeouts: (0..n).map(|i| i % 11 == 10).collect(),
        episode_ids: (0..n as u64).map(|i| i / 5).collect(),
    };
    // Values a lossy path would mangle: negative zero, a subnormal, the extremes.
    c.rewards[0] = -0.0;
    c.rewards[1] = f32::MIN_POSITIVE / 4.0;
    c.actions[0] = f32::MAX;
    c.actions[1] = f32::MIN;
    c
}

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn parquet_round_trip_is_bitwise_lossless_and_keeps_the_metadata() {
    let set = Transitions::new(meta(), columns(1000, 1), "test").unwrap();
    let path = scratch("round_trip.parquet");
    set.write_parquet(&path).unwrap();
    let back = Transitions::read_parquet(&path).unwrap();
    assert_eq!(back.meta(), set.meta());
    assert_eq!(bits(back.observations()), bits(set.observations()));
    assert_eq!(bits(back.actions()), bits(set.actions()));
    assert_eq!(bits(back.next_observations()), bits(set.next_observations()));
    assert_eq!(bits(back.rewards()), bits(set.rewards()));
    assert_eq!(back.terminals(), set.terminals());
    assert_eq!(back.timeouts(), set.timeouts());
    assert_eq!(back.episode_ids(), set.episode_ids());
    assert_eq!(back, set);
}

#[test]
fn malformed_sets_are_refused_naming_the_column() {
    let error = |c: TransitionColumns, m: TransitionsMeta| Transitions::new(m, c, "unit").unwrap_err().to_string();
    let mut c = columns(10, 2);
    c.actions.pop();
    assert_eq!(error(c, meta()), "unit: actions: 19 values, expected 10 rows x 2 (from the metadata)");
    let mut c = columns(10, 2);
    c.next_observations[4] = f32::NAN;
    assert_eq!(error(c, meta()), "unit: next_observations: non-finite value NaN at flat index 4");
    let mut c = columns(10, 2);
    c.rewards[3] = f32::INFINITY;
    assert_eq!(error(c, meta()), "unit: rewards: non-finite value inf at flat index 3");
    let mut c = columns(10, 2);
    c.timeouts.truncate(9);
    assert_eq!(error(c, meta()), "unit: timeouts: 9 rows, expected 10");
    assert_eq!(error(TransitionColumns::default(), meta()), "unit: rewards: the set is empty");
    // Action dims that disagree with the metadata.
    assert_eq!(error(columns(10, 2), TransitionsMeta { action_dim: 3, ..meta() }), "unit: actions: 20 values, expected 10 rows x 3 (from the metadata)");
}

/// Writes a Parquet file with the given columns (name, array) and metadata.
fn write_raw(name: &str, columns: Vec<(&str, ArrayRef)>, metadata: Option<String>) -> PathBuf {
    let fields: Vec<Field> = columns.iter().map(|(n, a)| Field::new(*n, a.data_type().clone(), false)).collect();
    let mut schema = Schema::new(fields);
    if let Some(m) = metadata {
        schema = schema.with_metadata(HashMap::from([(META_KEY.to_string(), m)]));
    }
    let schema = Arc::new(schema);
    let batch = RecordBatch::try_new(schema.clone(), columns.into_iter().map(|(_, a)| a).collect()).unwrap();
    let path = scratch(name);
    let mut writer = ArrowWriter::try_new(std::fs::File::create(&path).unwrap(), schema, None).unwrap();
    writer.write(&batch).unwrap();
    writer.close().unwrap();
    path
}

fn lists(values: Vec<f32>, width: i32) -> ArrayRef {
    Arc::new(FixedSizeListArray::new(Arc::new(Field::new("item", DataType::Float32, false)), width, Arc::new(Float32Array::from(values)), None))
}

fn good_columns(n: usize, action_width: i32) -> Vec<(&'static str, ArrayRef)> {
    vec![
        ("observations", lists(vec![0.5; 3 * n], 3)),
        ("actions", lists(vec![0.1; action_width as usize * n], action_width)),
        ("next_observations", lists(vec![0.5; 3 * n], 3)),
        ("rewards", Arc::new(Float32Array::from(vec![1.0f32; n])) as ArrayRef),
        ("terminals", Arc::new(BooleanArray::from(vec![false; n])) as ArrayRef),
        ("timeouts", Arc::new(BooleanArray::from(vec![false; n])) as ArrayRef),
        ("episode_ids", Arc::new(UInt64Array::from(vec![0u64; n])) as ArrayRef),
    ]
}

#[test]
fn malformed_files_are_refused_naming_file_and_column() {
    let meta_json = serde_json::to_string(&meta()).unwrap();
    let good = write_raw("good.parquet", good_columns(4, 2), Some(meta_json.clone()));
    assert_eq!(Transitions::read_parquet(&good).unwrap().len(), 4);

    let check = |path: PathBuf, expected: &str| {
        let error = Transitions::read_parquet(&path).unwrap_err().to_string();
        assert_eq!(error, format!("{}: {expected}", path.display()));
    };
    check(write_raw("no_meta.parquet", good_columns(4, 2), None), "metadata: no `eda.transitions` entry");
    let mut missing = good_columns(4, 2);
    missing.retain(|(n, _)| *n != "timeouts");
    check(write_raw("missing.parquet", missing, Some(meta_json.clone())), "timeouts: missing column");
    let mut wrong_type = good_columns(4, 2);
    wrong_type[3] = ("rewards", Arc::new(Float64Array::from(vec![1.0f64; 4])));
    check(write_raw("wrong_type.parquet", wrong_type, Some(meta_json.clone())), "rewards: expected f32, got Float64");
    check(write_raw("wide_actions.parquet", good_columns(4, 3), Some(meta_json.clone())), "actions: vectors of 3 values, the metadata says 2");
    let mut nan = good_columns(4, 2);
    nan[3] = ("rewards", Arc::new(Float32Array::from(vec![1.0, f32::NAN, 1.0, 1.0])));
    check(write_raw("nan.parquet", nan, Some(meta_json)), "rewards: non-finite value NaN at flat index 1");
    let not_parquet = scratch("not.parquet");
    std::fs::write(&not_parquet, b"hello").unwrap();
    assert!(Transitions::read_parquet(&not_parquet).unwrap_err().to_string().contains("not a Parquet file"));
}
