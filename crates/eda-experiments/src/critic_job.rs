//! `eda critic`: IQL on a transitions file, with a progress bar, a loss log, in-stage
//! checkpoints and resume. The locomotion pipeline will run the same stage from its YAML.
//!
//! Writes into the output folder: `critic.ckpt` (the trained [`Iql`], written last and
//! atomically), `losses.csv` (mean losses per logging interval) and, while running,
//! `critic.partial` (the resumable state). A folder that already holds `critic.ckpt` is done.

use std::path::{Path, PathBuf};

use burn::tensor::Device;
use eda_critic::{train_iql, Iql, IqlConfig, IqlNetConfig};
use eda_data::Transitions;
use eda_models::TrainingCheckpoint;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::config::{config_error, load_typed};
use crate::termination;
use crate::ExperimentError;

/// The YAML of a critic job; every field has the reference default.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CriticJob {
    /// Hidden widths of Q1, Q2 and V.
    pub hidden: Vec<usize>,
    /// IQL's hyperparameters and budget.
    pub iql: IqlConfig,
    /// Save the resumable state every this many steps.
    pub checkpoint_every: usize,
    /// Average the losses over this many steps per line of `losses.csv`.
    pub log_every: usize,
}

impl Default for CriticJob {
    fn default() -> Self {
        Self { hidden: IqlNetConfig::default().hidden, iql: IqlConfig::default(), checkpoint_every: 10_000, log_every: 1000 }
    }
}

impl CriticJob {
    /// Reads and checks `path` (a missing file is an error; no file at all means defaults).
    pub fn load(path: Option<&Path>) -> Result<Self, ExperimentError> {
        let Some(path) = path else { return Ok(Self::default()) };
        let job: Self = load_typed(path)?;
        job.iql.validate().map_err(|e| match e {
            eda_critic::CriticError::Config { field, why } => config_error(path, format!("iql.{field}"), why),
            other => config_error(path, "iql", other.to_string()),
        })?;
        if job.hidden.is_empty() || job.hidden.contains(&0) {
            return Err(config_error(path, "hidden", "needs at least one layer, each at least 1 wide"));
        }
        if job.log_every == 0 {
            return Err(config_error(path, "log_every", "must be at least 1"));
        }
        Ok(job)
    }
}

/// Trains (or resumes) the critic of `data` into `out`; returns the checkpoint path.
pub fn run_critic_job(data: &Path, job: &CriticJob, seed: u64, out: &Path, device: &Device) -> Result<PathBuf, ExperimentError> {
    let final_path = out.join("critic.ckpt");
    if final_path.exists() {
        eprintln!("critic: {} exists; nothing to do (remove it to retrain)", final_path.display());
        return Ok(final_path);
    }
    let set = Transitions::read_parquet(data).map_err(|e| ExperimentError::Stage { stage: "critic".into(), why: e.to_string() })?;
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
    let meta = set.meta().clone();
    eprintln!(
        "critic: IQL on {} ({} transitions, |S| = {}, |A| = {}), {} steps x {}, expectile {}, into {}",
        data.display(),
        set.len(),
        meta.observation_dim,
        meta.action_dim,
        job.iql.steps,
        job.iql.batch_size,
        job.iql.expectile,
        out.display()
    );
    let train_device = device.clone().autodiff();
    let net = IqlNetConfig { state_dim: meta.observation_dim, action_dim: meta.action_dim, hidden: job.hidden.clone(), layer_norm: false };
    let iql = Iql::new(net, seed, &train_device).map_err(|e| ExperimentError::Stage { stage: "critic".into(), why: e.to_string() })?;
    let checkpoint = TrainingCheckpoint { path: out.join("critic.partial"), every: job.checkpoint_every, stop: Some(termination::stop_request(1)) };

    let bar = ProgressBar::new(job.iql.steps as u64);
    bar.set_style(ProgressStyle::with_template("{prefix:>8} [{bar:30}] {pos}/{len} {per_sec} ETA {eta} {msg}").expect("a valid template").progress_chars("=> "));
    bar.set_prefix("critic");
    let log_path = out.join("losses.csv");
    // Lines of an interrupted run past its last saved step are dropped on resume.
    let mut lines = read_loss_log(&log_path);
    let (mut sum_v, mut sum_q, mut n) = (0.0, 0.0, 0usize);
    let mut first_step = None;
    let mut log_error = None;
    let trained = train_iql(iql, &set, &job.iql, seed, &train_device, Some(&checkpoint), |step, losses| {
        if first_step.is_none() {
            first_step = Some(step);
            lines.retain(|(s, _)| *s <= step);
            bar.set_position(step as u64);
        }
        sum_v += losses.value;
        sum_q += losses.q;
        n += 1;
        if (step + 1) % job.log_every == 0 || step + 1 == job.iql.steps {
            let (v, q) = (sum_v / n as f64, sum_q / n as f64);
            lines.push((step + 1, format!("{},{v:e},{q:e}", step + 1)));
            bar.set_message(format!("V loss {v:.3e} Q loss {q:.3e}"));
            (sum_v, sum_q, n) = (0.0, 0.0, 0);
        }
        if (step + 1) % job.checkpoint_every.max(1) == 0 {
            if let Err(e) = write_loss_log(&log_path, &lines) {
                log_error.get_or_insert(e);
            }
        }
        bar.inc(1);
    })
    .map_err(|e| ExperimentError::Stage { stage: "critic".into(), why: e.to_string() })?;
    bar.finish();
    if let Some(e) = log_error {
        return Err(e);
    }
    write_loss_log(&log_path, &lines)?;
    eda_models::checkpoint::save(&trained, &final_path).map_err(|e| ExperimentError::io(&final_path, e))?;
    eprintln!("critic: wrote {} and {}", final_path.display(), log_path.display());
    Ok(final_path)
}

fn read_loss_log(path: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines().skip(1).filter_map(|line| Some((line.split(',').next()?.parse().ok()?, line.to_string()))).collect()
}

fn write_loss_log(path: &Path, lines: &[(usize, String)]) -> Result<(), ExperimentError> {
    let mut text = String::from("step,value_loss,q_loss\n");
    for (_, line) in lines {
        text += line;
        text.push('\n');
    }
    crate::artifact_cache::write_atomic(path, text.as_bytes())
}
