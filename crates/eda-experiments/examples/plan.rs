//! Prints the runs a toy experiment file expands to and each run's stage keys (what the cache
//! would share between them): `plan <config.yaml>`.

use eda_experiments::config::LoadedExperiment;
use eda_experiments::sweep::expand;
use eda_experiments::toy_runner::RunKeys;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: plan <config.yaml>");
        std::process::exit(2)
    };
    let runs = LoadedExperiment::load(path.as_ref()).and_then(|e| expand(&e, None)).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code())
    });
    let mut behaviors = std::collections::BTreeSet::new();
    for run in &runs {
        let keys = RunKeys::of(&run.toy, run.dataset_digest.as_deref());
        println!("{:40} behavior {} aligned {} metrics {}", run.id, keys.behavior, keys.aligned, keys.metrics);
        behaviors.insert(keys.behavior);
    }
    println!("{} runs share {} behavior models", runs.len(), behaviors.len());
}
