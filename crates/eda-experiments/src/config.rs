//! The experiment file: YAML with includes, typed with `deny_unknown_fields`, and every error
//! naming the file and the key path.
//!
//! ```yaml
//! include: base.yaml          # optional; this file's keys override the included ones
//! name: toy-beta              # names the run folder and the results folder
//! tasks: [8gaussians, moons]  # default: all six
//! seeds: [0, 1, 2]
//! toy:                        # eda_align::toy_pipeline::ToyConfig fields (defaults elsewhere)
//!   align: {beta: 0.3}
//! sweep:                      # a list for any dotted ToyConfig field; Cartesian product
//!   align.beta: [0.1, 0.3, 1.0]
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eda_data::ToyTask;
use serde::{Deserialize, Serialize};
use serde_yaml::{Mapping, Value};

use crate::ExperimentError;

/// An experiment as written (after includes are merged).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The experiment's name: `runs/<name>` holds its cache, `results/<name>` its report.
    pub name: String,
    /// The toy tasks to run.
    #[serde(default = "all_tasks")]
    pub tasks: Vec<ToyTask>,
    /// Training seeds.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Overrides of the toy run's defaults (a partial `ToyConfig`).
    #[serde(default = "empty_mapping")]
    pub toy: Value,
    /// Lists of values for dotted `ToyConfig` fields, expanded to their Cartesian product.
    #[serde(default)]
    pub sweep: BTreeMap<String, Vec<Value>>,
    /// What the report draws.
    #[serde(default)]
    pub report: ReportConfig,
}

/// Figures of the report.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportConfig {
    /// Draw the toy grid (tasks x data, behavior, target and aligned policy per beta).
    pub toy_grid: bool,
    /// Draw curves of the metrics over this swept field (e.g. `align.beta`, `k`).
    pub ablation: Option<String>,
    /// Keep each finished run's record beside the report (`<results>/runs/<id>.json`, its
    /// samples as grid images) and take a run whose keys match from there instead of computing
    /// it: for an experiment longer than one sitting, run a few seeds at a time (`--seed`) and
    /// commit their records. Off by default, so that a fresh clone's quickstart computes.
    pub commit_records: bool,
}

fn all_tasks() -> Vec<ToyTask> {
    ToyTask::ALL.to_vec()
}

fn default_seeds() -> Vec<u64> {
    vec![0]
}

fn empty_mapping() -> Value {
    Value::Mapping(Mapping::new())
}

/// A loaded experiment and the file it came from.
#[derive(Debug, Clone)]
pub struct LoadedExperiment {
    /// The file named on the command line.
    pub path: PathBuf,
    /// Its typed content.
    pub config: ExperimentConfig,
}

/// `error` at `key` of `file`, as the one-line message the CLI prints.
pub fn config_error(file: &Path, key: impl Into<String>, why: impl Into<String>) -> ExperimentError {
    ExperimentError::Config { file: file.to_path_buf(), key: key.into(), why: why.into() }
}

/// Reads `path` as YAML, naming the file in errors.
fn read_yaml(path: &Path) -> Result<Value, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|e| config_error(path, "-", format!("cannot read: {e}")))?;
    serde_yaml::from_str(&text).map_err(|e| config_error(path, "-", format!("not valid YAML: {e}")))
}

/// Reads `path` as YAML (no includes) and type-checks it as `T` over `T`'s defaults, naming
/// file and key in errors.
pub fn load_typed<T: Default + Serialize + serde::de::DeserializeOwned>(path: &Path) -> Result<T, ExperimentError> {
    typed_over_defaults(path, "", read_yaml(path)?)
}

