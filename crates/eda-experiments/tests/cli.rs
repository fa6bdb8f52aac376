//! The `eda` binary end to end on tiny budgets: config errors, stage caching across a sweep,
//! and resuming after a kill.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{eda, scratch};

/// A budget small enough for a test: seconds per run.
const TINY: &str = r#"
toy:
  dataset_size: 4000
  net: {action_dim: 2, state_dim: 0, action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0}
  pretrain: {steps: STEPS, batch_size: 256, learning_rate: 0.003, decay: linear}
  alignment_groups: 400
  k: 8
  align: {alpha: 1.0, beta: 0.3, learning_rate: 0.0003, batch_states: 32, steps: ALIGN}
  sampler: {order: 3, steps: 10, spacing: log_snr}
  eval_samples: 3000
  reference_size: 30000
"#;

fn write_config(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, body).unwrap();
    path
}

fn tiny(steps: usize, align: usize) -> String {
    TINY.replace("STEPS", &steps.to_string()).replace("ALIGN", &align.to_string())
}

/// `eda run CONFIG --out OUT --results OUT/report --workers 1`, not yet started.
fn run_command(config: &Path, out: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_eda"));
    command.arg("run").arg(config).arg("--out").arg(out).arg("--results").arg(out.join("report")).args(["--workers", "1"]);
    command
}

fn run(config: &Path, dir: &Path, out: &str) -> Output {
    run_command(config, &dir.join(out)).output().unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).trim().to_string()
}

#[test]
fn malformed_configs_fail_with_file_key_and_exit_code_2() {
    let dir = scratch("malformed");
    let cases = [
        ("unknown_key", "name: x\ntoy:\n  align: {betta: 0.3}\n", "toy.align.betta", "unknown field `betta`"),
        ("wrong_type", "name: x\ntoy:\n  k: sixteen\n", "toy.k", "invalid type"),
        ("empty_sweep", "name: x\nsweep:\n  align.beta: []\n", "sweep.align.beta", "empty list"),
        ("negative_beta", "name: x\ntoy:\n  align: {beta: -1.0}\n", "toy.align.beta", "must be a positive number"),
        ("negative_swept_beta", "name: x\nsweep:\n  align.beta: [0.3, -0.1]\n", "sweep.align.beta", "must be a positive number"),
        ("unknown_task", "name: x\ntasks: [spiral]\n", "tasks[0]", "unknown variant `spiral`"),
        ("missing_include", "include: nowhere.yaml\nname: x\n", "include", "nowhere.yaml: no such file"),
        ("missing_dataset", "name: x\ntoy:\n  dataset: nowhere.parquet\n", "toy.dataset", "nowhere.parquet: No such file"),
        ("top_level_typo", "name: x\nseed: [1]\n", "seed", "unknown field `seed`"),
    ];
    for (name, body, key, why) in cases {
        let path = write_config(&dir, name, body);
        let output = eda(&["run", path.to_str().unwrap(), "--dry-run"]);
        let message = stderr(&output);
        println!("{name}: {message}");
        assert_eq!(output.status.code(), Some(2), "{name}: {message}");
        assert_eq!(message.lines().count(), 1, "{name}: one line expected");
        assert!(message.contains(&format!(": {key}: ")), "{name}: key `{key}` missing in {message}");
        assert!(message.contains(why), "{name}: `{why}` missing in {message}");
        assert!(message.contains(&path.display().to_string()), "{name}: file missing in {message}");
    }
}

#[test]
fn includes_merge_and_the_including_file_wins() {
    let dir = scratch("include");
    write_config(&dir, "base", &format!("{}\nreport: {{toy_grid: false}}\n", tiny(20, 5)));
    let child = write_config(&dir, "child", "include: base.yaml\nname: child\ntasks: [moons]\ntoy:\n  k: 4\n");
    // The same experiment written out flat, with the child's K, and with the base's K (8).
    let flat = |k: usize| format!("name: child\ntasks: [moons]\n{}\nreport: {{toy_grid: false}}\n", tiny(20, 5).replace("k: 8", &format!("k: {k}")));
    let same = write_config(&dir, "flat_k4", &flat(4));
    let base_k = write_config(&dir, "flat_k8", &flat(8));
    // The dry run prints each run's stage keys (after a first line naming the file).
    let plan = |config: &Path| {
        let output = eda(&["run", config.to_str().unwrap(), "--dry-run", "--out", dir.join("out").to_str().unwrap()]);
        assert!(output.status.success(), "{}", stderr(&output));
        stderr(&output).lines().skip(1).collect::<Vec<_>>().join("\n")
    };
    let merged = plan(&child);
    assert!(merged.starts_with("moons-seed0: behavior "), "{merged}");
    assert_eq!(merged, plan(&same), "the merged file differs from its flat equivalent");
    assert_ne!(merged, plan(&base_k), "the including file's `k` did not win");
}

