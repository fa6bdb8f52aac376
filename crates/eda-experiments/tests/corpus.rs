//! The bad-input corpus: configs, datasets and checkpoints that must each be refused with a
//! non-zero exit code (never a panic's 101), a one-line message naming the file and the field,
//! and no output file left behind. Generated here, so the corpus is the code; the count is
//! printed.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, RecordBatch, UInt64Array};
use arrow_schema::{DataType, Field, Schema};

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eda-corpus-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One refused input: the arguments, what the message must contain, and a path that must not
/// exist afterwards (the output the command would have written).
struct Case {
    name: &'static str,
    args: Vec<String>,
    message: Vec<String>,
    no_output: Option<PathBuf>,
}

/// Runs the case; `Err` says what was wrong with the refusal.
fn check(case: &Case) -> Result<(), String> {
    let output = Command::new(env!("CARGO_BIN_EXE_eda")).args(&case.args).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).trim().to_string();
    let last = stderr.lines().last().unwrap_or("");
    let code = output.status.code();
    if !code.is_some_and(|c| c != 0 && c != 101) {
        return Err(format!("{}: exit code {code:?} (101 is a panic): {stderr}", case.name));
    }
    if !last.starts_with("error: ") {
        return Err(format!("{}: the last line should be the error: {stderr}", case.name));
    }
    if let Some(needle) = case.message.iter().find(|n| !last.contains(n.as_str())) {
        return Err(format!("{}: `{needle}` missing in: {last}", case.name));
    }
    if let Some(path) = case.no_output.as_ref().filter(|p| p.exists()) {
        return Err(format!("{}: {} was written", case.name, path.display()));
    }
    println!("refused {:<28} exit {} | {last}", case.name, code.unwrap());
    Ok(())
}

fn s(x: impl AsRef<Path>) -> String {
    x.as_ref().display().to_string()
}

/// A transitions-shaped Parquet file written by hand: observation width `width` (the metadata
/// says 3), `rows` rows, `nan` puts a NaN into the observations.
fn raw_transitions(path: &Path, rows: usize, width: usize, nan: bool) {
    let list = |name: &str, w: usize, mut values: Vec<f32>| {
        if nan && name == "observations" && !values.is_empty() {
            values[0] = f32::NAN;
        }
        let field = Arc::new(Field::new("item", DataType::Float32, false));
        (Field::new(name, DataType::FixedSizeList(field.clone(), w as i32), false), Arc::new(FixedSizeListArray::new(field, w as i32, Arc::new(Float32Array::from(values)), None)) as ArrayRef)
    };
    let (f1, c1) = list("observations", width, vec![0.5; rows * width]);
    let (f2, c2) = list("actions", 2, vec![0.1; rows * 2]);
    let (f3, c3) = list("next_observations", width, vec![0.5; rows * width]);
    let meta = r#"{"environment":"test","source":"corpus","seed":0,"observation_dim":3,"action_dim":2}"#;
    let schema = Schema::new(vec![
        f1,
        f2,
        f3,
        Field::new("rewards", DataType::Float32, false),
        Field::new("terminals", DataType::Boolean, false),
        Field::new("timeouts", DataType::Boolean, false),
        Field::new("episode_ids", DataType::UInt64, false),
    ])
    .with_metadata([(eda_data::META_KEY.to_string(), meta.to_string())].into());
    let columns: Vec<ArrayRef> = vec![
        c1,
        c2,
        c3,
        Arc::new(Float32Array::from(vec![1.0; rows])),
        Arc::new(BooleanArray::from(vec![false; rows])),
        Arc::new(BooleanArray::from(vec![false; rows])),
        Arc::new(UInt64Array::from(vec![0; rows])),
    ];
    let batch = RecordBatch::try_new(Arc::new(schema), columns).unwrap();
    let mut writer = parquet::arrow::ArrowWriter::try_new(std::fs::File::create(path).unwrap(), batch.schema(), None).unwrap();
    writer.write(&batch).unwrap();
    writer.close().unwrap();
}

