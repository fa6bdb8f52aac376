//! `eda slurm`: an experiment as Slurm job arrays, one per level of its stage graph (issue 27).
//!
//! Slurm schedules; `eda` only splits the work. Array task `i` of a level runs
//! `eda run CONFIG --stage <level> --index i`, the same stage code as a local run, on the cache
//! every node shares (whose locks make each artifact computed once). The levels are chained
//! with `--dependency=afterok:`, so a failed task stops every level after it, and a last job
//! writes the records and the report (`--stage report`). The scripts go to `<out>/slurm/`,
//! with `submit.sh` to submit them again by hand, and `eda slurm status` reads the cache (what
//! is done), the task logs (what failed) and `squeue`/`sacct` where they answer (what runs).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, write_atomic, write_json};
use crate::run_scope::{plan_digest, PlannedLevel};
use crate::ExperimentError;

/// What every job of one submission is asked for.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SlurmResources {
    /// `--partition`, when set.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats, e.g. `2:00:00`), when set.
    pub time: Option<String>,
    /// `--cpus-per-task`: also the task's worker threads and rayon's pool.
    pub cpus_per_task: usize,
    /// `--gpus`, when set (with a Vulkan build and `--device vulkan`).
    pub gpus: Option<String>,
    /// At most this many tasks of one array at once (`--array=...%N`).
    pub max_parallel: Option<usize>,
}

/// The `eda run` every job of a submission calls, without its `--stage` and `--index`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EdaCommand {
    /// The `eda` binary (on the filesystem the nodes share).
    pub program: PathBuf,
    /// The folder the jobs run in (the one `eda slurm` ran in); the other paths are as the
    /// user gave them, relative to it or absolute.
    pub workdir: PathBuf,
    /// The experiment file.
    pub config: PathBuf,
    /// Records (`--out`); the scripts and logs go to its `slurm/` folder.
    pub out: PathBuf,
    /// Report (`--results`).
    pub results: PathBuf,
    /// The shared artifact cache (`--cache`).
    pub cache: PathBuf,
    /// `--device`.
    pub device: String,
    /// `--seed`s replacing the file's.
    pub seeds: Vec<u64>,
}

impl EdaCommand {
    /// The command line of level `stage` (task index from Slurm), shell-quoted.
    fn line(&self, stage: &str, indexed: bool, plan: &str, workers: usize) -> String {
        let mut args: Vec<String> = vec![self.program.display().to_string(), "run".into(), self.config.display().to_string()];
        for (flag, path) in [("--out", &self.out), ("--results", &self.results), ("--cache", &self.cache)] {
            args.extend([flag.to_string(), path.display().to_string()]);
        }
        args.extend(["--device".into(), self.device.clone(), "--workers".into(), workers.to_string()]);
        for seed in &self.seeds {
            args.extend(["--seed".into(), seed.to_string()]);
        }
        args.extend(["--plan".into(), plan.into(), "--stage".into(), stage.into()]);
        let mut line = args.iter().map(|a| quote(a)).collect::<Vec<_>>().join(" ");
        if indexed {
            line += " --index \"$SLURM_ARRAY_TASK_ID\"";
        }
        line
    }
}

/// `arg` as one shell word.
fn quote(arg: &str) -> String {
    if !arg.is_empty() && arg.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c)) {
        arg.into()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// One submitted job: a level's array (or the report job).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SubmittedLevel {
    /// The level (`report` for the last job).
    pub name: String,
    /// Its artifacts (none for the report).
    pub level: Option<PlannedLevel>,
    /// The array indices submitted: the artifacts not yet done at submission.
    pub indices: Vec<usize>,
    /// Its sbatch script.
    pub script: PathBuf,
    /// Its Slurm job name (the same on every submission of this run folder).
    pub job_name: String,
    /// Its job id, once submitted.
    pub job_id: Option<String>,
}

impl SubmittedLevel {
    /// The log of array task `index` (of the report job, for `None`); `out` absolute.
    pub fn log(&self, out: &Path, index: Option<usize>) -> PathBuf {
        let logs = out.join("slurm").join("logs");
        match index {
            Some(i) => logs.join(format!("{}-{i}.log", self.name)),
            None => logs.join(format!("{}.log", self.name)),
        }
    }

