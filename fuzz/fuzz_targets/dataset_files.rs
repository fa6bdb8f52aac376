//! Any bytes as a dataset file: the Parquet readers (transitions, alignment sets), the D4RL
//! and Minari importers and the checkpoint decoder return an error or a valid value, never
//! panic. The first byte picks the reader.
#![no_main]

use burn::tensor::Device;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The readers catch panics of the decoders they use (parquet, arrow-ipc); libfuzzer-sys's
    // own hook would abort on those too, so only a panic that escapes counts as a crash.
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| std::panic::set_hook(Box::new(|_| {})));
    let Some((&which, bytes)) = data.split_first() else { return };
    let dir = std::env::temp_dir().join(format!("eda-fuzz-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("input");
    std::fs::write(&path, bytes).unwrap();
    match which % 5 {
        0 => drop(eda_data::Transitions::read_parquet(&path)),
        1 => drop(eda_align::AlignmentSet::read_parquet(&path)),
        2 => drop(eda_data::import_d4rl(&path, "hopper", "fuzz")),
        3 => drop(eda_data::import_minari(&path, "hopper", "fuzz")),
        _ => drop(eda_models::checkpoint::decode::<eda_models::Bdm>(bytes, &path, &Device::flex())),
    }
});
