//! The results of an experiment: every metric and training-curve point in one long Parquet
//! table, a summary CSV with one row per run, and the Markdown toy table (mean ± std over
//! seeds for each task and swept setting).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

use crate::artifact_cache::write_atomic;
use crate::sweep::value_text;
use crate::toy_runner::RunRecord;
use crate::ExperimentError;

/// The summary columns of a run, in table order.
pub fn summary_values(record: &RunRecord) -> Vec<(&'static str, f64)> {
    let r = &record.result;
    vec![
        ("behavior_tv_data", r.behavior_vs_data.tv),
        ("behavior_floor", r.behavior_vs_data.noise_floor),
        ("behavior_tv_target", r.behavior_vs_target.tv),
        ("aligned_tv_target", r.aligned_vs_target.tv),
        ("target_floor", r.aligned_vs_target.noise_floor),
        ("data_energy", r.behavior_vs_data.target_mean_energy),
        ("behavior_energy", r.behavior_vs_target.mean_energy),
        ("aligned_energy", r.aligned_vs_target.mean_energy),
        ("target_energy", r.aligned_vs_target.target_mean_energy),
        ("gap_closed", r.gap_closed()),
    ]
}

/// The toy table's setting column: every swept field by its full name (`align.beta=0.1`).
fn setting_text(record: &RunRecord) -> String {
    record.swept.iter().map(|(k, v)| format!("{k}={}", value_text(v))).collect::<Vec<_>>().join(", ")
}