#[test]
fn a_run_trains_on_a_dataset_file_made_by_eda_data_and_refuses_one_for_another_task() {
    let dir = scratch("dataset");
    let file = dir.join("moons.parquet");
    let made = eda(&["data", "toy", "--task", "moons", "--size", "4000", "--seed", "3", "--out", file.to_str().unwrap()]);
    assert!(made.status.success(), "{}", stderr(&made));
    let inspected = eda(&["data", "inspect", file.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&inspected.stdout);
    assert!(text.contains("environment toy/moons") && text.contains("4000 transitions"), "{text}");

    let body = format!("name: from-file\ntasks: [moons]\n{}\n  dataset: moons.parquet\nreport: {{toy_grid: false}}\n", tiny(30, 10).trim_end());
    let config = write_config(&dir, "from_file", &body);
    let output = run(&config, &dir, "out");
    assert!(output.status.success(), "{}", stderr(&output));

    let wrong = write_config(&dir, "wrong_task", &body.replace("tasks: [moons]", "tasks: [rings]"));
    let output = run(&wrong, &dir, "wrong");
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert!(message.contains("the dataset is for `toy/moons`"), "{message}");
}

fn counts(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("stage_counts.json")).unwrap()).unwrap()
}

#[test]
fn a_beta_sweep_trains_the_behavior_model_once_and_a_rerun_reuses_everything() {
    let dir = scratch("sweep");
    let body = format!("name: sweep\ntasks: [moons]\n{}\nsweep:\n  align.beta: [0.1, 0.3, 1.0]\nreport: {{ablation: align.beta}}\n", tiny(60, 20));
    let config = write_config(&dir, "sweep", &body);
    let first = run(&config, &dir, "out");
    assert!(first.status.success(), "{}", stderr(&first));
    let c = counts(&dir.join("out"));
    println!("first run: {c}");
    assert_eq!(c["stages"]["behavior"], serde_json::json!([1, 0]));
    assert_eq!(c["stages"]["align"], serde_json::json!([3, 0]));
    assert_eq!(c["stages"]["samples"], serde_json::json!([4, 0]));
    let table = std::fs::read_to_string(dir.join("out/report/table.md")).unwrap();
    assert_eq!(table.matches("| moons |").count(), 3);
    for figure in ["ablation_align_beta.png", "ablation_align_beta.svg", "training_curves.png", "metrics.parquet", "summary.csv"] {
        assert!(dir.join("out/report").join(figure).exists(), "{figure}");
    }

    let start = Instant::now();
    let second = run(&config, &dir, "out");
    assert!(second.status.success());
    let c = counts(&dir.join("out"));
    println!("rerun in {:.1?}: {c}", start.elapsed());
    for stage in ["behavior", "align", "samples", "metrics"] {
        assert_eq!(c["stages"][stage][0], 0, "{stage} recomputed on a rerun");
    }
    assert_eq!(std::fs::read_to_string(dir.join("out/report/table.md")).unwrap(), table);
}