    /// `--output`: the log of each array task (`%a`, its index) or of the report job.
    fn log_pattern(&self, out: &Path) -> PathBuf {
        let logs = out.join("slurm").join("logs");
        match self.level {
            Some(_) => logs.join(format!("{}-%a.log", self.name)),
            None => logs.join(format!("{}.log", self.name)),
        }
    }
}

/// What `eda slurm` planned and submitted, in `<out>/slurm/submission.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Submission {
    /// The jobs' command.
    pub command: EdaCommand,
    /// What they ask Slurm for.
    pub resources: SlurmResources,
    /// [`plan_digest`] of the plan: a task refuses to run another plan.
    pub plan: String,
    /// The levels with something to compute, in order, then the report job.
    pub jobs: Vec<SubmittedLevel>,
}

impl Submission {
    /// Plans the jobs of `levels` (only the artifacts not yet done get array indices).
    pub fn plan(levels: &[PlannedLevel], command: EdaCommand, resources: SlurmResources, experiment: &str) -> Self {
        let scripts = command.out.join("slurm");
        let tag = &crate::stage_key("out", &command.out)[..6];
        let mut jobs = Vec::new();
        for (number, level) in levels.iter().enumerate() {
            let indices: Vec<usize> = (0..level.artifacts.len()).filter(|&i| !level.artifacts[i].is_done()).collect();
            if indices.is_empty() {
                continue;
            }
            jobs.push(SubmittedLevel {
                name: level.name.clone(),
                level: Some(level.clone()),
                indices,
                script: scripts.join(format!("{}-{}.sbatch", number + 1, level.name)),
                job_name: format!("{experiment}-{}-{tag}", level.name),
                job_id: None,
            });
        }
        jobs.push(SubmittedLevel {
            name: "report".into(),
            level: None,
            indices: vec![],
            script: scripts.join(format!("{}-report.sbatch", levels.len() + 1)),
            job_name: format!("{experiment}-report-{tag}"),
            job_id: None,
        });
        Self { plan: plan_digest(levels), command, resources, jobs }
    }

    /// The sbatch script of `job`.
    pub fn script(&self, job: &SubmittedLevel) -> String {
        let r = &self.resources;
        let out = &self.command.workdir.join(&self.command.out);
        let mut s = String::from("#!/bin/bash\n");
        let what = match &job.level {
            Some(level) => format!("level `{}`: array task i computes artifact i of {} ({} submitted)", job.name, level.artifacts.len(), job.indices.len()),
            None => "the records and the report, from the complete cache".into(),
        };
        let _ = writeln!(s, "# eda slurm, {}: {what}.", self.command.config.display());
        let _ = writeln!(s, "# Submitted after the previous level with --dependency=afterok (see submit.sh).");
        let _ = writeln!(s, "#SBATCH --job-name={}", job.job_name);
        if job.level.is_some() {
            let throttle = r.max_parallel.map(|n| format!("%{n}")).unwrap_or_default();
            let _ = writeln!(s, "#SBATCH --array={}{throttle}", ranges(&job.indices));
        }
        let _ = writeln!(s, "#SBATCH --output={}", job.log_pattern(out).display());
        let _ = writeln!(s, "#SBATCH --open-mode=append");
        let _ = writeln!(s, "#SBATCH --chdir={}", self.command.workdir.display());
        let _ = writeln!(s, "#SBATCH --cpus-per-task={}", r.cpus_per_task);
        let _ = writeln!(s, "#SBATCH --requeue");
        for (flag, value) in [("partition", &r.partition), ("time", &r.time), ("gpus", &r.gpus)] {
            if let Some(value) = value {
                let _ = writeln!(s, "#SBATCH --{flag}={value}");
            }
        }
        let _ = writeln!(s, "export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{}}}\"", r.cpus_per_task);
        let _ = writeln!(s, "exec {}", self.command.line(&job.name, job.level.is_some(), &self.plan, r.cpus_per_task));
        s
    }

