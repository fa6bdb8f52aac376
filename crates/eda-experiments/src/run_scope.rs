//! Which part of an experiment one `eda run` computes, and the stage graph as a plan of levels
//! (issue 27). A local run computes every level, then the records and the report. A Slurm
//! array task computes one artifact of one level (`--stage <level> --index <i>`), and the
//! report job only reads (`--stage report`). All three go through the same stage code, so
//! they leave the same artifacts.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::ExperimentError;

/// Which part of an experiment this process computes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunScope {
    /// Every level, then the records and the report: a local run.
    All,
    /// The missing artifacts of one level: all of them, or only the one at `index`.
    Level {
        /// The level's name (see [`PlannedLevel::name`]).
        name: String,
        /// One artifact of the level (a Slurm array task's index), or all of them.
        index: Option<usize>,
    },
    /// The records and the report, from a cache in which every level is complete.
    Report,
}

impl RunScope {
    /// The scope of `--stage` and `--index`.
    pub fn from_args(stage: Option<&str>, index: Option<usize>) -> Result<Self, String> {
        match (stage, index) {
            (None, None) => Ok(Self::All),
            (None, Some(_)) => Err("--index needs --stage (the level it indexes)".into()),
            (Some("report"), Some(_)) => Err("--stage report is one job: it takes no --index".into()),
            (Some("report"), None) => Ok(Self::Report),
            (Some(name), index) => Ok(Self::Level { name: name.into(), index }),
        }
    }

    /// The items of level `name` this scope computes (`items` are the level's artifacts).
    pub(crate) fn pick<'a, T>(&self, name: &str, items: &'a [T]) -> Result<&'a [T], ExperimentError> {
        match self {
            Self::All => Ok(items),
            Self::Report => Ok(&[]),
            Self::Level { name: wanted, .. } if wanted != name => Ok(&[]),
            Self::Level { index: None, .. } => Ok(items),
            Self::Level { index: Some(i), .. } if *i < items.len() => Ok(&items[*i..*i + 1]),
            Self::Level { index: Some(i), .. } => Err(scope_error("--index", format!("level {name} has {} artifacts (0..={}), no index {i}", items.len(), items.len() as isize - 1))),
        }
    }

    /// Checks that a level-scoped run names one of `levels`.
    pub(crate) fn check(&self, levels: &[PlannedLevel]) -> Result<(), ExperimentError> {
        match self {
            Self::Level { name, .. } if !levels.iter().any(|l| &l.name == name) => {
                let names: Vec<&str> = levels.iter().map(|l| l.name.as_str()).collect();
                Err(scope_error("--stage", format!("no level `{name}` in this experiment; its levels are {} and report", names.join(", "))))
            }
            _ => Ok(()),
        }
    }
}

fn scope_error(flag: &str, why: String) -> ExperimentError {
    ExperimentError::Config { file: "eda run".into(), key: flag.into(), why }
}

/// One level of an experiment's stage graph: every artifact of a level reads only artifacts of
/// earlier levels, so they can all be computed at once (one Slurm job array).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedLevel {
    /// The level's name, what `--stage` takes.
    pub name: String,
    /// Its distinct artifacts, in the order `--index` counts them.
    pub artifacts: Vec<PlannedArtifact>,
}

/// One artifact of a level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedArtifact {
    /// `<stage>-<key>`, as it is named in the cache.
    pub label: String,
    /// The first run that needs it.
    pub run: String,
    /// The file whose presence marks it as done (its stage publishes it last).
    pub done: PathBuf,
}

impl PlannedArtifact {
    /// Done now?
    pub fn is_done(&self) -> bool {
        self.done.exists()
    }
}

/// A digest of the plan (every level's artifact labels): a task refuses to run when the
/// experiment it re-reads no longer has the plan it was submitted with.
pub fn plan_digest(levels: &[PlannedLevel]) -> String {
    let labels: Vec<(&str, Vec<&str>)> = levels.iter().map(|l| (l.name.as_str(), l.artifacts.iter().map(|a| a.label.as_str()).collect())).collect();
    crate::stage_key("plan", &labels)
}

/// Errors unless every artifact of every level is done (what the report needs).
pub(crate) fn check_complete(levels: &[PlannedLevel]) -> Result<(), ExperimentError> {
    let missing: Vec<(&str, &PlannedArtifact)> = levels.iter().flat_map(|l| l.artifacts.iter().filter(|a| !a.is_done()).map(move |a| (l.name.as_str(), a))).collect();
    match missing.first() {
        None => Ok(()),
        Some((level, first)) => Err(ExperimentError::Stage {
            stage: "report".into(),
            why: format!("{} artifacts are not in the cache; the first is {} of level {level} ({}), needed by {}", missing.len(), first.label, first.done.display(), first.run),
        }),
    }
}
