//! `eda sac`: online SAC in a native MuJoCo environment, the data collector of the D4RL
//! recipes. Resumes from the run folder's saved state; prints each evaluated snapshot.

use std::path::Path;

use burn::tensor::Device;
use eda_envs::{train_sac, LocomotionTask, SacConfig};
use indicatif::{ProgressBar, ProgressStyle};

use crate::config::{config_error, load_typed};
use crate::ExperimentError;

/// Reads a SAC config file (a missing `--config` means the reference defaults).
pub fn load_sac_config(path: Option<&Path>) -> Result<SacConfig, ExperimentError> {
    let Some(path) = path else { return Ok(SacConfig::default()) };
    let config: SacConfig = load_typed(path)?;
    config.validate().map_err(|e| match e {
        eda_envs::EnvError::Config { field, why } => config_error(path, field, why),
        other => config_error(path, "-", other.to_string()),
    })?;
    Ok(config)
}

/// Trains (or continues) SAC on `env` into `out`.
pub fn run_sac_job(env: &str, config: &SacConfig, seed: u64, out: &Path, device: &Device) -> Result<(), ExperimentError> {
    let task: LocomotionTask = env.parse().map_err(|e: eda_envs::EnvError| config_error(Path::new("--env"), "env", e.to_string()))?;
    eprintln!(
        "sac: {} for {} steps (warm-up {}, batch {}), seed {seed}, into {} (resumes from its saved state)",
        task.gymnasium_id(),
        config.total_steps,
        config.warmup_steps,
        config.batch_size,
        out.display()
    );
    let bar = ProgressBar::new(config.total_steps as u64);
    bar.set_style(ProgressStyle::with_template("{prefix:>6} [{bar:30}] {pos}/{len} {per_sec} ETA {eta} {msg}").expect("a valid template").progress_chars("=> "));
    bar.set_prefix("sac");
    let mut first = true;
    let started = std::time::Instant::now();
    let mut start_step = 0;
    let train_device = device.clone().autodiff();
    let result = train_sac(
        task,
        config,
        seed,
        out,
        &train_device,
        |step, losses| {
            if first {
                bar.set_position(step as u64 - 1);
                bar.reset_eta();
                start_step = step - 1;
                first = false;
            }
            bar.inc(1);
            if let Some(l) = losses.filter(|_| step % 1000 == 0) {
                bar.set_message(format!("Q {:.3} pi {:.3} alpha {:.4}", l.q, l.policy, l.alpha));
                if bar.is_hidden() && step % 10_000 == 0 {
                    let rate = (step - start_step) as f64 / started.elapsed().as_secs_f64();
                    eprintln!("sac: step {step}, {rate:.0} steps/s, Q loss {:.3}, policy loss {:.3}, alpha {:.4}", l.q, l.policy, l.alpha);
                }
            }
        },
        |s| {
            let line = format!("sac: step {}: return {:.1} +- {:.1}, normalised score {:.1} -> {}", s.step, s.return_mean, s.return_std, s.score, s.file);
            // A hidden bar (no terminal) drops println; the log must still show the snapshots.
            if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
        },
    );
    bar.finish();
    let snapshots = result.map_err(|e| ExperimentError::Stage { stage: "sac".into(), why: e.to_string() })?;
    eprintln!("sac: done; {} snapshots, final agent {}", snapshots.len(), out.join("agent.ckpt").display());
    Ok(())
}
