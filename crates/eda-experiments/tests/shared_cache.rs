//! Several `eda run` processes on one cache (issue 27), without Slurm: each artifact is computed
//! at most once among them, the cache they leave equals a single process's byte for byte, and a
//! process killed while it holds an artifact's lock does not block the one waiting for it (the
//! kernel releases the lock; the next holder records who held it and resumes its state), and a
//! SIGTERM saves the stage's state for the rerun that a requeued Slurm task is.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::scratch;

const CONFIG: &str = include_str!("fixtures/tiny-sweep.yaml");

/// `eda run` on `out` with one worker, its log (stderr) in `log`.
fn start(config: &Path, out: &Path, log: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_eda"))
        .arg("run")
        .arg(config)
        .arg("--out")
        .arg(out)
        .arg("--results")
        .arg(out.join("report"))
        .args(["--workers", "1"])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}

fn finish(mut child: Child, log: &Path) {
    let status = child.wait().unwrap();
    assert!(status.success(), "eda run failed: {}", std::fs::read_to_string(log).unwrap_or_default());
}

/// The artifacts a log says its process computed: the stage and run of each computed-stage line.
fn computed(log: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(log).unwrap();
    text.lines()
        .filter(|l| l.contains(": trained in ") || (l.contains("] samples: ") && l.contains(" points in ")) || l.contains("] metrics: measured"))
        // "[run] stage: ... -> <cache>/<stage>-<key>.<ext>": the artifact is the file it names.
        .map(|l| Path::new(l.rsplit(" -> ").next().unwrap()).file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

/// Every artifact of a cache by name (wall times, locks and temporary files aside).
fn artifacts(cache: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(cache)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
        .filter(|(n, p)| !n.starts_with('.') && !n.ends_with(".seconds") && p.is_file())
        .map(|(n, p)| (n, std::fs::read(p).unwrap()))
        .collect()
}

fn assert_same_cache(cache: &Path, reference: &Path) {
    let (a, b) = (artifacts(cache), artifacts(reference));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "other artifacts than the single process's");
    let differing: Vec<&String> = a.iter().filter(|(n, bytes)| b[*n] != **bytes).map(|(n, _)| n).collect();
    assert!(differing.is_empty(), "these artifacts differ from the single process's: {differing:?}");
}

fn wait_for(log: &Path, what: &str, child: &mut Child) {
    let start = Instant::now();
    while !std::fs::read_to_string(log).unwrap_or_default().contains(what) {
        assert!(child.try_wait().unwrap().is_none(), "the process ended before its log said {what:?}");
        assert!(start.elapsed() < Duration::from_secs(120), "no {what:?} in {} after 120 s", log.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn processes_sharing_a_cache_compute_each_artifact_once_and_survive_a_killed_or_stopped_holder() {
    let dir = scratch("shared-cache");
    let config = dir.join("shared.yaml");
    std::fs::write(&config, CONFIG).unwrap();
    let single: PathBuf = dir.join("single");
    finish(start(&config, &single, &dir.join("single.log")), &dir.join("single.log"));
    let expected = computed(&dir.join("single.log"));
    // 2 behavior models, 4 aligned, 6 sample sets, 4 metrics.
    assert_eq!(expected.len(), 16, "the single process computes every artifact: {expected:?}");

    // Three processes started together.
    let shared = dir.join("shared");
    let logs: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("shared-{i}.log"))).collect();
    let children: Vec<Child> = logs.iter().map(|log| start(&config, &shared, log)).collect();
    for (child, log) in children.into_iter().zip(&logs) {
        finish(child, log);
    }
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for log in &logs {
        for artifact in computed(log) {
            *counts.entry(artifact).or_default() += 1;
        }
    }
    let twice: Vec<&String> = counts.iter().filter(|&(_, &n)| n > 1).map(|(a, _)| a).collect();
    assert!(twice.is_empty(), "computed by more than one process: {twice:?}");
    let mut all: Vec<&String> = counts.keys().collect();
    let mut want: Vec<&String> = expected.iter().collect();
    all.sort();
    want.sort();
    assert_eq!(all, want, "together they compute what one process does");
    assert_same_cache(&shared.join("cache"), &single.join("cache"));
    assert_eq!(std::fs::read(shared.join("cache/manifest.json")).unwrap(), std::fs::read(single.join("cache/manifest.json")).unwrap());

    // A holder killed mid-stage: the process waiting for its lock takes over at once.
    let killed = dir.join("killed");
    let (log_1, log_2) = (dir.join("killed-1.log"), dir.join("killed-2.log"));
    let mut holder = start(&config, &killed, &log_1);
    wait_for(&log_1, "behavior: step", &mut holder);
    let mut waiter = start(&config, &killed, &log_2);
    wait_for(&log_2, "waiting for", &mut waiter);
    let holder_pid = holder.id();
    holder.kill().unwrap();
    holder.wait().unwrap();
    let killed_at = Instant::now();
    finish(waiter, &log_2);
    let log = std::fs::read_to_string(&log_2).unwrap();
    assert!(log.contains(&format!("pid={holder_pid} ")) && log.contains("took over"), "the waiter's log names the killed holder: {log}");
    let recovered = std::fs::read_to_string(killed.join("cache/.locks/recovered.log")).unwrap();
    assert!(recovered.contains(&format!("pid={holder_pid} ")), "recovered.log names the killed holder: {recovered}");
    assert!(killed_at.elapsed() < Duration::from_secs(120), "the waiter took {:?} after the kill", killed_at.elapsed());
    assert_same_cache(&killed.join("cache"), &single.join("cache"));

    // SIGTERM (Slurm's time limit, preemption, scancel): the stage saves its state and the
    // process exits; a rerun (a requeued task) continues from it to the same bytes.
    let stopped = dir.join("stopped");
    let (log_1, log_2) = (dir.join("stopped-1.log"), dir.join("stopped-2.log"));
    let mut run = start(&config, &stopped, &log_1);
    wait_for(&log_1, "behavior: step", &mut run);
    let signalled = Instant::now();
    assert!(Command::new("kill").args(["-TERM", &run.id().to_string()]).status().unwrap().success());
    let status = run.wait().unwrap();
    let log = std::fs::read_to_string(&log_1).unwrap();
    assert!(!status.success() && log.contains("stopped on request after step"), "SIGTERM did not stop the stage with its state saved ({status}): {log}");
    assert!(signalled.elapsed() < Duration::from_secs(10), "stopping took {:?}", signalled.elapsed());
    let states = std::fs::read_dir(stopped.join("cache")).unwrap().flatten().filter(|e| e.file_name().to_string_lossy().ends_with(".partial")).count();
    assert!(states > 0, "no in-stage state saved");
    finish(start(&config, &stopped, &log_2), &log_2);
    assert_same_cache(&stopped.join("cache"), &single.join("cache"));
}
