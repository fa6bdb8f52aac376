//! Sweep expansion: tasks x seeds x the Cartesian product of every `sweep` list, each
//! combination written into the `toy` section and type-checked as a `ToyConfig`.

use std::collections::BTreeMap;

use eda_align::toy_pipeline::ToyConfig;
use eda_align::AlignError;
use serde_yaml::{Mapping, Value};

use crate::config::{config_error, typed_over_defaults, LoadedExperiment};
use crate::ExperimentError;

/// One run of an experiment.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// A readable unique name: task, seed and the swept values.
    pub id: String,
    /// Everything the run depends on.
    pub toy: ToyConfig,
    /// The swept fields and this run's values.
    pub swept: BTreeMap<String, Value>,
    /// FNV-1a of the dataset file's bytes, when the run trains on one.
    pub dataset_digest: Option<String>,
}

/// Writes `value` at the dotted `path` of a mapping, creating mappings on the way.
pub(crate) fn set_path(root: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut node = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let Value::Mapping(map) = node else {
            return Err(format!("`{}` is not a section", parts[..i].join(".")));
        };
        let key = Value::String(part.to_string());
        if i + 1 == parts.len() {
            map.insert(key, value);
            return Ok(());
        }
        node = map.entry(key).or_insert_with(|| Value::Mapping(Mapping::new()));
    }
    Ok(())
}

/// A swept value as YAML writes it, for tables, labels and sort keys.
pub(crate) fn value_text(value: &Value) -> String {
    serde_yaml::to_string(value).unwrap_or_default().trim().to_string()
}

/// A swept value in a run name: strings bare, anything else as [`value_text`].
fn short(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => value_text(other),
    }
}

/// The Cartesian product of the sweep lists, one map of field -> value per combination.
pub(crate) fn combinations(sweep: &BTreeMap<String, Vec<Value>>) -> Vec<BTreeMap<String, Value>> {
    let mut combinations: Vec<BTreeMap<String, Value>> = vec![BTreeMap::new()];
    for (key, values) in sweep {
        combinations = combinations
            .into_iter()
            .flat_map(|combo| {
                values.iter().map(move |v| {
                    let mut next = combo.clone();
                    next.insert(key.clone(), v.clone());
                    next
                })
            })
            .collect();
    }
    combinations
}

fn last_part(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// The name of the swept `key` in run names and labels: its last dotted part, or the whole key
/// where another swept key ends the same way (`critic.steps` beside `pretrain.steps`).
fn short_key<'a>(key: &'a str, swept: &BTreeMap<String, Value>) -> &'a str {
    let shared = swept.keys().filter(|k| last_part(k) == last_part(key)).count() > 1;
    if shared {
        key
    } else {
        last_part(key)
    }
}

/// `<field>=<value>` for one swept value in table rows and figure labels ([`short_key`] names
/// the field among the run's `swept` ones).
pub(crate) fn swept_label(key: &str, value: &Value, swept: &BTreeMap<String, Value>) -> String {
    format!("{}={}", short_key(key, swept), value_text(value))
}

/// `-<field>=<value>` for each swept value ([`short_key`] names the field), for run names.
pub(crate) fn run_suffix(combo: &BTreeMap<String, Value>) -> String {
    combo.iter().map(|(key, value)| format!("-{}={}", short_key(key, combo), short(value))).collect()
}