    /// `submit.sh`: the same chain of `sbatch` calls, for submitting the scripts by hand.
    fn submit_script(&self) -> String {
        let mut s = String::from("#!/bin/bash\n# Submits the levels in order, each after the one before has succeeded.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\nprevious=\"\"\n");
        for job in &self.jobs {
            let name = job.script.file_name().expect("a script has a name").to_string_lossy();
            let _ = writeln!(s, "previous=$(sbatch --parsable ${{previous:+--dependency=afterok:${{previous%%;*}}}} {name})\necho \"{}: job ${{previous%%;*}}\"", job.name);
        }
        s
    }

    /// The path of the submission record of run folder `out`.
    pub fn path(out: &Path) -> PathBuf {
        out.join("slurm").join("submission.json")
    }

    /// Writes the scripts, `submit.sh` and the record (before any job is submitted).
    pub fn write(&self) -> Result<(), ExperimentError> {
        for job in &self.jobs {
            write_atomic(&job.script, self.script(job).as_bytes())?;
        }
        let folder = self.command.out.join("slurm");
        write_atomic(&folder.join("submit.sh"), self.submit_script().as_bytes())?;
        std::fs::create_dir_all(folder.join("logs")).map_err(|e| ExperimentError::io(&folder, e))?;
        write_json(&Self::path(&self.command.out), self)
    }

    /// Submits every job in order with `sbatch`, recording each id as it is given.
    pub fn submit(&mut self) -> Result<(), ExperimentError> {
        let mut previous: Option<String> = None;
        for i in 0..self.jobs.len() {
            let mut sbatch = Command::new("sbatch");
            sbatch.arg("--parsable");
            if let Some(id) = &previous {
                sbatch.arg(format!("--dependency=afterok:{id}"));
            }
            let script = self.jobs[i].script.clone();
            let output = sbatch.arg(&script).output().map_err(|e| slurm_error(format!("cannot run sbatch ({e}); on a machine without Slurm, `--dry-run` shows the scripts")))?;
            if !output.status.success() {
                let submitted: Vec<String> = self.jobs.iter().filter_map(|j| j.job_id.clone()).collect();
                return Err(slurm_error(format!(
                    "sbatch {} failed: {}{}",
                    script.display(),
                    String::from_utf8_lossy(&output.stderr).trim(),
                    if submitted.is_empty() { String::new() } else { format!(" (already submitted, to scancel: {})", submitted.join(" ")) }
                )));
            }
            let id = String::from_utf8_lossy(&output.stdout).trim().split(';').next().unwrap_or_default().to_string();
            self.jobs[i].job_id = Some(id.clone());
            write_json(&Self::path(&self.command.out), self)?;
            previous = Some(id);
        }
        Ok(())
    }
}

fn slurm_error(why: String) -> ExperimentError {
    ExperimentError::Stage { stage: "slurm".into(), why }
}

/// Indices as Slurm's `--array` ranges: `0-3,5,7-8`.
fn ranges(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        while i + 1 < indices.len() && indices[i + 1] == indices[i] + 1 {
            i += 1;
        }
        parts.push(if indices[i] == start { start.to_string() } else { format!("{start}-{}", indices[i]) });
        i += 1;
    }
    parts.join(",")
}

/// The state of one artifact (or of the report job).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
enum TaskState {
    Done,
    Running,
    Pending(String),
    Failed(String),
    NotRun,
}

/// What Slurm says about the tasks of the run's jobs, by (job name, array index): `squeue`'s
/// state for queued ones, else `sacct`'s last state (where accounting is on).
fn slurm_states(names: &[&str]) -> BTreeMap<(String, Option<usize>), (String, String)> {
    let mut states = BTreeMap::new();
    let split = |id: &str| id.split_once('_').map(|(_, i)| i.parse::<usize>().ok()).unwrap_or(None);
    let names = names.join(",");
    if let Ok(o) = Command::new("sacct").args(["-n", "-P", "-X", "--name", &names, "-o", "JobName,JobID,State"]).output() {
        for line in String::from_utf8_lossy(&o.stdout).lines().filter(|_| o.status.success()) {
            if let [name, id, state] = line.split('|').collect::<Vec<_>>()[..] {
                states.insert((name.to_string(), split(id)), (state.split(' ').next().unwrap_or(state).to_string(), String::new()));
            }
        }
    }
    if let Ok(o) = Command::new("squeue").args(["-h", "-r", "--name", &names, "-o", "%j|%i|%T|%r"]).output() {
        for line in String::from_utf8_lossy(&o.stdout).lines().filter(|_| o.status.success()) {
            if let [name, id, state, reason] = line.split('|').collect::<Vec<_>>()[..] {
                states.insert((name.to_string(), split(id)), (state.to_string(), reason.to_string()));
            }
        }
    }
    states
}

