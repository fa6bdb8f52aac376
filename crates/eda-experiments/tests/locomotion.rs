//! The locomotion pipeline end to end on a tiny budget (a 2000-step SAC run for the snapshots,
//! a few hundred training steps per stage, two-episode evaluations): the dataset stage gives
//! the same bytes as `eda data generate`, a K sweep shares everything that does not depend on
//! K, every method is evaluated with scores that match their returns, a rerun computes
//! nothing and writes the same records, `eda report` rewrites the same table, a bad field
//! is named, and rows computed in earlier sittings are taken from their committed records.
#![cfg(feature = "mujoco")]

use std::path::Path;
use std::process::Output;

use burn::tensor::Device;
use eda_envs::{train_sac, LocomotionTask, SacConfig};
use eda_experiments::locomotion_config::Method;
use eda_experiments::locomotion_runner::LocomotionRecord;

mod common;
use common::{eda, scratch};

fn check(output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(output.status.success(), "{stderr}");
    stderr
}

fn cache_files(out: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(out.join("cache")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

fn count(names: &[String], prefix: &str, ext: &str) -> usize {
    names.iter().filter(|n| n.starts_with(&format!("{prefix}-")) && n.ends_with(ext)).count()
}

const CONFIG: &str = r#"
name: tiny-locomotion
datasets: [hopper-medium]
seeds: [3]
locomotion:
  snapshot_root: snapshots
  dataset_size: 3000
  net: {action_width: 16, state_width: 16, hidden: 64, blocks: 1, expansion: 2}
  pretrain: {steps: 150, batch_size: 64}
  hidden: [32, 32]
  critic: {steps: 200, batch_size: 64}
  awr: {steps: 100, batch_size: 64}
  alignment_fraction: 0.05
  align: {steps: 30, batch_states: 16, beta: 1.0}
  qgpo: {steps: 30, batch_states: 16}
  diffusion_ql: {steps: 30, batch_size: 64}
  sampler: {steps: 6}
  episodes: 2
dataset_overrides:
  hopper-medium: {align: {beta: 0.2}}
  walker2d-medium: {align: {beta: 0.5}}
sweep:
  k: [2, 4]
ablation: k
"#;

#[test]
fn a_tiny_locomotion_experiment_runs_caches_and_reports() {
    let dir = scratch("pipeline");
    let sac = SacConfig { hidden: vec![32, 32], batch_size: 64, warmup_steps: 400, total_steps: 2000, eval_every: 500, eval_episodes: 2, checkpoint_every: 1000, ..SacConfig::default() };
    let snapshots = dir.join("snapshots").join("hopper");
    train_sac(LocomotionTask::Hopper, &sac, 5, &snapshots, &Device::flex().autodiff(), |_, _| {}, |_| {}).unwrap();

    let config = dir.join("tiny.yaml");
    std::fs::write(&config, CONFIG).unwrap();
    let out = dir.join("out");
    let run = |out: &Path| {
        let (report, cache) = (out.join("report"), out.join("cache"));
        eda(&["run", config.to_str().unwrap(), "--out", out.to_str().unwrap(), "--results", report.to_str().unwrap(), "--cache", cache.to_str().unwrap(), "--workers", "2"])
    };
    check(&run(&out));

    // The dataset stage is `eda data generate` with the same recipe, size and seed.
    let generated = dir.join("generated.parquet");
    check(&eda(&["data", "generate", "hopper-medium", "--run", snapshots.to_str().unwrap(), "--size", "3000", "--seed", "0", "--out", generated.to_str().unwrap()]));
    let names = cache_files(&out);
    let dataset = names.iter().find(|n| n.starts_with("dataset-") && n.ends_with(".parquet")).expect("a cached dataset");
    assert_eq!(std::fs::read(out.join("cache").join(dataset)).unwrap(), std::fs::read(&generated).unwrap(), "the pipeline's dataset differs from eda data generate's");

    // K changes the alignment sets, the models fitted on them (aligned BDMs, QGPO's energy)
    // and their evaluations, nothing else.
    let expected = [("dataset", ".parquet", 1), ("behavior", ".ckpt", 1), ("critic", ".ckpt", 1), ("gaussian", ".ckpt", 1), ("gmm", ".ckpt", 1), ("diffusion_bc", ".ckpt", 1), ("awr", ".ckpt", 1), ("alignment_set", ".parquet", 2), ("aligned", ".ckpt", 10), ("qgpo_energy", ".ckpt", 2), ("diffusion_ql", ".ckpt", 1), ("eval", ".json", 19)];
    for (stage, ext, n) in expected {
        assert_eq!(count(&names, stage, ext), n, "{stage}: {names:?}");
    }
    assert!(!names.iter().any(|n| n.ends_with(".partial")), "in-stage states are removed when a stage ends");

    let records: Vec<LocomotionRecord> = ["hopper-medium-seed3-k=2", "hopper-medium-seed3-k=4"]
        .iter()
        .map(|id| serde_json::from_slice(&std::fs::read(out.join("runs").join(id).join("result.json")).unwrap()).unwrap())
        .collect();
    let reference = LocomotionTask::Hopper.reference_returns();
    for record in &records {
        assert_eq!(record.methods.iter().map(|m| m.method).collect::<Vec<_>>(), Method::ALL.to_vec());
        for m in &record.methods {
            assert_eq!(m.scores.len(), 2, "{}: two episodes", m.method);
            for (score, ret) in m.scores.iter().zip(&m.returns) {
                assert!((score - eda_envs::normalized_score(*ret, reference)).abs() < 1e-9, "{}: score {score} for return {ret}", m.method);
            }
        }
        assert!(record.dataset_score.is_finite() && record.dataset_rows == 3000);
        assert_eq!(record.config.align.beta, 0.2, "the dataset's override");
    }
    // Methods that do not depend on K were evaluated once: the same scores in both runs.
    for (a, b) in records[0].methods.iter().zip(&records[1].methods) {
        if a.method.alignment_loss().is_none() && a.method != Method::Qgpo {
            assert_eq!(a.scores, b.scores, "{}", a.method);
        }
    }

    // A rerun computes nothing new and writes the same records; `eda report` the same table.
    let table = std::fs::read_to_string(out.join("report").join("table.md")).unwrap();
    for method in Method::ALL {
        assert!(table.contains(&format!(" {method} |")), "{method} missing from the table:\n{table}");
    }
    let before: Vec<Vec<u8>> = records.iter().map(|r| std::fs::read(out.join("runs").join(&r.id).join("result.json")).unwrap()).collect();
    check(&run(&out));
    assert_eq!(cache_files(&out), names, "the rerun computed new artifacts");
    for (record, bytes) in records.iter().zip(&before) {
        assert_eq!(&std::fs::read(out.join("runs").join(&record.id).join("result.json")).unwrap(), bytes);
    }
    std::fs::remove_file(out.join("report").join("table.md")).unwrap();
    check(&eda(&["report", out.to_str().unwrap()]));
    assert_eq!(std::fs::read_to_string(out.join("report").join("table.md")).unwrap(), table);
    assert!(out.join("report").join("ablation_k.png").exists());
    println!("{table}");

    // The diagnostics in the same cache: shuffled labels train one new aligned model and
    // behavior cloning another (each shared by both perturbations), and the alignment's sizes
    // in random directions move the BDM by exactly as much as the model itself, evaluated
    // apart from it.
    let diagnostic = CONFIG
        .replace("episodes: 2", "episodes: 2\n  methods: [eda-value]\n  shuffled_labels: true")
        .replace("k: [2, 4]", "k: [2]\n  perturbation: [none, alignment-sizes]\n  finetune: [alignment, behavior-cloning]");
    std::fs::write(&config, diagnostic).unwrap();
    check(&run(&out));
    let after = cache_files(&out);
    assert_eq!(count(&after, "aligned", ".ckpt"), count(&names, "aligned", ".ckpt") + 2, "{after:?}");
    assert_eq!(count(&after, "eval", ".json"), count(&names, "eval", ".json") + 4, "{after:?}");
    let move_of = |id: &str| {
        let record: LocomotionRecord = serde_json::from_slice(&std::fs::read(out.join("runs").join(id).join("result.json")).unwrap()).unwrap();
        record.methods[0].parameter_move.expect("an EDA method records its move")
    };
    for finetune in ["alignment", "behavior-cloning"] {
        let moves = ["none", "alignment-sizes"].map(|p| move_of(&format!("hopper-medium-seed3-finetune={finetune}-k=2-perturbation={p}")));
        assert!(moves[0].rms > 0.0, "{finetune} moved nothing: {moves:?}");
        assert!((moves[0].rms - moves[1].rms).abs() < 1e-6 * moves[0].rms && (moves[0].max_abs - moves[1].max_abs).abs() < 1e-6 * moves[0].max_abs, "{moves:?}");
    }

    // The critic-ranking diagnostic, on dataset and on visited states, for best-of-n and for
    // EDA value's own candidates: one row per run and method, and its numbers keep their
    // bounds (a correlation, gains of a mean, a max and a softmax-weighted mean over the same
    // returns). Its rollouts are cached: on dataset states N of best-of-N plays no part, so a
    // best_of sweep measures them once per method; on visited states the episodes differ.
    let ranking = CONFIG
        .replace("episodes: 2", "episodes: 2\n  methods: [best-of-n, eda-value]\n  critic_ranking: {states: 3, horizon: 5}")
        .replace("k: [2, 4]", "k: [2]\n  critic_ranking.visited: [false, true]\n  best_of: [1, 4]");
    std::fs::write(&config, ranking).unwrap();
    check(&run(&out));
    let ranked = cache_files(&out);
    let others = |names: &[String]| names.iter().filter(|n| !n.starts_with("critic_ranking-") && !n.starts_with("eval-")).cloned().collect::<Vec<_>>();
    assert_eq!(others(&ranked), others(&after), "the ranking diagnostic trained or sampled artifacts");
    assert_eq!(count(&ranked, "critic_ranking", ".json"), 2 + 4, "{ranked:?}");
    let csv = std::fs::read_to_string(out.join("report").join("critic_ranking.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let methods: Vec<&str> = rows.iter().map(|row| row[4]).collect();
    assert_eq!(methods, ["best-of-n", "eda-value"].repeat(4), "{csv}");
    for row in &rows {
        let value = |i: usize| row[i].parse::<f64>().unwrap();
        let (spearman, top, best, tilt) = (value(8), value(10), value(11), value(12));
        assert!(value(5) >= 1.0 && value(5) <= 3.0 && value(6) == 5.0, "{csv}");
        assert!(spearman.abs() <= 1.0 + 1e-9 && (0.0..=1.0).contains(&value(9)), "{csv}");
        assert!(best >= -1e-3 && top <= best + 1e-3 && tilt <= best + 1e-3, "{csv}");
    }
    let row = |best_of: usize, visited: bool, method: &str| {
        let id = format!("best_of={best_of}-");
        let visited = format!("visited={visited}");
        rows.iter().find(|r| r[0].contains(&id) && r[0].contains(&visited) && r[4] == method).unwrap_or_else(|| panic!("no row for {id}{visited} {method}: {csv}"))[5..].to_vec()
    };
    for method in ["best-of-n", "eda-value"] {
        assert_eq!(row(1, false, method), row(4, false, method), "{csv}");
    }
    // On dataset states EDA's candidates are its aligned model's, not the set's: another mean
    // return over the same states.
    assert_ne!(row(1, false, "best-of-n")[2], row(1, false, "eda-value")[2], "{csv}");

    // Best-of-n alone, from an empty cache: its record reads the alignment set, so the plan
    // computes the set for it too.
    std::fs::write(&config, CONFIG.replace("episodes: 2", "episodes: 2\n  methods: [best-of-n]").replace("k: [2, 4]", "k: [2]")).unwrap();
    let alone = dir.join("best-of-n-alone");
    check(&run(&alone));
    assert_eq!(count(&cache_files(&alone), "alignment_set", ".parquet"), 1);
}

#[test]
fn a_bad_locomotion_field_is_named_and_nothing_is_written() {
    let dir = scratch("bad");
    for (body, key) in [
        (CONFIG.replace("episodes: 2", "episodes: 0"), "locomotion.episodes"),
        (CONFIG.replace("episodes: 2", "episode: 2"), "locomotion"),
        (CONFIG.replace("k: [2, 4]", "k: [1, 4]"), "sweep.k"),
        (CONFIG.replace("[hopper-medium]", "[hopper-good]"), "datasets"),
        (CONFIG.replace("beta: 0.2", "beta: -1"), "dataset_overrides.hopper-medium.align.beta"),
        (CONFIG.replace("beta: 0.5", "bta: 0.5"), "dataset_overrides.walker2d-medium.align"),
        (CONFIG.replace("{align: {beta: 0.2}}", "{net: {state_dim: 11}}"), "dataset_overrides.hopper-medium.net.state_dim"),
        (CONFIG.replace("pretrain: {steps: 150", "pretrain: {steps: 0"), "locomotion.pretrain.steps"),
        (CONFIG.replace("walker2d-medium: {align", "walker2d-good: {align"), "dataset_overrides"),
        (CONFIG.replace("net: {action_width", "net: {action_dim: 3, action_width"), "locomotion.net.action_dim"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  perturbation: sideways"), "locomotion.perturbation"),
        // Every method by default, and the Gaussian policy has no BDM to move.
        (CONFIG.replace("episodes: 2", "episodes: 2\n  perturbation: {random-signs: 0.001}"), "locomotion.perturbation"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  methods: [best-of-n]\n  perturbation: {random-signs: -1}"), "locomotion.perturbation.random-signs"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  finetune: behavior-cloning"), "locomotion.finetune"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  critic_ranking: {states: 4, horizon: 1001}"), "locomotion.critic_ranking.horizon"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  critic_ranking: {states: 4, visit: true}"), "locomotion.critic_ranking"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  best_of_lean: {dimension: 6}"), "locomotion.best_of_lean.dimension"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  best_of_lean: {dimension: 1, sign: 0.5}"), "locomotion.best_of_lean.sign"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  best_of_lean: {dimen: 1}"), "locomotion.best_of_lean"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  remove_critic_lean: 1"), "locomotion.remove_critic_lean"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  best_of_without_critic: likelihood\n  best_of_lean: {dimension: 1}"), "locomotion.best_of_without_critic"),
        (CONFIG.replace("episodes: 2", "episodes: 2\n  best_of_without_critic: modal"), "locomotion.best_of_without_critic"),
    ] {
        let config = dir.join("bad.yaml");
        std::fs::write(&config, &body).unwrap();
        let out = dir.join("out");
        let output = eda(&["run", config.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{key}: {stderr}");
        assert!(stderr.contains("bad.yaml") && stderr.contains(key), "expected {key} in: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
        assert!(!out.exists(), "{key}: wrote {}", out.display());
    }
}

const ROWS: &str = r#"
name: rows
datasets: [hopper-random, walker2d-random]
seeds: [3]
locomotion:
  dataset_size: 2000
  hidden: [32, 32]
  pretrain: {steps: 60, batch_size: 64}
  methods: [gaussian-bc]
  episodes: 2
"#;

/// A table too long for one sitting, a row at a time: the first sitting computes one row and
/// commits its record beside the report; the second, on a new machine (an empty cache), takes
/// that row from the record and computes only the other; a changed config matches no record.
#[test]
fn rows_of_earlier_sittings_are_taken_from_their_committed_records() {
    let dir = scratch("sittings");
    let config = dir.join("rows.yaml");
    std::fs::write(&config, ROWS).unwrap();
    let report = dir.join("report");
    let run = |sitting: &str, extra: &[&str]| {
        let out = dir.join(sitting);
        let (config, out_text, report, cache) = (config.to_str().unwrap(), out.to_str().unwrap(), report.to_str().unwrap(), out.join("cache"));
        let mut args = vec!["run", config, "--out", out_text, "--results", report, "--cache", cache.to_str().unwrap(), "--workers", "2"];
        args.extend(extra);
        (eda(&args), out)
    };
    let row = |table: &str, dataset: &str| table.lines().find(|l| l.starts_with(&format!("| {dataset} |"))).map(str::to_string);
    let read_table = || std::fs::read_to_string(report.join("table.md")).unwrap();

    let (bad, _) = run("bad", &["--datasets", "hopper-good"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--datasets"), "{}", String::from_utf8_lossy(&bad.stderr));

    let (first, _) = run("one", &["--datasets", "walker2d-random"]);
    check(&first);
    let table = read_table();
    assert!(row(&table, "walker2d-random").is_some() && row(&table, "hopper-random").is_none(), "{table}");
    assert!(table.contains("Not computed yet (1 of 2 runs") && table.contains("hopper-random-seed3"), "{table}");

    let (second, out) = run("two", &[]);
    let log = check(&second);
    assert!(log.contains("1 of 2 runs taken from the committed records"), "{log}");
    assert_eq!(count(&cache_files(&out), "dataset", ".parquet"), 1, "the committed row was computed again");
    let both = read_table();
    assert_eq!(row(&both, "walker2d-random"), row(&table, "walker2d-random"), "{both}");
    assert!(row(&both, "hopper-random").is_some() && !both.contains("Not computed yet"), "{both}");

    std::fs::write(&config, ROWS.replace("steps: 60", "steps: 70")).unwrap();
    let (third, out) = run("three", &[]);
    assert!(!check(&third).contains("taken from the committed records"));
    assert_eq!(count(&cache_files(&out), "gaussian", ".ckpt"), 2);
    let committed: Vec<_> = std::fs::read_dir(report.join("runs")).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(committed.len(), 2, "{committed:?}");
}
