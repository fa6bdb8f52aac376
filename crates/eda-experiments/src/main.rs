//! `eda`: run YAML experiments and sweeps, regenerate their reports, print speed tables.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use eda_experiments::config::LoadedExperiment;
use eda_experiments::report::{write_report, ExperimentIndex};
use eda_experiments::sweep::expand;
use eda_experiments::toy_runner::{run_toy_experiment, Log, RunOptions};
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
    Run {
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
    },
    /// Regenerate the table, summary, metrics and figures of a finished run folder.
    Report {
        /// The run folder (the `--out` of `eda run`), e.g. runs/toy-quickstart.
        out: PathBuf,
    },
    /// Print the speed table of models and alignment (one run, this machine).
    Bench,
}

fn run(cli: Cli) -> Result<(), ExperimentError> {
    match cli.command {
        Command::Run { config, out, results, seeds, device, workers, dry_run } => {
            let start = Instant::now();
            let experiment = LoadedExperiment::load(&config)?;
            let runs = expand(&experiment, (!seeds.is_empty()).then_some(&seeds[..]))?;
            let device = eda_models::device_from_name(&device).map_err(|e| ExperimentError::Config {
                file: config.clone(),
                key: "--device".into(),
                why: e.to_string(),
            })?;
            let name = &experiment.config.name;
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(name));
            let results = results.unwrap_or_else(|| PathBuf::from("results").join(name));
            let workers = workers.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
            let log = Log::default();
            log.line(format!("{}: {} runs, cache {}, report {}", config.display(), runs.len(), out.display(), results.display()));
            let options = RunOptions { out: out.clone(), workers, device, dry_run };
            let (records, counts) = run_toy_experiment(&runs, &options, &log)?;
            if dry_run {
                return Ok(());
            }
            for (stage, (computed, cached)) in &counts.stages {
                log.line(format!("stage {stage}: {computed} computed, {cached} cached"));
            }
            let index = ExperimentIndex {
                name: name.clone(),
                config_file: config.clone(),
                results,
                runs: records.iter().map(|r| r.id.clone()).collect(),
                report: experiment.config.report.clone(),
            };
            index.save(&out)?;
            eda_experiments::report::write_counts(&out, &counts)?;
            for path in write_report(&index, &records)? {
                log.line(format!("wrote {}", path.display()));
            }
            log.line(format!("done in {:.1?}", start.elapsed()));
            Ok(())
        }
        Command::Report { out } => {
            let index = ExperimentIndex::load(&out)?;
            let records = index.records(&out)?;
            for path in write_report(&index, &records)? {
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Bench => {
            let device = burn::tensor::Device::flex();
            let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
            println!("eda-models benchmark, Flex backend, {threads} hardware threads\n");
            let mut rows = eda_models::benchmark::reference_table(&device);
            rows.extend(eda_align::benchmark::reference_table(&device));
            print!("{}", eda_models::benchmark::markdown(&rows));
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(error.exit_code() as u8)
        }
    }
}