#[test]
fn every_bad_input_is_refused_with_file_and_field_and_no_output() {
    let dir = scratch();
    let write = |name: &str, body: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        path
    };
    let mut cases = Vec::new();

    // Experiment configs (`eda run --dry-run`).
    let configs: &[(&str, &str, &str)] = &[
        ("yaml_syntax", "name: x\ntoy: [unclosed\n", "not valid YAML"),
        ("top_level_list", "- a\n- b\n", "mapping"),
        ("empty_file", "", "mapping"),
        ("unknown_key", "name: x\ntoy:\n  align: {betta: 0.3}\n", "toy.align.betta"),
        ("wrong_type", "name: x\ntoy:\n  k: sixteen\n", "toy.k"),
        ("negative_beta", "name: x\ntoy:\n  align: {beta: -1.0}\n", "toy.align.beta"),
        ("zero_k", "name: x\ntoy:\n  k: 0\n", "toy.k"),
        ("data_fraction_2", "name: x\ntoy:\n  data_fraction: 2.0\n", "toy.data_fraction"),
        ("empty_sweep", "name: x\nsweep:\n  align.beta: []\n", "sweep.align.beta"),
        ("sweep_unknown_key", "name: x\nsweep:\n  align.betta: [0.1]\n", "align.betta"),
        ("empty_seeds", "name: x\nseeds: []\n", "seeds"),
        ("bad_name", "name: ../x\n", "name"),
    ];
    for (name, body, key) in configs {
        let path = write(&format!("{name}.yaml"), body.as_bytes());
        cases.push(Case { name, args: vec!["run".into(), s(&path), "--dry-run".into()], message: vec![s(&path), key.to_string()], no_output: None });
    }
    // Includes that recurse without end.
    let a = write("cycle_a.yaml", b"include: cycle_b.yaml\nname: a\n");
    write("cycle_b.yaml", b"include: cycle_a.yaml\nname: b\n");
    cases.push(Case { name: "include_cycle", args: vec!["run".into(), s(&a), "--dry-run".into()], message: vec!["include".into(), "deeper than 8".into()], no_output: None });

    // Critic and SAC job configs.
    let data = dir.join("moons.parquet");
    assert!(Command::new(env!("CARGO_BIN_EXE_eda")).args(["data", "toy", "--task", "moons", "--size", "500", "--out", &s(&data)]).status().unwrap().success());
    for (name, body, key) in [("critic_expectile", "iql: {expectile: 1.0}\n", "iql.expectile"), ("critic_unknown", "iql: {tau: 0.7}\n", "iql.tau"), ("critic_hidden", "hidden: []\n", "hidden"), ("critic_margin", "iql: {conservative: {weight: 1.0, actions: 2, margin: -1.0}}\n", "iql.conservative.margin")] {
        let path = write(&format!("{name}.yaml"), body.as_bytes());
        let out = dir.join(format!("{name}-out"));
        cases.push(Case { name, args: vec!["critic".into(), s(&data), "--config".into(), s(&path), "--out".into(), s(&out)], message: vec![s(&path), key.into()], no_output: Some(out) });
    }
    for (name, body, key) in [("sac_discount", "discount: 1.5\n", "discount"), ("sac_type", "total_steps: many\n", "total_steps")] {
        let path = write(&format!("{name}.yaml"), body.as_bytes());
        let out = dir.join(format!("{name}-out"));
        cases.push(Case { name, args: vec!["sac".into(), "--env".into(), "hopper".into(), "--config".into(), s(&path), "--out".into(), s(&out)], message: vec![s(&path), key.into()], no_output: Some(out) });
    }
    let out = dir.join("sac-ant");
    cases.push(Case { name: "sac_unknown_env", args: vec!["sac".into(), "--env".into(), "ant".into(), "--out".into(), s(&out)], message: vec!["env".into(), "ant".into()], no_output: Some(out) });

    // Datasets.
    let bytes = std::fs::read(&data).unwrap();
    let truncated = write("truncated.parquet", &bytes[..bytes.len() / 2]);
    let garbage = write("garbage.parquet", b"PAR1 this is not parquet");
    let empty = write("empty.parquet", b"");
    let nan = dir.join("nan.parquet");
    raw_transitions(&nan, 10, 3, true);
    let wrong_dims = dir.join("wrong_dims.parquet");
    raw_transitions(&wrong_dims, 10, 4, false);
    let no_rows = dir.join("no_rows.parquet");
    raw_transitions(&no_rows, 0, 3, false);
    for (name, path, field) in [
        ("parquet_truncated", &truncated, "Parquet"),
        ("parquet_garbage", &garbage, "Parquet"),
        ("parquet_empty_file", &empty, "Parquet"),
        ("parquet_nan", &nan, "observations"),
        ("parquet_wrong_dims", &wrong_dims, "observations"),
        ("parquet_no_rows", &no_rows, "empty"),
    ] {
        cases.push(Case { name, args: vec!["data".into(), "inspect".into(), s(path)], message: vec![s(path), field.into()], no_output: None });
        let out = dir.join(format!("{name}-critic"));
        cases.push(Case { name: "critic_on_bad_data", args: vec!["critic".into(), s(path), "--out".into(), s(&out)], message: vec![s(path)], no_output: Some(out) });
    }
    for (name, path) in [("hdf5_truncated", write("truncated.hdf5", b"\x89HDF\r\n\x1a\n truncated")), ("hdf5_garbage", write("garbage.hdf5", b"not hdf5 at all"))] {
        let out = dir.join(format!("{name}.parquet"));
        cases.push(Case { name, args: vec!["data".into(), "d4rl".into(), s(&path), "--env".into(), "hopper".into(), "--out".into(), s(&out)], message: vec![s(&path)], no_output: Some(out) });
    }

    // Checkpoints: a truncated resumable state, and a checkpoint of another model.
    let resume = dir.join("critic-resume");
    std::fs::create_dir_all(&resume).unwrap();
    std::fs::write(resume.join("critic.partial"), b"EDATRAIN\x01\x00\x00\x00\xff\x00\x00\x00{").unwrap();
    cases.push(Case { name: "state_truncated", args: vec!["critic".into(), s(&data), "--out".into(), s(&resume)], message: vec!["critic.partial".into(), "truncated".into()], no_output: Some(resume.join("critic.ckpt")) });
    let sac_out = dir.join("sac-wrong-model");
    std::fs::create_dir_all(&sac_out).unwrap();
    let cfg = write("sac_ok.yaml", b"hidden: [8]\ntotal_steps: 10\nwarmup_steps: 5\n");
    std::fs::write(sac_out.join("run.json"), br#"{"env":"hopper","seed":0,"config":{}}"#).unwrap();
    cases.push(Case { name: "sac_other_run", args: vec!["sac".into(), "--env".into(), "hopper".into(), "--config".into(), s(&cfg), "--out".into(), s(&sac_out)], message: vec!["run.json".into(), "refusing".into()], no_output: Some(sac_out.join("snapshots")) });

    let failures: Vec<String> = cases.iter().filter_map(|c| check(c).err()).collect();
    println!("{} of {} bad inputs refused as required", cases.len() - failures.len(), cases.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Files under `tests/corpus/<kind>/`, sorted.
fn corpus_files(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus").join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

/// The stored corpus (seed inputs and what fuzzing found), through the same calls as the fuzz
/// targets: no input may panic.
#[cfg(all(feature = "hdf5", feature = "mujoco"))]
#[test]
fn the_stored_corpus_replays_without_a_panic() {
    use eda_experiments::config::LoadedExperiment;
    use eda_experiments::sweep::expand;
    let configs = corpus_files("config");
    for path in &configs {
        let refused = match eda_experiments::locomotion_config::is_locomotion(path) {
            Ok(true) => eda_experiments::locomotion_config::LocomotionExperiment::load(path, None).is_err(),
            _ => LoadedExperiment::load(path).and_then(|e| expand(&e, None)).is_err(),
        };
        println!("corpus {}: {}", path.display(), if refused { "refused" } else { "accepted" });
    }
    let data = corpus_files("data");
    // Its own folder: `scratch()` is the other test's, which runs beside this one.
    let dir = std::env::temp_dir().join(format!("eda-corpus-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scratch = dir.join("input");
    for path in &data {
        let bytes = std::fs::read(path).unwrap();
        let Some((&which, rest)) = bytes.split_first() else { continue };
        std::fs::write(&scratch, rest).unwrap();
        let refused = match which % 5 {
            0 => eda_data::Transitions::read_parquet(&scratch).is_err(),
            1 => eda_align::AlignmentSet::read_parquet(&scratch).is_err(),
            2 => eda_data::import_d4rl(&scratch, "hopper", "corpus").is_err(),
            3 => eda_data::import_minari(&scratch, "hopper", "corpus").is_err(),
            _ => eda_models::checkpoint::decode::<eda_models::Bdm>(rest, &scratch, &burn::tensor::Device::flex()).is_err(),
        };
        println!("corpus {}: {}", path.display(), if refused { "refused" } else { "accepted" });
    }
    println!("{} stored config inputs and {} stored data inputs replayed without a panic", configs.len(), data.len());
}
