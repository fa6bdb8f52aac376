//! `eda report`: regenerates the table, summary, metrics and figures of an experiment from its
//! stored run records, without training anything.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, write_atomic, write_json};
use crate::config::ReportConfig;
use crate::figures::{write_ablation, write_toy_grid, write_training_curves};
use crate::results_store::{toy_table, write_metrics_parquet, write_score_move_csv, write_summary_csv};
use crate::toy_runner::RunRecord;
use crate::ExperimentError;

/// What `eda run` leaves in `out/experiment.json` for `eda report`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExperimentIndex {
    /// The experiment's name.
    pub name: String,
    /// The config file it came from.
    pub config_file: PathBuf,
    /// Where the report goes.
    pub results: PathBuf,
    /// The runs of the last `eda run`, in order.
    pub runs: Vec<String>,
    /// Which figures to draw.
    pub report: ReportConfig,
}

impl ExperimentIndex {
    /// Stores the index in `out`.
    pub fn save(&self, out: &Path) -> Result<(), ExperimentError> {
        write_json(&out.join("experiment.json"), self)
    }

    /// Reads the index of `out`.
    pub fn load(out: &Path) -> Result<Self, ExperimentError> {
        let path = out.join("experiment.json");
        if !path.exists() {
            return Err(ExperimentError::io(&path, "no experiment here (run `eda run <config>` first)"));
        }
        read_json(&path)
    }

    /// The records of the indexed runs.
    pub fn records(&self, out: &Path) -> Result<Vec<RunRecord>, ExperimentError> {
        self.runs.iter().map(|id| read_json(&out.join("runs").join(id).join("result.json"))).collect()
    }
}

/// Writes every report file for `records` into `index.results`; returns the written paths.
pub fn write_report(index: &ExperimentIndex, records: &[RunRecord]) -> Result<Vec<PathBuf>, ExperimentError> {
    let folder = &index.results;
    std::fs::create_dir_all(folder).map_err(|e| ExperimentError::io(folder, e))?;
    let mut written = Vec::new();
    let table = folder.join("table.md");
    let title = format!("{} (from {})", index.name, index.config_file.display());
    write_atomic(&table, toy_table(&title, records).as_bytes())?;
    written.push(table);
    let summary = folder.join("summary.csv");
    write_summary_csv(records, &summary)?;
    written.push(summary);
    if records.iter().any(|r| !r.result.score_move.is_empty()) {
        let score_moves = folder.join("score_move.csv");
        write_score_move_csv(records, &score_moves)?;
        written.push(score_moves);
    }
    let metrics = folder.join("metrics.parquet");
    write_metrics_parquet(records, &metrics)?;
    written.push(metrics);
    if index.report.toy_grid {
        write_toy_grid(records, &index.name, folder)?;
        written.push(folder.join("toy_grid.png"));
        written.push(folder.join("toy_grid.svg"));
    }
    if let Some(axis) = &index.report.ablation {
        write_ablation(records, axis, folder)?;
        written.push(folder.join(format!("ablation_{}.png", axis.replace('.', "_"))));
    }
    write_training_curves(records, folder)?;
    written.push(folder.join("training_curves.png"));
    Ok(written)
}

/// Stores how many artifacts each stage computed and reused in the last run
/// (`out/stage_counts.json`), which the cache tests read.
pub fn write_counts(out: &Path, counts: &crate::toy_runner::StageCounts) -> Result<(), ExperimentError> {
    write_json(&out.join("stage_counts.json"), counts)
}
