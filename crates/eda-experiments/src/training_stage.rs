//! A cached training stage, shared by the toy and the locomotion runner: the model's
//! checkpoint and loss curve under the stage's key, the in-stage state saved every tenth of the
//! steps (a killed run continues from it), the curve and the wall time so far kept across a
//! resume, a progress bar, and the wall time beside the artifact.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use eda_models::checkpoint::{self, Checkpointable};
use eda_models::TrainingCheckpoint;
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_seconds, write_json, write_seconds, ArtifactCache};
use crate::progress_log::Log;
use crate::termination;
use crate::ExperimentError;

/// A training curve: the mean loss over each window of `every` steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Window length in steps.
    pub every: usize,
    /// The last step of each window.
    pub steps: Vec<usize>,
    /// The mean loss of each window.
    pub values: Vec<f64>,
}

impl Curve {
    /// Adds one step's loss; true when it completed a window. Windows end at multiples of
    /// `every`; a resumed stage first drops the windows past its saved step (they are replayed).
    pub(crate) fn record(&mut self, window: &mut Vec<f64>, step: usize, loss: f64) -> bool {
        if window.is_empty() {
            let replayed = self.steps.iter().position(|&end| end > step).unwrap_or(self.steps.len());
            self.steps.truncate(replayed);
            self.values.truncate(replayed);
        }
        window.push(loss);
        if (step + 1) % self.every != 0 {
            return false;
        }
        self.steps.push(step + 1);
        self.values.push(window.iter().sum::<f64>() / window.len() as f64);
        window.clear();
        true
    }
}

pub(crate) fn stage_failed(stage: &str, id: &str, error: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Stage { stage: format!("{stage} [{id}]"), why: error.to_string() }
}


/// A stage that trains one model: cached as `<name>-<key>.ckpt` plus its loss curve in
/// `<name>-<key>.json`, written after the checkpoint (the JSON marks the stage as done).
pub(crate) struct TrainingStage<'a> {
    pub(crate) cache: &'a ArtifactCache,
    pub(crate) log: &'a Log,
    pub(crate) name: &'static str,
    pub(crate) key: &'a str,
    pub(crate) run: &'a str,
}

impl TrainingStage<'_> {
    /// Trains with `train` (which reports each step's loss) unless cached; true if it trained.
    pub(crate) fn run<M: Module + Checkpointable>(
        &self,
        label: String,
        steps: usize,
        curve_every: usize,
        train: impl FnOnce(&TrainingCheckpoint, &mut dyn FnMut(usize, f64)) -> Result<M, String>,
    ) -> Result<bool, ExperimentError> {
        self.run_saving(label, steps, curve_every, |checkpoint, on_step, model_path| {
            let model = train(checkpoint, on_step)?;
            checkpoint::save(&model.valid(), model_path).map_err(|e| e.to_string())
        })
    }

    /// [`TrainingStage::run`] where `train` saves the model to the path it is given itself.
    pub(crate) fn run_saving(
        &self,
        label: String,
        steps: usize,
        curve_every: usize,
        train: impl FnOnce(&TrainingCheckpoint, &mut dyn FnMut(usize, f64), &Path) -> Result<(), String>,
    ) -> Result<bool, ExperimentError> {
        let done = self.cache.path(self.name, self.key, "json");
        let model_path = self.cache.path(self.name, self.key, "ckpt");
        // The curve (`done`) is published after the checkpoint: it marks the stage as done.
        let Some(_lock) = self.cache.claim(self.name, self.key, &done, self.run, self.log)? else {
            self.log.line(format!("[{}] {}: cached {}", self.run, self.name, model_path.display()));
            return Ok(false);
        };
        let bar = self.log.bar(label, steps);
        // The curve so far travels with the in-stage state, so that a resumed stage's curve
        // is the uninterrupted one: states are saved on window boundaries, the curve at every
        // window's end.
        let curve_path = self.cache.path(self.name, self.key, "curve.partial");
        let mut curve = match curve_path.exists() {
            true => read_json::<Curve>(&curve_path)?,
            false => Curve { every: curve_every, ..Curve::default() },
        };
        // The wall time of earlier attempts travels the same way, so that a resumed stage's
        // `.seconds` is the time spent on it in all, replayed steps included.
        let seconds_path = self.cache.path(self.name, self.key, "seconds.partial");
        let earlier_seconds = read_seconds(&seconds_path).unwrap_or(0.0);
        let mut window = Vec::with_capacity(curve_every);
        let mut curve_error = None;
        let start = Instant::now();
        let tenth = (steps / 10).max(1);
        // The first step this process takes: a resumed stage's rate counts only its own steps.
        let mut first_step = None;
        let mut on_step = |step: usize, loss: f64| {
            let first = *first_step.get_or_insert_with(|| {
                bar.set_position(step as u64);
                bar.reset_eta();
                step
            });
            if curve.record(&mut window, step, loss) && curve_error.is_none() {
                curve_error = write_json(&curve_path, &curve).err().or_else(|| write_seconds(&seconds_path, earlier_seconds + start.elapsed().as_secs_f64()).err());
            }
            if step % 10 == 0 {
                bar.set_position(step as u64);
                bar.set_message(format!("{loss:.4}"));
            }
            // Without a terminal the bar is hidden; a log needs a sign of life.
            if bar.is_hidden() && (step + 1) % tenth == 0 {
                let rate = (step + 1 - first) as f64 / start.elapsed().as_secs_f64();
                self.log.line(format!("[{}] {}: step {}/{steps}, loss {loss:.4}, {rate:.0} steps/s", self.run, self.name, step + 1));
            }
        };
        // In-stage state every ~10 % of the steps (a whole number of curve windows): a kill
        // loses at most that much work.
        let every = ((steps / 10) / curve_every * curve_every).max(curve_every);
        // A SIGTERM (a Slurm time limit or preemption) stops at a window boundary, state saved.
        let checkpoint = TrainingCheckpoint { path: self.cache.path(self.name, self.key, "partial"), every, stop: Some(termination::stop_request(curve_every)) };
        if checkpoint.path.exists() {
            self.log.line(format!("[{}] {}: continuing from the saved state {}", self.run, self.name, checkpoint.path.display()));
        }
        train(&checkpoint, &mut on_step, &model_path).map_err(|e| stage_failed(self.name, self.run, e))?;
        bar.finish_and_clear();
        if let Some(e) = curve_error {
            return Err(e);
        }
        // Wall time beside the artifact, not in it: the artifacts stay bit-identical across runs.
        let seconds = earlier_seconds + start.elapsed().as_secs_f64();
        write_seconds(&self.cache.path(self.name, self.key, "seconds"), seconds)?;
        write_json(&done, &curve)?;
        let _ = std::fs::remove_file(&curve_path);
        let _ = std::fs::remove_file(&seconds_path);
        self.log.line(format!("[{}] {}: trained in {seconds:.1}s -> {}", self.run, self.name, model_path.display()));
        Ok(true)
    }
}