/// With `report.commit_records`, each finished run's record is committed beside the report, and
/// a later sitting with another run folder and an empty cache takes it from there: a seed run
/// alone is not run again, the report of all seeds is the same whichever sitting computed each
/// run, and a record of another config is not taken.
#[test]
fn committed_toy_records_stand_in_for_their_runs_in_a_later_sitting() {
    let dir = scratch("committed");
    let body = |align: usize| format!("name: committed\ntasks: [moons]\nseeds: [0, 1]\n{}\nreport: {{toy_grid: true, commit_records: true}}\n", tiny(60, align));
    let config = write_config(&dir, "committed", &body(20));
    let results = dir.join("results");
    let sitting = |out: &str, seeds: &[&str]| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_eda"));
        command.arg("run").arg(&config).arg("--out").arg(dir.join(out)).arg("--results").arg(&results).args(["--workers", "1"]);
        for seed in seeds {
            command.args(["--seed", seed]);
        }
        let output = command.output().unwrap();
        assert!(output.status.success(), "{out}: {}", stderr(&output));
        counts(&dir.join(out))["stages"].clone()
    };
    let committed = || std::fs::read_dir(results.join("runs")).map_or(0, |d| d.count());
    let report = |file: &str| std::fs::read(results.join(file)).unwrap();

    let first = sitting("first", &["0"]);
    assert_eq!(first["align"], serde_json::json!([1, 0]));
    assert_eq!(committed(), 1);
    let grid = report("toy_grid.png");

    // Both seeds, without the first sitting's cache: only seed 1 is computed.
    let second = sitting("second", &[]);
    for (stage, computed) in [("behavior", 1), ("align", 1), ("samples", 2), ("metrics", 1)] {
        assert_eq!(second[stage], serde_json::json!([computed, 0]), "{stage}");
    }
    assert_eq!(committed(), 2);
    assert!(report("toy_grid.png") == grid, "the grid (seed 0's panels) drawn from seed 0's committed record differs from the one drawn when it was computed");
    let (table, summary) = (report("table.md"), report("summary.csv"));
    assert_eq!(String::from_utf8_lossy(&summary).lines().count(), 3, "a header and both seeds");

    // A third sitting computes nothing and writes the same report; `eda report` reads its folder.
    let third = sitting("third", &[]);
    for stage in ["behavior", "align", "samples", "metrics"] {
        assert_eq!(third[stage], serde_json::json!([0, 0]), "{stage}");
    }
    assert!(report("table.md") == table && report("summary.csv") == summary && report("toy_grid.png") == grid);
    std::fs::remove_file(results.join("summary.csv")).unwrap();
    let again = eda(&["report", dir.join("third").to_str().unwrap()]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(report("summary.csv") == summary);

    // Another alignment length: seed 0's record is stale and its run is computed again.
    std::fs::write(&config, body(30)).unwrap();
    let fourth = sitting("fourth", &["0"]);
    assert_eq!(fourth["align"], serde_json::json!([1, 0]));
    assert_eq!(committed(), 2);
}

/// The cache's files (none before the run made its cache).
fn cache_files(out: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(out.join("cache")).map(|d| d.flatten().map(|e| e.path()).collect()).unwrap_or_default()
}

/// The first cache file whose name is `prefix`, anything, `suffix`.
fn find_file(out: &Path, prefix: &str, suffix: &str) -> Option<PathBuf> {
    cache_files(out).into_iter().find(|path| {
        let name = path.file_name().unwrap().to_string_lossy();
        name.starts_with(prefix) && name.ends_with(suffix)
    })
}

fn has_file(out: &Path, prefix: &str, suffix: &str) -> bool {
    find_file(out, prefix, suffix).is_some()
}

/// A finished stage leaves `<stage>-<key>.json`; a stage in progress its in-stage state
/// `<stage>-<key>.partial` (beside `.curve.partial` and `.seconds.partial`, which come first).
fn finished(out: &Path, stage: &str) -> bool {
    has_file(out, stage, ".json")
}

fn in_progress(out: &Path, stage: &str) -> bool {
    cache_files(out).iter().any(|path| {
        let name = path.file_name().unwrap().to_string_lossy();
        name.strip_prefix(stage).and_then(|n| n.strip_suffix(".partial")).is_some_and(|key| !key.contains('.'))
    })
}

/// A `.seconds` or `.seconds.partial` file's wall time.
fn read_seconds(path: &Path) -> f64 {
    std::fs::read_to_string(path).unwrap().trim().parse().unwrap()
}