/// Expands the experiment into its runs; `seeds` replaces the file's seed list when given.
pub fn expand(experiment: &LoadedExperiment, seeds: Option<&[u64]>) -> Result<Vec<RunSpec>, ExperimentError> {
    let file = &experiment.path;
    let config = &experiment.config;
    let seeds = seeds.unwrap_or(&config.seeds);
    let combinations = combinations(&config.sweep);
    let mut runs = Vec::new();
    let mut digests: std::collections::HashMap<std::path::PathBuf, String> = std::collections::HashMap::new();
    for &task in &config.tasks {
        for &seed in seeds {
            for combo in &combinations {
                let mut toy = config.toy.clone();
                for (key, value) in combo {
                    set_path(&mut toy, key, value.clone()).map_err(|why| config_error(file, format!("sweep.{key}"), why))?;
                }
                set_path(&mut toy, "task", Value::String(task.name().into())).expect("toy is a mapping");
                set_path(&mut toy, "seed", Value::Number(seed.into())).expect("toy is a mapping");
                let mut toy: ToyConfig = typed_over_defaults(file, "toy", toy).map_err(|e| mention_sweep(e, combo))?;
                let dataset_digest = match &toy.dataset {
                    Some(path) => {
                        // Relative to the experiment file, like includes.
                        let resolved = file.parent().unwrap_or(std::path::Path::new(".")).join(path);
                        // Hash each file once, however many runs share it.
                        let digest = match digests.get(&resolved) {
                            Some(digest) => digest.clone(),
                            None => {
                                let bytes = std::fs::read(&resolved).map_err(|e| {
                                    mention_sweep(config_error(file, "toy.dataset", format!("cannot read {}: {e}", resolved.display())), combo)
                                })?;
                                let digest = format!("{:016x}", eda_models::checkpoint::fnv1a64(&bytes));
                                digests.insert(resolved.clone(), digest.clone());
                                digest
                            }
                        };
                        toy.dataset = Some(resolved);
                        Some(digest)
                    }
                    None => None,
                };
                toy.validate().map_err(|e| match e {
                    AlignError::Config { field, why } => mention_sweep(config_error(file, format!("toy.{field}"), why), combo),
                    other => config_error(file, "toy", other.to_string()),
                })?;
                let id = format!("{}-seed{seed}{}", task.name(), run_suffix(combo));
                runs.push(RunSpec { id, toy, swept: combo.clone(), dataset_digest });
            }
        }
    }
    Ok(runs)
}

/// Says when a bad value came from a sweep list rather than the `toy` section.
fn mention_sweep(error: ExperimentError, combo: &BTreeMap<String, Value>) -> ExperimentError {
    match error {
        ExperimentError::Config { file, key, why } => {
            let from_sweep = combo.keys().find(|k| key == format!("toy.{k}") || key.starts_with(&format!("toy.{k}.")));
            match from_sweep {
                Some(k) => ExperimentError::Config { file, key: format!("sweep.{k}"), why },
                None => ExperimentError::Config { file, key, why },
            }
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A partial nested section keeps the run's defaults for the fields it leaves out, not the
    /// nested type's own (AlignConfig's 20k steps at batch 256 are the paper's, not the toy's).
    #[test]
    fn partial_sections_keep_the_run_defaults() {
        let dir = std::env::temp_dir().join(format!("eda-sweep-defaults-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("partial.yaml");
        std::fs::write(&path, "name: partial\ntasks: [moons]\ntoy:\n  align: {beta: 0.5}\n  pretrain: {steps: 10}\n").unwrap();
        let runs = expand(&LoadedExperiment::load(&path).unwrap(), None).unwrap();
        let (run, defaults) = (&runs[0].toy, ToyConfig::default());
        assert_eq!(run.align.beta, 0.5);
        assert_eq!(run.align, eda_align::AlignConfig { beta: 0.5, ..defaults.align.clone() }, "the toy's alignment defaults");
        assert_eq!(run.pretrain, eda_models::PretrainConfig { steps: 10, ..defaults.pretrain.clone() });
        assert_eq!(run.net, defaults.net);
        assert_ne!(run.align.steps, eda_align::AlignConfig::default().steps, "not AlignConfig's own default");
    }

    #[test]
    fn run_names_spell_out_swept_fields_that_end_alike() {
        let combo = |keys: &[&str]| keys.iter().map(|k| (k.to_string(), Value::from(1))).collect::<BTreeMap<_, _>>();
        assert_eq!(run_suffix(&combo(&["align.beta", "k"])), "-beta=1-k=1");
        assert_eq!(run_suffix(&combo(&["critic.steps", "pretrain.steps", "best_of"])), "-best_of=1-critic.steps=1-pretrain.steps=1");
    }
}