/// The last line of a log that says something.
fn last_line(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    text.lines().rev().find(|l| !l.trim().is_empty()).map(|l| l.trim().to_string())
}

fn state_of(done: bool, slurm: Option<&(String, String)>, log: &Path) -> TaskState {
    if done {
        return TaskState::Done;
    }
    match slurm.map(|(s, r)| (s.as_str(), r.as_str())) {
        Some(("RUNNING" | "COMPLETING" | "CONFIGURING", _)) => TaskState::Running,
        Some(("PENDING" | "REQUEUED" | "SUSPENDED", reason)) => TaskState::Pending(reason.into()),
        Some(("CANCELLED", _)) if !log.exists() => TaskState::NotRun,
        Some((state, _)) if state != "COMPLETED" => TaskState::Failed(format!("{state}; log {}: {}", log.display(), last_line(log).unwrap_or_default())),
        // Ended without publishing its artifact, or never ran.
        _ if log.exists() => TaskState::Failed(format!("log {}: {}", log.display(), last_line(log).unwrap_or_default())),
        _ => TaskState::NotRun,
    }
}

/// `eda slurm status`: per level, how many artifacts are done, running, pending, failed or not
/// run, and each failed one with its log.
pub fn status(out: &Path) -> Result<String, ExperimentError> {
    let path = Submission::path(out);
    if !path.exists() {
        return Err(ExperimentError::io(&path, "no submission here (`eda slurm CONFIG --out <this folder>` first)"));
    }
    let submission: Submission = read_json(&path)?;
    let names: Vec<&str> = submission.jobs.iter().map(|j| j.job_name.as_str()).collect();
    let slurm = slurm_states(&names);
    let workdir = &submission.command.workdir;
    let out = &workdir.join(&submission.command.out);
    let mut text = format!("{} (plan {}), cache {}\n", submission.command.config.display(), submission.plan, submission.command.cache.display());
    for job in &submission.jobs {
        let id = job.job_id.as_deref().unwrap_or("not submitted");
        let tasks: Vec<(String, TaskState)> = match &job.level {
            Some(level) => level
                .artifacts
                .iter()
                .enumerate()
                .map(|(i, a)| (format!("{} (index {i}, run {})", a.label, a.run), state_of(workdir.join(&a.done).exists(), slurm.get(&(job.job_name.clone(), Some(i))), &job.log(out, Some(i)))))
                .collect(),
            None => {
                let log = job.log(out, None);
                let done = last_line(&log).is_some_and(|l| l.starts_with("done in"));
                vec![("report".into(), state_of(done, slurm.get(&(job.job_name.clone(), None)), &log))]
            }
        };
        let count = |f: fn(&TaskState) -> bool| tasks.iter().filter(|(_, s)| f(s)).count();
        let _ = writeln!(
            text,
            "{:<16} job {id:<12} {} done, {} running, {} pending, {} failed, {} not run",
            job.name,
            count(|s| *s == TaskState::Done),
            count(|s| *s == TaskState::Running),
            count(|s| matches!(s, TaskState::Pending(_))),
            count(|s| matches!(s, TaskState::Failed(_))),
            count(|s| *s == TaskState::NotRun),
        );
        for (what, state) in &tasks {
            match state {
                TaskState::Failed(why) => {
                    let _ = writeln!(text, "  failed: {what}: {why}");
                }
                TaskState::Pending(reason) if reason.contains("DependencyNeverSatisfied") => {
                    let _ = writeln!(text, "  blocked: {what}: a level before it failed (scancel the job)");
                }
                _ => {}
            }
        }
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_cover_exactly_the_indices() {
        assert_eq!(ranges(&[0, 1, 2, 3, 5, 7, 8]), "0-3,5,7-8");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(ranges(&[]), "");
        assert_eq!(quote("a b'c"), r"'a b'\''c'");
        assert_eq!(quote("runs/x-1/cache"), "runs/x-1/cache");
    }
}