/// `value` merged over `T::default()` and type-checked. A partial nested section then keeps
/// the defaults of the whole config (e.g. the toy run's alignment budget) instead of taking
/// the nested type's own defaults, which serde's `default` would give it.
pub fn typed_over_defaults<T: Default + Serialize + serde::de::DeserializeOwned>(file: &Path, prefix: &str, value: Value) -> Result<T, ExperimentError> {
    let mut merged = serde_yaml::to_value(T::default()).expect("defaults serialise");
    if !matches!(value, Value::Null) {
        merge(&mut merged, value);
    }
    typed(file, prefix, merged)
}

/// Reads a YAML file and merges its `include` chain (paths relative to the including file).
pub(crate) fn read_merged(path: &Path, depth: usize) -> Result<Value, ExperimentError> {
    if depth > 8 {
        return Err(config_error(path, "include", "includes nest deeper than 8 files (a cycle?)"));
    }
    let mut value = read_yaml(path)?;
    let Value::Mapping(map) = &mut value else {
        return Err(config_error(path, "-", "the top level must be a mapping of keys"));
    };
    anchor_paths(map, path.parent().unwrap_or(Path::new(".")));
    let Some(include) = map.remove("include") else {
        return Ok(value);
    };
    let Value::String(include) = include else {
        return Err(config_error(path, "include", "expected a file path"));
    };
    let base_path = path.parent().unwrap_or(Path::new(".")).join(include);
    if !base_path.is_file() {
        return Err(config_error(path, "include", format!("cannot read {}: no such file", base_path.display())));
    }
    let mut base = read_merged(&base_path, depth + 1)?;
    merge(&mut base, value);
    Ok(base)
}

/// Keys whose values are paths written relative to the file that holds them (`*` matches any
/// key). Each file of an include chain anchors its own before the merge, so a path in an
/// included file keeps pointing where its author meant, whichever file names it on the
/// command line.
const PATH_KEYS: &[&[&str]] = &[&["locomotion", "snapshot_root"], &["dataset_overrides", "*", "snapshot_root"]];

/// Rewrites the relative paths at [`PATH_KEYS`] in one file's mapping as `dir/<path>`.
fn anchor_paths(map: &mut Mapping, dir: &Path) {
    fn anchor(value: &mut Value, keys: &[&str], dir: &Path) {
        match (keys.split_first(), value) {
            (None, Value::String(path)) if Path::new(path.as_str()).is_relative() => *path = dir.join(path.as_str()).display().to_string(),
            (Some((&"*", rest)), Value::Mapping(map)) => map.values_mut().for_each(|v| anchor(v, rest, dir)),
            (Some((key, rest)), Value::Mapping(map)) => {
                if let Some(v) = map.get_mut(*key) {
                    anchor(v, rest, dir);
                }
            }
            _ => {}
        }
    }
    for (first, rest) in PATH_KEYS.iter().filter_map(|keys| keys.split_first()) {
        if let Some(value) = map.get_mut(*first) {
            anchor(value, rest, dir);
        }
    }
}

/// Deep merge: mappings merge key by key, anything else in `over` replaces `base`.
pub(crate) fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Mapping(base), Value::Mapping(over)) => {
            for (key, value) in over {
                match base.get_mut(&key) {
                    Some(existing) => merge(existing, value),
                    None => {
                        base.insert(key, value);
                    }
                }
            }
        }
        (base, over) => *base = over,
    }
}

/// Deserialises `value` into `T`, reporting the failing key path under `prefix`.
pub fn typed<T: serde::de::DeserializeOwned>(file: &Path, prefix: &str, value: Value) -> Result<T, ExperimentError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let key = match (prefix.is_empty(), path.as_str()) {
            (true, p) => p.to_string(),
            (false, ".") => prefix.to_string(),
            (false, p) => format!("{prefix}.{p}"),
        };
        config_error(file, key, e.into_inner().to_string())
    })
}