/// Starts `eda run` and kills it (SIGKILL) as soon as `stage` has saved in-stage state.
fn kill_during(config: &Path, out: &Path, stage: &str) {
    let mut child = run_command(config, out).stderr(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    while !in_progress(out, stage) {
        assert!(start.elapsed() < Duration::from_secs(120), "{stage} never saved its state");
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn a_killed_run_resumes_and_ends_with_the_metrics_of_an_uninterrupted_one() {
    let dir = scratch("resume");
    let body = format!("name: resume\ntasks: [8gaussians]\n{}\nreport: {{toy_grid: false}}\n", tiny(1500, 1000));
    let config = write_config(&dir, "resume", &body);
    let whole = run(&config, &dir, "whole");
    assert!(whole.status.success(), "{}", stderr(&whole));
    let expected = std::fs::read_to_string(dir.join("whole/report/summary.csv")).unwrap();

    // Killed during behavior pretraining, then during alignment; each rerun continues from the
    // last in-stage state.
    let out = dir.join("killed");
    kill_during(&config, &out, "behavior-");
    assert!(!finished(&out, "behavior-"), "the first kill came after pretraining");
    kill_during(&config, &out, "aligned-");
    assert!(finished(&out, "behavior-") && !finished(&out, "aligned-"), "the second kill missed alignment");
    // The killed attempt's wall time is kept, and the stage's `.seconds` adds the rerun's to it;
    // it is set to a known value, so that the sum can be checked against the rerun's wall time.
    let partial = find_file(&out, "aligned-", ".seconds.partial").expect("the killed alignment's wall time so far");
    assert!(read_seconds(&partial) > 0.0, "{}", partial.display());
    std::fs::write(&partial, "10000.0\n").unwrap();
    let rerun = Instant::now();
    let finish = run(&config, &dir, "killed");
    let rerun = rerun.elapsed().as_secs_f64();
    assert!(finish.status.success(), "{}", stderr(&finish));
    let log = stderr(&finish);
    assert!(log.contains("behavior: cached"), "{log}");
    assert!(!in_progress(&out, "aligned-") && !has_file(&out, "aligned-", ".partial"), "a state file outlived its stage");
    let seconds = read_seconds(Path::new(&partial.to_string_lossy().replace(".seconds.partial", ".seconds")));
    assert!(seconds > 10000.0 && seconds < 10000.0 + rerun, "the stage's seconds {seconds}: not the killed attempt's 10000 plus at most the rerun's {rerun}");
    assert_eq!(std::fs::read_to_string(out.join("report/summary.csv")).unwrap(), expected);
}

/// `eda critic`: a run killed after a saved state and rerun ends with the losses and the Q
/// values of an uninterrupted run; a bad field in its YAML names the file and the field.
#[test]
fn a_killed_critic_job_resumes_to_the_uninterrupted_result() {
    use burn::tensor::{Device, Tensor, TensorData};
    use eda_critic::{Critic, Iql};

    let dir = scratch("critic");
    let data = dir.join("moons.parquet");
    assert!(eda(&["data", "toy", "--task", "moons", "--size", "4000", "--out", data.to_str().unwrap()]).status.success());
    let config = dir.join("critic.yaml");
    std::fs::write(&config, "hidden: [32, 32]\niql: {steps: 3000, batch_size: 64, learning_rate: 0.001}\ncheckpoint_every: 100\nlog_every: 100\n").unwrap();
    let critic = |out: &Path| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_eda"));
        command.args(["critic", data.to_str().unwrap(), "--config", config.to_str().unwrap(), "--seed", "3", "--out", out.to_str().unwrap()]);
        command
    };
    let whole = dir.join("whole");
    let output = critic(&whole).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));

    let killed = dir.join("killed");
    let mut child = critic(&killed).stderr(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    while !killed.join("critic.partial").exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "the critic never saved its state");
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(!killed.join("critic.ckpt").exists(), "killed before the end");
    let output = critic(&killed).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(!killed.join("critic.partial").exists());
    let losses = |out: &Path| std::fs::read_to_string(out.join("losses.csv")).unwrap();
    assert_eq!(losses(&killed), losses(&whole));
    assert_eq!(losses(&whole).lines().count(), 31);

    let device = Device::flex();
    let q = |out: &Path| {
        let iql: Iql = eda_models::checkpoint::load(&out.join("critic.ckpt"), &device).unwrap();
        let states = Tensor::<2>::zeros([5, 1], &device);
        let actions = Tensor::<2>::from_data(TensorData::new(vec![-1.0f32, 0.5, 0.0, 0.0, 1.0, -0.5, 2.0, 0.3, 0.2, 0.2], [5, 2]), &device);
        iql.q(states, actions).into_data().iter::<f32>().collect::<Vec<f32>>()
    };
    assert!(q(&killed) == q(&whole), "resumed critic differs");

    std::fs::write(&config, "iql: {discount: 1.0}\n").unwrap();
    let output = critic(&dir.join("bad")).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("critic.yaml: iql.discount: must lie in [0, 1)"), "{}", stderr(&output));
    assert!(!dir.join("bad").exists(), "nothing is written for a bad config");
}

