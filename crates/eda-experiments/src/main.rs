//! `eda`: run YAML experiments and sweeps, regenerate their reports, print speed tables.
// The doc comments below are clap's help text, where `<name>` is meant literally.
#![allow(rustdoc::invalid_html_tags)]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use eda_experiments::committed_records::{commit_toy_records, merge_committed, split_committed};
use eda_experiments::config::LoadedExperiment;
use eda_experiments::report::{write_report, ExperimentIndex};
use eda_experiments::sweep::expand;
use eda_experiments::run_scope::{plan_digest, RunScope};
use eda_experiments::toy_runner::{run_toy_experiment, toy_plan, RunOptions};
use eda_experiments::Log;
use eda_experiments::ExperimentError;

/// Efficient Diffusion Alignment experiments.
#[derive(Parser)]
#[command(name = "eda", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment or sweep: every stage is cached, a rerun reuses what exists.
    Run(RunArgs),
    /// Check every cached artifact of an output folder against its checksum manifest.
    Verify {
        /// The cache folder (e.g. runs/toy-quickstart/cache or runs/locomotion-cache).
        cache: PathBuf,
    },
    /// Regenerate the table, summary, metrics and figures of a finished run folder.
    Report {
        /// The run folder (the `--out` of `eda run`), e.g. runs/toy-quickstart.
        out: PathBuf,
    },
    /// Make or look at datasets.
    Data {
        #[command(subcommand)]
        command: DataCommand,
    },
    /// Train an IQL critic on a transitions file (resumes an interrupted run in --out).
    Critic {
        /// A Parquet transitions file (`eda data ...`).
        data: PathBuf,
        /// A YAML file of `hidden`, `iql` (IqlConfig), `checkpoint_every`, `log_every`.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Seed of the initial weights and the minibatch order.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output folder: critic.ckpt, losses.csv.
        #[arg(long)]
        out: PathBuf,
        /// Compute device: flex (default) or ndarray (with that cargo feature).
        #[arg(long, default_value = "flex")]
        device: String,
    },
    /// Train SAC online in a MuJoCo environment (resumes an interrupted run in --out).
    #[cfg(feature = "mujoco")]
    Sac {
        /// hopper, halfcheetah or walker2d.
        #[arg(long)]
        env: String,
        /// A YAML file of SacConfig fields (configs/sac/*.yaml); defaults otherwise.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Seed of the networks, the exploration and the episode resets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Run folder: state, snapshots/, agent.ckpt, replay.parquet.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run an experiment as Slurm job arrays on a shared cache, one array per level of its
    /// stage graph (array task i computes the level's artifact i), then a report job; or show
    /// how far a submitted run is (`eda slurm status RUN`).
    Slurm(SlurmArgs),
    /// Print the speed table of models, critic and alignment (one run, this machine).
    Bench {
        /// Compute device: flex (default), or vulkan/ndarray where built with that feature; a
        /// non-Flex device also reports its numerical agreement with Flex.
        #[arg(long, default_value = "flex")]
        device: String,
        /// Instead: time a locomotion experiment's behavior and critic stages as its run does
        /// (the stage code on a synthetic dataset of its size; alone, and two at once), beside
        /// the benchmark rows of the same updates.
        #[arg(long, value_name = "CONFIG")]
        stages: Option<PathBuf>,
        /// With --stages: steps per stage.
        #[arg(long, default_value_t = 1000)]
        steps: usize,
        /// Instead: the same workloads in PyTorch (scripts/bench/torch_bench.py, installed into
        /// .deps/torch on first use) beside eda's, at 1 and 2 threads, with the ratios. Run
        /// from the repository root.
        #[arg(long, conflicts_with = "stages")]
        compare_torch: bool,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// The experiment file (YAML), e.g. configs/toy/quickstart.yaml.
    config: PathBuf,
    /// Cache and run records [default: runs/<name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Report folder [default: results/<name>].
    #[arg(long)]
    results: Option<PathBuf>,
    /// Replace the file's seeds (repeat for several).
    #[arg(long = "seed")]
    seeds: Vec<u64>,
    /// Compute device: flex (default) or ndarray (with that cargo feature).
    #[arg(long, default_value = "flex")]
    device: String,
    /// Worker threads [default: the number of cores].
    #[arg(long)]
    workers: Option<usize>,
    /// Print the expanded runs and which stages are cached; run nothing.
    #[arg(long)]
    dry_run: bool,
    /// Artifact cache [default: <out>/cache for a toy experiment; runs/locomotion-cache for a
    /// locomotion one, shared by all of them, so an ablation reuses the table's models]. Several
    /// processes, on one machine or many, may share one: each artifact is computed once.
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Compute only this level of the stage graph (`eda slurm --dry-run` lists them), or
    /// `report`: the records and the report from a complete cache.
    #[arg(long)]
    stage: Option<String>,
    /// With --stage: only the level's artifact at this index (a Slurm array task's).
    #[arg(long)]
    index: Option<usize>,
    /// Refuse to run unless the experiment's plan has this digest (what `eda slurm` submitted).
    #[arg(long)]
    plan: Option<String>,
    /// Locomotion: compute only the runs of these datasets (comma-separated). Every run's
    /// record is committed beside the report (`<results>/runs/<id>.json`), and a run whose
    /// committed record has its keys is taken from there, not computed; the report lists the
    /// runs that have none yet. So a table too long for one sitting is run a few rows at a time.
    #[arg(long, value_delimiter = ',')]
    datasets: Vec<String>,
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SlurmArgs {
    #[command(subcommand)]
    command: Option<SlurmCommand>,
    /// The experiment file (YAML), as for `eda run`.
    config: Option<PathBuf>,
    /// Records, scripts (slurm/) and task logs (slurm/logs/) [default: runs/<name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Report folder [default: results/<name>].
    #[arg(long)]
    results: Option<PathBuf>,
    /// The artifact cache, on a filesystem every node shares [default: as `eda run`'s].
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Replace the file's seeds (repeat for several).
    #[arg(long = "seed")]
    seeds: Vec<u64>,
    /// Compute device of the tasks: flex (default), or vulkan with a Vulkan build (GPU partitions).
    #[arg(long, default_value = "flex")]
    device: String,
    /// Slurm partition.
    #[arg(long)]
    partition: Option<String>,
    /// Time limit of each task (Slurm's formats, e.g. 2:00:00).
    #[arg(long)]
    time: Option<String>,
    /// Cores per task (also its worker threads).
    #[arg(long, default_value_t = 1)]
    cpus_per_task: usize,
    /// GPUs per task (--gpus).
    #[arg(long)]
    gpus: Option<String>,
    /// At most this many tasks of one level at once.
    #[arg(long)]
    max_parallel: Option<usize>,
    /// Print the scripts and the array sizes; write and submit nothing.
    #[arg(long)]
    dry_run: bool,
}

#[derive(Subcommand)]
enum SlurmCommand {
    /// Per level: artifacts done, running, pending, failed (with their logs) and not run.
    Status {
        /// The run folder (the `--out` of `eda slurm`).
        run: PathBuf,
    },
}

#[derive(Subcommand)]
enum DataCommand {
    /// Draw a toy bandit dataset (TOY.md) and store it as Parquet transitions.
    Toy {
        /// swissroll, 8gaussians, moons, rings, checkerboard or 2spirals.
        #[arg(long)]
        task: String,
        /// Number of samples.
        #[arg(long, default_value_t = 1_000_000)]
        size: usize,
        /// Seed of the draw.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The Parquet file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Import a D4RL HDF5 file (next observations derived as qlearning_dataset does).
    #[cfg(feature = "hdf5")]
    D4rl {
        /// The .hdf5 file.
        file: PathBuf,
        /// Environment name for the metadata, e.g. hopper.
        #[arg(long)]
        env: String,
        /// The Parquet file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Import a Minari HDF5 file (one group per episode).
    #[cfg(feature = "hdf5")]
    Minari {
        /// The .hdf5 file.
        file: PathBuf,
        /// Environment name for the metadata, e.g. hopper.
        #[arg(long)]
        env: String,
        /// The Parquet file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Generate a locomotion dataset by a D4RL recipe from a SAC run's snapshots, with its card.
    #[cfg(feature = "mujoco")]
    Generate {
        /// <env>-<recipe>: hopper, halfcheetah or walker2d with random, medium, expert,
        /// medium-replay or medium-expert, e.g. hopper-medium-replay.
        name: String,
        /// The SAC run folder (`eda sac --out`); not needed for random.
        #[arg(long)]
        run: Option<PathBuf>,
        /// Transitions (medium-replay: as many as the agent saw up to the medium snapshot).
        #[arg(long, default_value_t = 1_000_000)]
        size: usize,
        /// Seed of the rollouts.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The Parquet file to write; the card goes beside it, its extension replaced by .card.json (hopper-medium.parquet -> hopper-medium.card.json).
        #[arg(long)]
        out: PathBuf,
    },
    /// Copy what the dataset recipes need from a SAC run folder (run.json, the manifest, the
    /// snapshots up to medium and the last) into a folder to commit, e.g. snapshots/sac/hopper.
    #[cfg(feature = "mujoco")]
    Publish {
        /// The SAC run folder (`eda sac --out`).
        #[arg(long)]
        run: PathBuf,
        /// Where the published series goes.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print a transitions file's metadata and column statistics, or an alignment set's label
    /// statistics (Q among each state's K candidates, and how peaked softmax(alpha Q) is).
    Inspect {
        /// A Parquet transitions file or alignment set (runs/locomotion-cache/alignment_set-*).
        file: PathBuf,
        /// alpha of (M7)'s labels softmax(alpha Q), for an alignment set.
        #[arg(long, default_value_t = 3.0)]
        alpha: f64,
    },
}

fn run(cli: Cli) -> Result<(), ExperimentError> {
    match cli.command {
        Command::Run(args) => run_experiment(args),
        Command::Verify { cache } => {
            let checked = eda_experiments::ArtifactCache::at(cache.clone()).verify()?;
            eprintln!("verify: {checked} artifacts in {} match their checksums", cache.display());
            Ok(())
        }
        Command::Report { out } => report(&out),
        Command::Data { command } => data(command),
        Command::Critic { data, config, seed, out, device } => {
            let job = eda_experiments::critic_job::CriticJob::load(config.as_deref())?;
            let device = device_flag(&device)?;
            eda_experiments::critic_job::run_critic_job(&data, &job, seed, &out, &device).map(|_| ())
        }
        #[cfg(feature = "mujoco")]
        Command::Sac { env, config, seed, out } => {
            let config = eda_experiments::sac_job::load_sac_config(config.as_deref())?;
            eda_experiments::sac_job::run_sac_job(&env, &config, seed, &out, &burn::tensor::Device::flex())
        }
        Command::Slurm(args) => slurm(args),
        Command::Bench { device, compare_torch: true, .. } => compare_torch(&device),
        Command::Bench { device, stages: None, .. } => bench(&device),
        Command::Bench { device, stages: Some(config), steps, .. } => stage_bench(&config, steps, &device),
    }
}

/// `--out` and `--results` of experiment `name`, by default `runs/<name>` and `results/<name>`.
fn run_folders(name: &str, out: Option<PathBuf>, results: Option<PathBuf>) -> (PathBuf, PathBuf) {
    (out.unwrap_or_else(|| PathBuf::from("runs").join(name)), results.unwrap_or_else(|| PathBuf::from("results").join(name)))
}

/// The locomotion experiments' shared cache by default: an ablation reuses the table's models.
fn locomotion_cache() -> PathBuf {
    PathBuf::from("runs").join("locomotion-cache")
}

/// The defaults of `eda run` for an experiment: its name, the records, report and cache
/// folders, and its stage graph as a plan.
fn experiment_plan(
    config: &std::path::Path,
    out: Option<PathBuf>,
    results: Option<PathBuf>,
    cache: Option<PathBuf>,
    seeds: &[u64],
) -> Result<(String, PathBuf, PathBuf, PathBuf, Vec<eda_experiments::run_scope::PlannedLevel>), ExperimentError> {
    let seeds = (!seeds.is_empty()).then_some(seeds);
    #[cfg(feature = "mujoco")]
    if eda_experiments::locomotion_config::is_locomotion(config)? {
        let (experiment, runs) = eda_experiments::locomotion_config::LocomotionExperiment::load(config, seeds)?;
        let (out, results) = run_folders(&experiment.name, out, results);
        let cache = cache.unwrap_or_else(locomotion_cache);
        let plan = eda_experiments::locomotion_runner::locomotion_plan(&runs, &cache)?;
        return Ok((experiment.name, out, results, cache, plan));
    }
    let experiment = LoadedExperiment::load(config)?;
    let runs = expand(&experiment, seeds)?;
    let name = experiment.config.name;
    let (out, results) = run_folders(&name, out, results);
    let cache = cache.unwrap_or_else(|| out.join("cache"));
    let (_, pending) = split_committed(&runs, &experiment.config.report, &results)?;
    let plan = toy_plan(&pending, &out, &cache);
    Ok((name, out, results, cache, plan))
}

/// `eda slurm`: plans, writes and submits the job arrays; `eda slurm status`.
fn slurm(args: SlurmArgs) -> Result<(), ExperimentError> {
    use eda_experiments::slurm::{status, EdaCommand, SlurmResources, Submission};
    if let Some(SlurmCommand::Status { run }) = args.command {
        print!("{}", status(&run)?);
        return Ok(());
    }
    let Some(config) = args.config else {
        return Err(ExperimentError::Config { file: "eda slurm".into(), key: "CONFIG".into(), why: "name an experiment file (or `status RUN`)".into() });
    };
    // The tasks run in this folder and re-read the experiment as `eda run` does, with every
    // default made explicit and every path as given (the report names the config file).
    let (name, out, results, cache, levels) = experiment_plan(&config, args.out, args.results, args.cache, &args.seeds)?;
    let program = std::env::current_exe().map_err(|e| ExperimentError::io(std::path::Path::new("eda"), e))?;
    let workdir = std::env::current_dir().map_err(|e| ExperimentError::io(std::path::Path::new("."), e))?;
    let command = EdaCommand { program, workdir, config, out, results, cache, device: args.device, seeds: args.seeds };
    let resources = SlurmResources { partition: args.partition, time: args.time, cpus_per_task: args.cpus_per_task.max(1), gpus: args.gpus, max_parallel: args.max_parallel };
    let mut submission = Submission::plan(&levels, command, resources, &name);
    for job in &submission.jobs {
        let size = job.level.as_ref().map_or(String::from("one job"), |l| format!("array of {} (of {} artifacts)", job.indices.len(), l.artifacts.len()));
        eprintln!("{}: {size} -> {}", job.name, job.script.display());
    }
    if args.dry_run {
        for job in &submission.jobs {
            println!("# ---- {}\n{}", job.script.display(), submission.script(job));
        }
        return Ok(());
    }
    submission.write()?;
    submission.submit()?;
    let ids: Vec<String> = submission.jobs.iter().map(|j| format!("{} {}", j.name, j.job_id.as_deref().unwrap_or("?"))).collect();
    eprintln!("submitted: {}", ids.join(", "));
    eprintln!("progress: eda slurm status {}", submission.command.workdir.join(&submission.command.out).display());
    Ok(())
}

/// `eda run`: a toy experiment here, a locomotion one in [`run_locomotion`].
fn run_experiment(args: RunArgs) -> Result<(), ExperimentError> {
    let start = Instant::now();
    let scope = RunScope::from_args(args.stage.as_deref(), args.index).map_err(|why| ExperimentError::Config { file: "eda run".into(), key: "--stage".into(), why })?;
    #[cfg(feature = "mujoco")]
    if eda_experiments::locomotion_config::is_locomotion(&args.config)? {
        return run_locomotion(args, scope);
    }
    let RunArgs { config, out, results, seeds, device, workers, dry_run, cache, plan, datasets, .. } = args;
    if !datasets.is_empty() {
        return Err(ExperimentError::Config { file: config, key: "--datasets".into(), why: "only a locomotion experiment has datasets".into() });
    }
    let experiment = LoadedExperiment::load(&config)?;
    let runs = expand(&experiment, (!seeds.is_empty()).then_some(&seeds[..]))?;
    let (out, results) = run_folders(&experiment.config.name, out, results);
    let (committed, pending) = split_committed(&runs, &experiment.config.report, &results)?;
    let device = eda_models::device_from_name(&device).map_err(|e| ExperimentError::Config {
        file: config.clone(),
        key: "--device".into(),
        why: e.to_string(),
    })?;
    let name = &experiment.config.name;
    let workers = workers.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let cache = cache.unwrap_or_else(|| out.join("cache"));
    if let Some(expected) = plan {
        check_plan(&config, &expected, &toy_plan(&pending, &out, &cache))?;
    }
    let log = Log::default();
    log.line(format!("{}: {} runs, cache {}, report {}", config.display(), runs.len(), cache.display(), results.display()));
    if pending.len() < runs.len() {
        log.line(format!("{} of them taken from their committed records in {}", runs.len() - pending.len(), results.join("runs").display()));
    }
    let options = RunOptions { out: out.clone(), cache, scope: scope.clone(), workers, device, dry_run };
    let (computed, counts) = run_toy_experiment(&pending, &options, &log)?;
    if dry_run {
        return Ok(());
    }
    for (stage, (computed, cached)) in &counts.stages {
        log.line(format!("stage {stage}: {computed} computed, {cached} cached"));
    }
    if let RunScope::Level { name, .. } = &scope {
        log.line(format!("level {name} done in {:.1?}", start.elapsed()));
        return Ok(());
    }
    if experiment.config.report.commit_records {
        commit_toy_records(&computed, &results)?;
    }
    let records = merge_committed(committed, computed, &out)?;
    let index = ExperimentIndex {
        name: name.clone(),
        config_file: config.clone(),
        results,
        runs: records.iter().map(|r| r.id.clone()).collect(),
        report: experiment.config.report.clone(),
    };
    index.save(&out)?;
    if scope == RunScope::All {
        eda_experiments::report::write_counts(&out, &counts)?;
    }
    for path in write_report(&index, &records)? {
        log.line(format!("wrote {}", path.display()));
    }
    log.line(format!("done in {:.1?}", start.elapsed()));
    Ok(())
}

/// `eda report`: the table, summary, metrics and figures of a finished run folder again.
fn report(out: &std::path::Path) -> Result<(), ExperimentError> {
    #[cfg(feature = "mujoco")]
    if eda_experiments::locomotion_report::LocomotionIndex::path(out).exists() {
        let index = eda_experiments::locomotion_report::LocomotionIndex::load(out)?;
        let records = index.records(out)?;
        for path in eda_experiments::locomotion_report::write_locomotion_report(&index, &records)? {
            eprintln!("wrote {}", path.display());
        }
        return Ok(());
    }
    let index = ExperimentIndex::load(out)?;
    let records = index.records(out)?;
    for path in write_report(&index, &records)? {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// `eda data ...`.
fn data(command: DataCommand) -> Result<(), ExperimentError> {
    match command {
        DataCommand::Toy { task, size, seed, out } => {
            let task: eda_data::ToyTask = task.parse().map_err(|e: eda_data::DataError| ExperimentError::Config { file: "--task".into(), key: "task".into(), why: e.to_string() })?;
            if size == 0 {
                return Err(ExperimentError::Config { file: "--size".into(), key: "size".into(), why: "must be at least 1".into() });
            }
            let samples = task.sample(size, &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed));
            let set = samples.to_transitions(task, seed).map_err(|e| ExperimentError::io(&out, e))?;
            set.write_parquet(&out).map_err(|e| ExperimentError::io(&out, e))?;
            eprintln!("wrote {size} {task} transitions to {}", out.display());
            Ok(())
        }
        #[cfg(feature = "hdf5")]
        DataCommand::D4rl { file, env, out } => import(&file, &env, &out, "d4rl", eda_data::import_d4rl),
        #[cfg(feature = "hdf5")]
        DataCommand::Minari { file, env, out } => import(&file, &env, &out, "minari", eda_data::import_minari),
        #[cfg(feature = "mujoco")]
        DataCommand::Generate { name, run, size, seed, out } => generate_dataset(&name, run.as_deref(), size, seed, &out),
        #[cfg(feature = "mujoco")]
        DataCommand::Publish { run, out } => {
            if !run.join("agent.ckpt").exists() {
                eprintln!("data: warning: {} has not finished its budget (no agent.ckpt); its last snapshot is not final", run.display());
            }
            let published = eda_envs::publish_snapshots(&run, &out).map_err(|e| ExperimentError::Stage { stage: "publish".into(), why: e.to_string() })?;
            for s in &published {
                eprintln!("data: {} step {}: return {:.1}, score {:.1}", s.file, s.step, s.return_mean, s.score);
            }
            eprintln!("data: published {} snapshots of {} into {}", published.len(), run.display(), out.display());
            Ok(())
        }
        DataCommand::Inspect { file, alpha } => {
            match eda_data::Transitions::read_parquet(&file) {
                Ok(set) => print!("{}", inspect(&set)),
                Err(transitions_error) => match eda_align::AlignmentSet::read_parquet(&file) {
                    Ok(set) => print!("{}", inspect_alignment_set(&set, alpha)),
                    Err(alignment_error) => {
                        let why = format!("neither a transitions file ({transitions_error}) nor an alignment set ({alignment_error})");
                        return Err(ExperimentError::Stage { stage: "inspect".into(), why });
                    }
                },
            }
            Ok(())
        }
    }
}

/// The device named by a `--device` flag (a config error naming the flag if unknown).
fn device_flag(name: &str) -> Result<burn::tensor::Device, ExperimentError> {
    eda_models::device_from_name(name).map_err(|e| ExperimentError::Config { file: "--device".into(), key: "device".into(), why: e.to_string() })
}

/// `eda bench`: the speed tables of this machine, one run.
fn bench(name: &str) -> Result<(), ExperimentError> {
    let device = device_flag(name)?;
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("eda benchmark (models, critic, alignment), device {name}, {threads} hardware threads\n");
    if name != "flex" {
        let (energy, gradient) = eda_models::benchmark::agreement_with_flex(&eda_models::NetConfig::default(), 512, &device);
        println!("agreement with flex (BDM, same weights, 512 inputs): max relative difference {energy:.2e} in energies, {gradient:.2e} in action-gradients\n");
    }
    let mut rows = eda_models::benchmark::reference_table(&device);
    rows.extend(eda_critic::benchmark::reference_table(&device));
    rows.extend(eda_align::benchmark::reference_table(&device));
    print!("{}", eda_models::benchmark::markdown(&rows));
    #[cfg(feature = "mujoco")]
    {
        // The stages of a locomotion run at the CPU budget (hopper's sizes).
        let c = eda_experiments::locomotion_config::LocomotionConfig::default();
        let net = c.task_net();
        let sampler = eda_models::DpmSolverConfig { clip: None, ..c.sampler.clone() };
        let rows = vec![
            eda_models::benchmark::bdm_train_step(&net, c.pretrain.batch_size, &device),
            eda_models::benchmark::bdm_train_step_unfused(&net, c.pretrain.batch_size, &device),
            eda_models::benchmark::bdm_train_step_autodiff(&net, c.pretrain.batch_size, &device),
            eda_models::benchmark::eps_net_train_step(&net, c.pretrain.batch_size, &device),
            eda_models::benchmark::eps_net_train_step_autodiff(&net, c.pretrain.batch_size, &device),
            eda_critic::benchmark::diffusion_ql_step(&net, &c.hidden, c.diffusion_ql.batch_size, &device, false),
            eda_critic::benchmark::diffusion_ql_step(&net, &c.hidden, c.diffusion_ql.batch_size, &device, true),
            eda_align::benchmark::alignment_step(&net, c.align.batch_states, c.k, &device),
            eda_align::benchmark::alignment_step_autodiff(&net, c.align.batch_states, c.k, &device),
            eda_align::benchmark::alignment_set_generation(&net, 256, c.k, &sampler, &device),
            eda_models::benchmark::bdm_sampling(&net, c.episodes, c.best_of, &sampler, &device),
            eda_models::benchmark::bdm_sampling_tensor_ops(&net, c.episodes, c.best_of, &sampler, &device),
        ];
        println!("\nlocomotion CPU budget (configs/locomotion/cpu/base.yaml), hopper sizes |S| = 11, |A| = 3:\n");
        print!("{}", eda_models::benchmark::markdown(&rows));
        // The data collector's update (configs/sac/cpu.yaml; HalfCheetah and Walker2d sizes).
        println!("\nSAC (configs/sac/cpu.yaml), |S| = 17, |A| = 6:\n");
        print!("{}", eda_models::benchmark::markdown(&eda_envs::sac_timing::sac_rows(256, &device)));
    }
    let data = eda_data::benchmark::data_table(1_000_000, 17, 6, &std::env::temp_dir()).map_err(|e| ExperimentError::Stage { stage: "bench".into(), why: e.to_string() })?;
    println!("\n| data path | s | rate |\n|---|---:|---:|");
    for row in data {
        let rate = row.rate.map(|(v, unit)| format!("{v:.0} {unit}")).unwrap_or_default();
        println!("| {} | {:.3} | {rate} |", row.name, row.seconds);
    }
    Ok(())
}

/// `eda bench --compare-torch`.
fn compare_torch(name: &str) -> Result<(), ExperimentError> {
    let device = device_flag(name)?;
    print!("{}", eda_experiments::torch_comparison::compare(std::path::Path::new("."), &[1, 2], &device)?);
    Ok(())
}

/// `eda bench --stages CONFIG`.
fn stage_bench(config: &std::path::Path, steps: usize, device: &str) -> Result<(), ExperimentError> {
    #[cfg(feature = "mujoco")]
    {
        let device = device_flag(device)?;
        let (_, runs) = eda_experiments::locomotion_config::LocomotionExperiment::load(config, None)?;
        print!("{}", eda_experiments::stage_benchmark::stage_table(&runs, steps, &device, &Log::default())?);
        Ok(())
    }
    #[cfg(not(feature = "mujoco"))]
    {
        let _ = (config, steps, device);
        Err(ExperimentError::Config { file: "--stages".into(), key: "--stages".into(), why: "locomotion experiments need the mujoco feature".into() })
    }
}

/// `--plan`: errors unless `plan` (what the experiment reads as now) has the digest `expected`.
fn check_plan(config: &std::path::Path, expected: &str, plan: &[eda_experiments::run_scope::PlannedLevel]) -> Result<(), ExperimentError> {
    let digest = plan_digest(plan);
    if digest == expected {
        return Ok(());
    }
    let why = format!("the experiment's plan is {digest}, not the {expected} it was submitted with: the file (or a dataset it reads) changed since; plan and submit again (`eda slurm`)");
    Err(ExperimentError::Config { file: config.to_path_buf(), key: "--plan".into(), why })
}

/// `eda run` on a locomotion experiment (a file with a `locomotion` section).
#[cfg(feature = "mujoco")]
fn run_locomotion(args: RunArgs, scope: RunScope) -> Result<(), ExperimentError> {
    use eda_experiments::locomotion_config::LocomotionExperiment;
    use eda_experiments::locomotion_report::{write_locomotion_report, LocomotionIndex};
    use eda_experiments::locomotion_runner::{locomotion_plan, run_locomotion_experiment, LocomotionOptions};
    use eda_experiments::committed_records::{commit_records, committed_records};
    let RunArgs { config, out, results, seeds, device, workers, dry_run, cache, plan, datasets, .. } = args;
    let config = config.as_path();
    let start = Instant::now();
    let (experiment, runs) = LocomotionExperiment::load(config, (!seeds.is_empty()).then_some(&seeds[..]))?;
    let device = eda_models::device_from_name(&device).map_err(|e| ExperimentError::Config { file: config.to_path_buf(), key: "--device".into(), why: e.to_string() })?;
    for name in &datasets {
        if !experiment.datasets.iter().any(|d| d.to_string() == *name) {
            let known: Vec<String> = experiment.datasets.iter().map(|d| d.to_string()).collect();
            return Err(ExperimentError::Config { file: config.to_path_buf(), key: "--datasets".into(), why: format!("{name} is not one of the experiment's datasets ({})", known.join(", ")) });
        }
    }
    let (out, results) = run_folders(&experiment.name, out, results);
    let workers = workers.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let log = Log::default();
    log.line(format!("{}: {} locomotion runs, records {}, report {}", config.display(), runs.len(), out.display(), results.display()));
    // A full run takes what the report folder has committed; a level or report scope is the
    // cache's business alone.
    let committed = if scope == RunScope::All { committed_records(&runs, &results)? } else { vec![None; runs.len()] };
    let wanted = |run: &eda_experiments::locomotion_config::LocomotionRun| datasets.is_empty() || datasets.contains(&run.config.dataset.to_string());
    let todo: Vec<_> = runs.iter().zip(&committed).filter(|(run, c)| c.is_none() && wanted(run)).map(|(run, _)| run.clone()).collect();
    let taken = committed.iter().filter(|c| c.is_some()).count();
    if taken > 0 {
        log.line(format!("{taken} of {} runs taken from the committed records in {}", runs.len(), results.join("runs").display()));
    }
    if dry_run {
        for (run, c) in runs.iter().zip(&committed) {
            let state = if c.is_some() { "committed" } else if wanted(run) { "to compute" } else { "left out (--datasets)" };
            log.line(format!("{}: {state}, methods {:?}", run.id, run.config.methods.iter().map(|m| m.name()).collect::<Vec<_>>()));
        }
        return Ok(());
    }
    let cache = cache.unwrap_or_else(locomotion_cache);
    if let Some(expected) = plan {
        check_plan(config, &expected, &locomotion_plan(&runs, &cache)?)?;
    }
    let computed = if todo.is_empty() && scope == RunScope::All { vec![] } else { run_locomotion_experiment(if scope == RunScope::All { &todo } else { &runs }, &LocomotionOptions { out: out.clone(), cache, scope: scope.clone(), workers, device }, &log)? };
    if let RunScope::Level { name, .. } = &scope {
        log.line(format!("level {name} done in {:.1?}", start.elapsed()));
        return Ok(());
    }
    commit_records(&runs, &computed, &results)?;
    // The report's records in the experiment's order: computed now, or committed before.
    let mut records = Vec::new();
    let mut missing = Vec::new();
    for (run, c) in runs.iter().zip(committed) {
        match computed.iter().find(|r| r.id == run.id).cloned().or(c) {
            Some(record) => records.push(record),
            None => missing.push(run.id.clone()),
        }
    }
    let index = LocomotionIndex {
        name: experiment.name.clone(),
        config_file: config.to_path_buf(),
        results,
        runs: records.iter().map(|r| r.id.clone()).collect(),
        ablation: experiment.ablation.clone(),
        missing,
    };
    index.save(&out)?;
    for path in write_locomotion_report(&index, &records)? {
        log.line(format!("wrote {}", path.display()));
    }
    log.line(format!("done in {:.1?}", start.elapsed()));
    Ok(())
}

/// `eda data generate`: a recipe's dataset and card, both written atomically.
#[cfg(feature = "mujoco")]
fn generate_dataset(name: &str, run: Option<&std::path::Path>, size: usize, seed: u64, out: &std::path::Path) -> Result<(), ExperimentError> {
    let bad = |why: String| ExperimentError::Config { file: "<name>".into(), key: "name".into(), why };
    let eda_experiments::locomotion_config::DatasetName { task, recipe } = name.parse().map_err(bad)?;
    let run = match (run, recipe) {
        (Some(run), _) => run,
        (None, eda_envs::Recipe::Random) => std::path::Path::new("-"),
        (None, _) => return Err(ExperimentError::Config { file: "--run".into(), key: "run".into(), why: format!("{recipe} needs the SAC run folder whose snapshots it rolls out") }),
    };
    eprintln!("data: generating {task}-{recipe} ({size} transitions, seed {seed}) from {} into {}", run.display(), out.display());
    let (set, card) = eda_envs::generate(task, recipe, run, size, seed, &burn::tensor::Device::flex()).map_err(|e| ExperimentError::Stage { stage: "generate".into(), why: e.to_string() })?;
    set.write_parquet(out).map_err(|e| ExperimentError::io(out, e))?;
    let card_path = out.with_extension("card.json");
    eda_models::checkpoint::write_atomic(&card_path, &serde_json::to_vec_pretty(&card).expect("the card serialises")).map_err(|e| ExperimentError::io(&card_path, e))?;
    eprintln!("{}", serde_json::to_string_pretty(&card).expect("the card serialises"));
    eprintln!("data: wrote {} and {}", out.display(), card_path.display());
    Ok(())
}

/// Imports `file` with `importer` and writes it to `out` as Parquet transitions.
#[cfg(feature = "hdf5")]
fn import(
    file: &std::path::Path,
    env: &str,
    out: &std::path::Path,
    format: &str,
    importer: fn(&std::path::Path, &str, &str) -> Result<eda_data::Transitions, eda_data::DataError>,
) -> Result<(), ExperimentError> {
    let source = format!("{format}:{}", file.display());
    let set = importer(file, env, &source).map_err(|e| ExperimentError::Stage { stage: "import".into(), why: e.to_string() })?;
    set.write_parquet(out).map_err(|e| ExperimentError::io(out, e))?;
    eprintln!("wrote {} transitions to {}", set.len(), out.display());
    Ok(())
}

/// Metadata, counts and per-column statistics of a transitions set.
fn inspect(set: &eda_data::Transitions) -> String {
    let m = set.meta();
    let mut out = format!(
        "environment {}, source {}, seed {}, |S| = {}, |A| = {}\n{} transitions, {} episodes, {} terminal, {} timeouts\n",
        m.environment,
        m.source,
        m.seed,
        m.observation_dim,
        m.action_dim,
        set.len(),
        set.episode_ids().iter().collect::<std::collections::BTreeSet<_>>().len(),
        set.terminals().iter().filter(|&&t| t).count(),
        set.timeouts().iter().filter(|&&t| t).count(),
    );
    out.push_str("| column | dim | mean | std | min | max |\n|---|---:|---:|---:|---:|---:|\n");
    for (name, values, width) in [("observations", set.observations(), m.observation_dim), ("actions", set.actions(), m.action_dim), ("rewards", set.rewards(), 1)] {
        for d in 0..width {
            let column: Vec<f64> = values.iter().skip(d).step_by(width).map(|&v| v as f64).collect();
            let n = column.len() as f64;
            let mean = column.iter().sum::<f64>() / n;
            let std = (column.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
            let (lo, hi) = column.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            out.push_str(&format!("| {name} | {d} | {mean:.4} | {std:.4} | {lo:.4} | {hi:.4} |\n"));
        }
    }
    out
}

/// Dimensions and label statistics of an alignment set.
fn inspect_alignment_set(set: &eda_align::AlignmentSet, alpha: f64) -> String {
    let s = set.label_statistics(alpha);
    format!(
        "alignment set: {} states x K = {} candidates, |S| = {}, |A| = {}\n\
         labels: mean {:.4}, min {:.4}, max {:.4}\n\
         within a state: std {:.4} (mean over states), max - min {:.4} (median)\n\
         softmax({alpha} Q): top weight {:.4} on average (1/K = {:.4} for equal labels, 1 for one-hot)\n",
        set.len(),
        set.k,
        set.state_dim,
        set.action_dim,
        s.mean,
        s.min,
        s.max,
        s.within_state_std,
        s.median_spread,
        s.mean_top_weight,
        1.0 / set.k as f64,
    )
}

fn main() -> ExitCode {
    eda_experiments::heap_retention::retain_freed_memory();
    eda_experiments::termination::install();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(error.exit_code() as u8)
        }
    }
}
