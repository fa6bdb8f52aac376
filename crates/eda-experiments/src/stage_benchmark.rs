//! `eda bench --stages CONFIG`: the training stages of a locomotion run timed as the run times
//! them (issue 26). The behavior BDM and the IQL critic of the experiment's first run are trained
//! by the runner's own stage code (`LocomotionStages::compute`, with its curve, progress log and
//! in-stage checkpoints), on a synthetic dataset of the run's size and dimensions: each alone on
//! one worker, then two of a kind at once (seeds s and s + 1) on two workers, as a run's second
//! level trains its models. Beside each, the `eda bench` row of the same update at the same
//! sizes, so the table shows what a run loses to the benchmark, and whether to concurrency.

use std::time::Instant;

use burn::tensor::Device;
use eda_critic::IqlNetConfig;
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::artifact_cache::{read_seconds, ArtifactCache};
use crate::locomotion_config::{LocomotionConfig, LocomotionRun};
use crate::locomotion_keys::Keys;
use crate::locomotion_plan::{levels, Job, Stage};
use crate::locomotion_runner::{LocomotionOptions, LocomotionStages};
use crate::progress_log::Log;
use crate::run_scope::RunScope;
use crate::worker_pool::parallel;
use crate::ExperimentError;

/// Uniform random transitions of the run's size and dimensions, in episodes of 1000 steps (training
/// speed does not depend on the values; the critic's reward scale needs unequal returns).
fn synthetic_dataset(c: &LocomotionConfig) -> Result<Transitions, ExperimentError> {
    let (n, s, a) = (c.dataset_size, c.dataset.task.observation_dim(), c.dataset.task.action_dim());
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut uniform = |len: usize| (0..len).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
    let (observations, next_observations, rewards, actions) = (uniform(n * s), uniform(n * s), uniform(n), uniform(n * a));
    let columns = TransitionColumns {
        observations,
        actions,
        next_observations,
        rewards,
        terminals: vec![false; n],
        timeouts: (0..n).map(|i| i % 1000 == 999 || i + 1 == n).collect(),
        episode_ids: (0..n).map(|i| (i / 1000) as u64).collect(),
    };
    let meta = TransitionsMeta { environment: c.dataset.task.name().into(), source: "benchmark".into(), seed: 0, observation_dim: s, action_dim: a };
    Transitions::new(meta, columns, "synthetic benchmark data").map_err(|e| ExperimentError::Stage { stage: "bench".into(), why: e.to_string() })
}

/// Trains `jobs` on `workers` in a fresh cache holding the synthetic dataset; the ms per step
/// of each, from the wall time its stage records.
fn time_stages(runs: &[(LocomotionRun, Keys)], jobs: &[Job<'_>], workers: usize, set: &Transitions, device: &Device, log: &Log) -> Result<Vec<f64>, ExperimentError> {
    let dir = std::env::temp_dir().join(format!("eda-stage-bench-{}-{workers}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = ArtifactCache::at(dir.join("cache"));
    cache.create()?;
    for (_, keys) in runs {
        set.write_parquet(&cache.path("dataset", &keys.dataset, "parquet")).map_err(|e| ExperimentError::io(&dir, e))?;
    }
    let options = LocomotionOptions { out: dir.clone(), cache: cache.root().to_path_buf(), workers, device: device.clone(), scope: RunScope::All };
    let stages = LocomotionStages::new(runs, &options, log)?;
    parallel(jobs, workers, |job| stages.compute(job))?;
    let c = &runs[0].0.config;
    let millis = jobs
        .iter()
        .map(|job| {
            let steps = if job.stage == Stage::Critic { c.critic.steps } else { c.pretrain.steps };
            read_seconds(&cache.path(job.stage.name(), job.key, "seconds")).unwrap_or(f64::NAN) * 1e3 / steps as f64
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    Ok(millis)
}

/// The table of `eda bench --stages`: the first run of `runs` with `steps` steps per stage.
pub fn stage_table(runs: &[LocomotionRun], steps: usize, device: &Device, log: &Log) -> Result<String, ExperimentError> {
    let mut run = runs.first().cloned().ok_or_else(|| ExperimentError::Stage { stage: "bench".into(), why: "the experiment has no runs".into() })?;
    run.config.pretrain.steps = steps;
    run.config.critic.steps = steps;
    let c = run.config.clone();
    let mut twin = run.clone();
    twin.config.seed += 1;
    let runs = vec![(run.clone(), Keys::of(&run.config)?), (twin.clone(), Keys::of(&twin.config)?)];
    let models = &levels(&runs)[1];
    let of = |stage: Stage| models.iter().filter(|j| j.stage == stage).copied().collect::<Vec<Job<'_>>>();
    let set = synthetic_dataset(&c)?;
    let start = Instant::now();
    let mut alone = Vec::new();
    let mut together = Vec::new();
    for stage in [Stage::Behavior, Stage::Critic] {
        let jobs = of(stage);
        alone.push(time_stages(&runs, &jobs[..1], 1, &set, device, log)?[0]);
        let both = time_stages(&runs, &jobs, 2, &set, device, log)?;
        together.push(both.iter().sum::<f64>() / both.len() as f64);
    }
    let net = c.task_net();
    let iql_net = IqlNetConfig { state_dim: net.state_dim, action_dim: net.action_dim, hidden: c.hidden.clone(), layer_norm: c.critic_layer_norm };
    let bench = [eda_models::benchmark::bdm_train_step(&net, c.pretrain.batch_size, device).millis, eda_critic::benchmark::iql_update(&iql_net, c.critic.batch_size, device).millis];
    let rayon = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "unset (one per core)".into());
    let mut table = format!(
        "training stages of {} ({} transitions, synthetic), {steps} steps each; RAYON_NUM_THREADS {rayon}; {:.0} s\n\n| stage | eda bench, ms | alone, ms/step | alone / bench | two at once, ms/step | two at once / bench |\n|---|---:|---:|---:|---:|---:|\n",
        run.config.dataset,
        c.dataset_size,
        start.elapsed().as_secs_f64()
    );
    let names = [format!("behavior BDM, batch {}", c.pretrain.batch_size), format!("IQL critic, batch {}", c.critic.batch_size)];
    for (i, name) in names.iter().enumerate() {
        table += &format!("| {name} | {:.2} | {:.2} | {:.2}x | {:.2} | {:.2}x |\n", bench[i], alone[i], alone[i] / bench[i], together[i], together[i] / bench[i]);
    }
    Ok(table)
}