/// Writes `summary.csv`: one row per run.
pub fn write_summary_csv(records: &[RunRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut text = String::from("run,task,seed,alpha,beta,k,data_fraction,loss");
    if let Some(first) = records.first() {
        for (name, _) in summary_values(first) {
            text.push(',');
            text.push_str(name);
        }
    }
    text.push('\n');
    for record in records {
        let c = &record.config;
        text.push_str(&format!("{},{},{},{},{},{},{},{:?}", record.id, c.task, c.seed, c.align.alpha, c.align.beta, c.k, c.data_fraction, c.align.loss));
        for (_, value) in summary_values(record) {
            text.push_str(&format!(",{value:.6}"));
        }
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// Writes `score_move.csv`: per run and diffusion-time bin, the aligned model's score-field move
/// from the behavior model, the tilt's own move and what is left (`eda_align::ScoreMoveBin`).
/// The setting is quoted: it lists the swept fields with commas.
pub fn write_score_move_csv(records: &[RunRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut text = String::from("run,task,seed,setting,t_low,t_high,moved,target,error,cosine\n");
    for record in records {
        for b in &record.result.score_move {
            let c = &record.config;
            text.push_str(&format!("{},{},{},\"{}\",{:.3},{:.3},{:.4e},{:.4e},{:.4e},{:.3}\n", record.id, c.task, c.seed, setting_text(record), b.t_low, b.t_high, b.moved, b.target, b.error, b.cosine));
        }
    }
    write_atomic(path, text.as_bytes())
}

/// Writes `metrics.parquet`: columns run, task, seed, config_hash, stage, step, metric, value.
/// Final metrics carry the last step of alignment; curves carry every window's step.
pub fn write_metrics_parquet(records: &[RunRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut rows: Vec<(String, String, u64, String, &'static str, u64, String, f64)> = Vec::new();
    for record in records {
        let base = (record.id.clone(), record.config.task.to_string(), record.config.seed, record.keys.metrics.clone());
        let row = |stage: &'static str, step: usize, metric: &str, value: f64| {
            (base.0.clone(), base.1.clone(), base.2, base.3.clone(), stage, step as u64, metric.to_string(), value)
        };
        for (name, value) in summary_values(record) {
            rows.push(row("evaluation", record.config.align.steps, name, value));
        }
        for (step, value) in record.pretrain_curve.steps.iter().zip(&record.pretrain_curve.values) {
            rows.push(row("behavior", *step, "denoising_loss", *value));
        }
        for (step, value) in record.align_curve.steps.iter().zip(&record.align_curve.values) {
            rows.push(row("align", *step, "alignment_loss", *value));
        }
    }
    let schema = Arc::new(Schema::new(vec![
        Field::new("run", DataType::Utf8, false),
        Field::new("task", DataType::Utf8, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("config_hash", DataType::Utf8, false),
        Field::new("stage", DataType::Utf8, false),
        Field::new("step", DataType::UInt64, false),
        Field::new("metric", DataType::Utf8, false),
        Field::new("value", DataType::Float64, false),
    ]));
    let strings = |f: &dyn Fn(&(String, String, u64, String, &'static str, u64, String, f64)) -> String| -> ArrayRef {
        Arc::new(StringArray::from(rows.iter().map(f).collect::<Vec<_>>()))
    };
    let columns: Vec<ArrayRef> = vec![
        strings(&|r| r.0.clone()),
        strings(&|r| r.1.clone()),
        Arc::new(UInt64Array::from(rows.iter().map(|r| r.2).collect::<Vec<_>>())),
        strings(&|r| r.3.clone()),
        strings(&|r| r.4.to_string()),
        Arc::new(UInt64Array::from(rows.iter().map(|r| r.5).collect::<Vec<_>>())),
        strings(&|r| r.6.clone()),
        Arc::new(Float64Array::from(rows.iter().map(|r| r.7).collect::<Vec<_>>())),
    ];
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| ExperimentError::io(path, e))?;
    let mut bytes = Vec::new();
    let mut writer = ArrowWriter::try_new(&mut bytes, schema, None).map_err(|e| ExperimentError::io(path, e))?;
    writer.write(&batch).map_err(|e| ExperimentError::io(path, e))?;
    writer.close().map_err(|e| ExperimentError::io(path, e))?;
    write_atomic(path, &bytes)
}

/// Mean and sample standard deviation (0 for a single value).
pub(crate) fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

/// "mean ± std" with `decimals` places; one value has no spread to show, so it stands alone
/// ("± 0.0" would claim one).
pub(crate) fn mean_std_cell(values: &[f64], decimals: usize) -> String {
    let (mean, std) = mean_std(values);
    if values.len() > 1 { format!("{mean:.decimals$} ± {std:.decimals$}") } else { format!("{mean:.decimals$}") }
}

/// Groups runs that differ only in their seed: (task order, sort key of the swept values) ->
/// records, in task then value order.
pub fn group_by_setting(records: &[RunRecord]) -> BTreeMap<(usize, String), Vec<&RunRecord>> {
    let mut groups: BTreeMap<(usize, String), Vec<&RunRecord>> = BTreeMap::new();
    for record in records {
        let task_order = eda_data::ToyTask::ALL.iter().position(|t| *t == record.config.task).unwrap_or(usize::MAX);
        groups.entry((task_order, swept_sort_key(&record.swept))).or_default().push(record);
    }
    groups
}

/// A sort key for one swept value: numbers by value (k = 2 before k = 16), anything else by text.
pub(crate) fn value_sort_key(value: &serde_yaml::Value) -> String {
    match value.as_f64() {
        Some(x) => format!("{x:+030.12}"),
        None => value_text(value),
    }
}

/// A sort key for a run's swept values, field by field (see [`value_sort_key`]).
pub(crate) fn swept_sort_key(swept: &BTreeMap<String, serde_yaml::Value>) -> String {
    swept.iter().map(|(k, v)| format!("{k}={}", value_sort_key(v))).collect::<Vec<_>>().join(",")
}

/// The Markdown toy table.
pub fn toy_table(title: &str, records: &[RunRecord]) -> String {
    let mut out = format!("# {title}\n\n");
    if let Some(first) = records.first() {
        let c = &first.config;
        out.push_str(&format!(
            "Budget: behavior {} steps x {} (lr {}), alignment {} steps x {} states x K = {} (lr {}, loss {:?}, alpha {}); sampler order {} / {} NFE ({:?}); TV on {} model samples against a {}-sample reference; the floor is the TV between two target draws of that size.\n\n",
            c.pretrain.steps, c.pretrain.batch_size, c.pretrain.learning_rate, c.align.steps, c.align.batch_states, c.k, c.align.learning_rate, c.align.loss, c.align.alpha,
            c.sampler.order, c.sampler.steps, c.sampler.spacing, c.eval_samples, c.reference_size
        ));
    }
    out.push_str("| task | setting | seeds | behavior TV to data (floor) | behavior TV to target | aligned TV to target (floor) | energy: data / behavior / aligned / target | gap closed |\n");
    out.push_str("|---|---|---|---|---|---|---|---|\n");
    for group in group_by_setting(records).into_values() {
        let setting = setting_text(group[0]);
        let column = |name: &str| -> Vec<f64> {
            group.iter().map(|r| summary_values(r).into_iter().find(|(n, _)| *n == name).map(|(_, v)| v).unwrap()).collect()
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} ({}) | {} | {} ({}) | {} / {} / {} / {} | {} |\n",
            group[0].config.task,
            if setting.is_empty() { "-".to_string() } else { setting },
            group.len(),
            mean_std_cell(&column("behavior_tv_data"), 3),
            mean_std_cell(&column("behavior_floor"), 3),
            mean_std_cell(&column("behavior_tv_target"), 3),
            mean_std_cell(&column("aligned_tv_target"), 3),
            mean_std_cell(&column("target_floor"), 3),
            mean_std_cell(&column("data_energy"), 3),
            mean_std_cell(&column("behavior_energy"), 3),
            mean_std_cell(&column("aligned_energy"), 3),
            mean_std_cell(&column("target_energy"), 3),
            mean_std_cell(&column("gap_closed"), 3),
        ));
    }
    out
}