impl LoadedExperiment {
    /// Loads and type-checks `path` (with its includes). Run-level values are checked when the
    /// sweep is expanded.
    pub fn load(path: &Path) -> Result<Self, ExperimentError> {
        let merged = read_merged(path, 0)?;
        let config: ExperimentConfig = typed(path, "", merged)?;
        check_name(path, &config.name)?;
        if config.tasks.is_empty() {
            return Err(config_error(path, "tasks", "empty list: name at least one task"));
        }
        if config.seeds.is_empty() {
            return Err(config_error(path, "seeds", "empty list: give at least one seed"));
        }
        if !matches!(config.toy, Value::Mapping(_)) {
            return Err(config_error(path, "toy", "expected a mapping of ToyConfig fields"));
        }
        check_sweep(path, &config.sweep, "task", "report.ablation", config.report.ablation.as_ref())?;
        Ok(Self { path: path.to_path_buf(), config })
    }
}

/// An experiment's name must be a plain folder name: it names `runs/<name>` and `results/<name>`.
pub(crate) fn check_name(path: &Path, name: &str) -> Result<(), ExperimentError> {
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        return Err(config_error(path, "name", "must be a plain folder name"));
    }
    Ok(())
}

/// Every sweep list has a value, none sweeps what the top-level lists set (`<list>s` and
/// `seeds`), and the ablation axis (the key `axis_key`) is one of the swept fields.
pub(crate) fn check_sweep(path: &Path, sweep: &BTreeMap<String, Vec<Value>>, list: &str, axis_key: &str, axis: Option<&String>) -> Result<(), ExperimentError> {
    for (key, values) in sweep {
        if values.is_empty() {
            return Err(config_error(path, format!("sweep.{key}"), "empty list: give at least one value"));
        }
        if key == list || key == "seed" {
            return Err(config_error(path, format!("sweep.{key}"), format!("use the top-level `{list}s` / `seeds` lists")));
        }
    }
    if let Some(axis) = axis.filter(|axis| !sweep.contains_key(*axis)) {
        return Err(config_error(path, axis_key, format!("`{axis}` is not a swept field")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path in an included file resolves against that file, one in the including file against
    /// it, and an absolute path stays as written.
    #[test]
    fn paths_resolve_against_the_file_that_holds_them() {
        let root = std::env::temp_dir().join(format!("eda-config-paths-{}", std::process::id()));
        let deep = root.join("a").join("b");
        for dir in [root.join("snaps"), root.join("a/here"), deep.join("mine")] {
            std::fs::create_dir_all(dir).unwrap();
        }
        std::fs::write(root.join("a/base.yaml"), "locomotion: {snapshot_root: ../snaps, seed: 1}\ndataset_overrides: {hopper-medium: {snapshot_root: here}, walker2d-medium: {snapshot_root: /abs}}\n").unwrap();
        std::fs::write(deep.join("top.yaml"), "include: ../base.yaml\nlocomotion: {seed: 2}\n").unwrap();
        std::fs::write(deep.join("own.yaml"), "include: ../base.yaml\nlocomotion: {snapshot_root: mine}\n").unwrap();
        // The folder a merged path names (the paths are not normalised, only anchored).
        let folder = |value: &Value, keys: &[&str]| {
            let path = keys.iter().fold(value.clone(), |v, k| v[*k].clone());
            std::fs::canonicalize(path.as_str().unwrap()).unwrap()
        };
        let top = read_merged(&deep.join("top.yaml"), 0).unwrap();
        let own = read_merged(&deep.join("own.yaml"), 0).unwrap();
        let root = std::fs::canonicalize(&root).unwrap();
        assert_eq!(folder(&top, &["locomotion", "snapshot_root"]), root.join("snaps"));
        assert_eq!(top["locomotion"]["seed"], Value::Number(2.into()));
        assert_eq!(folder(&top, &["dataset_overrides", "hopper-medium", "snapshot_root"]), root.join("a/here"));
        assert_eq!(top["dataset_overrides"]["walker2d-medium"]["snapshot_root"], Value::String("/abs".into()));
        assert_eq!(folder(&own, &["locomotion", "snapshot_root"]), root.join("a/b/mine"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