/// `eda sac` killed with SIGKILL at a random moment after its first saved state, then rerun:
/// the final agent, snapshots and replay data equal those of an uninterrupted run.
#[test]
fn a_killed_sac_run_resumes_to_the_uninterrupted_result() {
    use burn::tensor::{Device, Tensor, TensorData};
    use eda_envs::SacAgent;
    use rand::{Rng, SeedableRng};

    let dir = scratch("sac");
    let config = dir.join("sac.yaml");
    std::fs::write(&config, "hidden: [32, 32]\nbatch_size: 64\nwarmup_steps: 400\ntotal_steps: 3000\neval_every: 1000\neval_episodes: 2\ncheckpoint_every: 200\n").unwrap();
    let sac = |out: &Path| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_eda"));
        command.args(["sac", "--env", "hopper", "--config", config.to_str().unwrap(), "--seed", "2", "--out", out.to_str().unwrap()]);
        command
    };
    let whole = dir.join("whole");
    let output = sac(&whole).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));

    let killed = dir.join("killed");
    let mut child = sac(&killed).stderr(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    while !killed.join("state.train").exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "SAC never saved its state");
        std::thread::sleep(Duration::from_millis(2));
    }
    let delay = rand_chacha::ChaCha8Rng::seed_from_u64(std::process::id() as u64).random_range(0..400);
    std::thread::sleep(Duration::from_millis(delay));
    let _ = child.kill();
    let _ = child.wait();
    assert!(!killed.join("agent.ckpt").exists(), "killed {delay} ms after the first save, before the end");
    let output = sac(&killed).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));

    let manifest = |out: &Path| std::fs::read_to_string(out.join("snapshots/manifest.json")).unwrap();
    assert_eq!(manifest(&killed), manifest(&whole), "killed {delay} ms after the first save");
    let device = Device::flex();
    let policy_output = |out: &Path| {
        let agent: SacAgent = eda_models::checkpoint::load(&out.join("agent.ckpt"), &device).unwrap();
        let states = Tensor::<2>::from_data(TensorData::new((0..33).map(|i| (i as f32 * 0.21).cos()).collect::<Vec<f32>>(), [3, 11]), &device);
        (agent.policy().mean_action(states).into_data().iter::<f32>().collect::<Vec<f32>>(), agent.alpha())
    };
    assert!(policy_output(&killed) == policy_output(&whole), "the resumed agent differs (killed {delay} ms after the first save)");
    let replay = |out: &Path| eda_data::Transitions::read_parquet(&out.join("replay.parquet")).unwrap();
    assert_eq!(replay(&killed), replay(&whole));

    std::fs::write(&config, "hidden: [32, 32]\nbatch: 64\n").unwrap();
    let output = sac(&dir.join("bad")).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("sac.yaml: batch: unknown field `batch`"), "{}", stderr(&output));
}

/// The same config and seed twice: every cached artifact (checkpoints, samples, metrics,
/// curves) and the report's summary and metrics table are byte for byte the same.
#[test]
fn the_same_config_and_seed_give_bit_identical_artifacts() {
    let dir = scratch("determinism");
    let body = format!("name: twice\ntasks: [moons, rings]\n{}\nreport: {{toy_grid: false}}\n", tiny(300, 100));
    let config = write_config(&dir, "twice", &body);
    for out in ["first", "second"] {
        let output = run(&config, &dir, out);
        assert!(output.status.success(), "{}", stderr(&output));
    }
    let files = |out: &str| {
        // Wall times (`.seconds`) are the one thing that differs between two runs; dot-names
        // are temporary files and the folder of the artifacts' locks.
        let mut names: Vec<String> = std::fs::read_dir(dir.join(out).join("cache")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| !n.ends_with(".seconds") && !n.starts_with('.')).collect();
        names.sort();
        names
    };
    let names = files("first");
    assert_eq!(names, files("second"), "the two runs cached different stages");
    assert!(names.iter().any(|n| n.ends_with(".ckpt")) && names.iter().any(|n| n.ends_with(".f32")), "{names:?}");
    let read = |out: &str, path: &str| std::fs::read(dir.join(out).join(path)).unwrap();
    for name in &names {
        assert!(read("first", &format!("cache/{name}")) == read("second", &format!("cache/{name}")), "{name} differs between two runs");
    }
    for report in ["report/summary.csv", "report/metrics.parquet"] {
        assert!(read("first", report) == read("second", report), "{report} differs between two runs");
    }
    println!("{} cached artifacts and the report identical across two runs", names.len());
}
