//! Crash-resume under a seeded schedule of SIGKILLs (issue 8): a small two-task beta sweep runs
//! once uninterrupted; then the same experiment is killed at seeded moments of its restarts
//! (anywhere: inside a training stage, while sampling, between stages, while writing the
//! report) until a restart finishes. After every kill each artifact present in the cache must
//! be whole (checkpoints pass their checksum, JSON parses, sample files have whole points); at
//! the end every artifact and report file equals the uninterrupted run's byte for byte and
//! `eda verify` accepts the checksum manifest. `EDA_KILL_SEED` replays another schedule.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use burn::tensor::Device;
use eda_models::Bdm;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;
use common::scratch;

const CONFIG: &str = r#"
name: kills
tasks: [moons, 8gaussians]
seeds: [0]
toy:
  dataset_size: 4000
  net: {action_dim: 2, state_dim: 0, action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0}
  pretrain: {steps: 1200, batch_size: 256, learning_rate: 0.003, decay: linear}
  alignment_groups: 400
  k: 8
  align: {alpha: 1.0, learning_rate: 0.0003, batch_states: 32, steps: 600}
  sampler: {order: 3, steps: 10, spacing: log_snr}
  eval_samples: 3000
  reference_size: 30000
sweep:
  align.beta: [0.3, 1.0]
report: {toy_grid: false, ablation: align.beta}
"#;

fn command(config: &Path, out: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_eda"));
    command.arg("run").arg(config).arg("--out").arg(out).arg("--results").arg(out.join("report")).args(["--workers", "2"]);
    command.stdout(Stdio::null()).stderr(Stdio::null());
    command
}

/// Every file of a folder, by name, except temporary files (dot-names) and wall times.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .map(|entries| entries.flatten().map(|e| (e.file_name().to_string_lossy().into_owned(), e.path())).collect::<Vec<_>>())
        .unwrap_or_default()
        .into_iter()
        .filter(|(n, p)| !n.starts_with('.') && !n.ends_with(".seconds") && p.is_file())
        .map(|(n, p)| (n, std::fs::read(p).unwrap()))
        .collect();
    files.sort();
    files
}

/// Same file names with the same bytes (names only in the message: the bytes are long).
fn assert_same(resumed: &Path, whole: &Path, what: &str) {
    let (a, b) = (contents(resumed), contents(whole));
    let names = |files: &[(String, Vec<u8>)]| files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "{what}: the resumed run made other files");
    let differing: Vec<&String> = a.iter().zip(&b).filter(|(x, y)| x.1 != y.1).map(|(x, _)| &x.0).collect();
    assert!(differing.is_empty(), "{what}: these files differ from the uninterrupted run's: {differing:?}");
}

/// What a reader would accept: every present artifact is a whole one.
fn assert_whole(cache: &Path, after: &str) {
    let device = Device::flex();
    for (name, bytes) in contents(cache) {
        let path = cache.join(&name);
        if name.ends_with(".ckpt") {
            eda_models::checkpoint::load::<Bdm>(&path, &device).unwrap_or_else(|e| panic!("{after}: {name} is not a whole checkpoint: {e}"));
        } else if name.ends_with(".json") {
            serde_json::from_slice::<serde_json::Value>(&bytes).unwrap_or_else(|e| panic!("{after}: {name} is not whole JSON: {e}"));
        } else if name.ends_with(".f32") {
            assert_eq!(bytes.len() % 8, 0, "{after}: {name} holds a partial point");
        } else if name.ends_with(".seconds.partial") {
            let text = String::from_utf8(bytes).unwrap_or_default();
            assert!(text.ends_with('\n') && text.trim().parse::<f64>().is_ok(), "{after}: {name} is not a whole number of seconds: {text:?}");
        } else if name.ends_with(".partial") {
            assert!(bytes.len() > 64, "{after}: {name} is truncated");
        }
    }
}

/// The stage a kill interrupted, from what the cache holds.
fn stage_at_kill(cache: &Path, report: &Path) -> &'static str {
    let names: Vec<String> = contents(cache).into_iter().map(|(n, _)| n).collect();
    let has = |prefix: &str, ext: &str| names.iter().any(|n| n.starts_with(prefix) && n.ends_with(ext));
    if names.iter().any(|n| n == "manifest.json") || report.join("table.md").exists() {
        "report"
    } else if has("metrics-", ".json") {
        "metrics"
    } else if has("samples-", ".f32") {
        "sampling"
    } else if has("aligned-", ".partial") || has("aligned-", ".json") {
        "alignment"
    } else if has("behavior-", ".json") {
        "between pretraining and alignment"
    } else if has("behavior-", ".partial") {
        "pretraining"
    } else {
        "start"
    }
}

#[test]
fn a_run_killed_on_a_seeded_schedule_ends_as_the_uninterrupted_one() {
    let dir = scratch("schedule");
    let config = dir.join("kills.yaml");
    std::fs::write(&config, CONFIG).unwrap();

    let whole = dir.join("whole");
    let started = Instant::now();
    assert!(command(&config, &whole).status().unwrap().success());
    let duration = started.elapsed();

    let seed: u64 = std::env::var("EDA_KILL_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20261214);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let killed = dir.join("killed");
    let (cache, report) = (killed.join("cache"), killed.join("report"));
    let mut kills = Vec::new();
    for attempt in 0..16 {
        let mut child = command(&config, &killed).spawn().unwrap();
        // Kill points spread over a whole run's length; a restart that finishes first ends it.
        let delay = duration.mul_f64(rng.random_range(0.05..0.35));
        let deadline = Instant::now() + delay;
        let mut finished = None;
        while Instant::now() < deadline {
            if let Some(status) = child.try_wait().unwrap() {
                finished = Some(status);
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        if let Some(status) = finished {
            assert!(status.success(), "restart {attempt} failed");
            break;
        }
        child.kill().unwrap();
        child.wait().unwrap();
        let stage = stage_at_kill(&cache, &report);
        assert_whole(&cache, &format!("kill {} ({stage})", kills.len() + 1));
        kills.push((delay, stage));
    }
    // One more restart: a kill may have come while the report was written.
    assert!(command(&config, &killed).status().unwrap().success(), "the final restart failed");
    println!("schedule seed {seed}: an uninterrupted run takes {duration:.1?}; {} kills:", kills.len());
    for (delay, stage) in &kills {
        println!("  after {delay:.2?}: during {stage}");
    }
    assert!(kills.len() >= 3, "the schedule should interrupt the run several times, got {kills:?}");

    assert_same(&cache, &whole.join("cache"), "cache");
    assert_same(&report, &whole.join("report"), "report");
    let output = Command::new(env!("CARGO_BIN_EXE_eda")).arg("verify").arg(&cache).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));

    // A damaged artifact is caught by the manifest.
    let victim = contents(&cache).into_iter().find(|(n, _)| n.ends_with(".f32")).unwrap().0;
    let mut bytes = std::fs::read(cache.join(&victim)).unwrap();
    bytes[17] ^= 1;
    std::fs::write(cache.join(&victim), bytes).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_eda")).arg("verify").arg(&cache).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && stderr.contains(&victim) && stderr.contains("checksum"), "{stderr}");
}
