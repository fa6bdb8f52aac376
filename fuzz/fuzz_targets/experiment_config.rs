//! Any bytes as an experiment file (toy or locomotion): loading and sweep expansion return
//! an error or runs, never panic.
#![no_main]

use eda_experiments::config::LoadedExperiment;
use eda_experiments::locomotion_config::{is_locomotion, LocomotionExperiment};
use eda_experiments::sweep::expand;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("eda-fuzz-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("experiment.yaml");
    std::fs::write(&path, data).unwrap();
    if matches!(is_locomotion(&path), Ok(true)) {
        let _ = LocomotionExperiment::load(&path, None);
    } else if let Ok(experiment) = LoadedExperiment::load(&path) {
        let _ = expand(&experiment, None);
    }
});
