//! The Minari HDF5 importer: one group per episode (`episode_0`, `episode_1`, ...) holding
//! `observations` of length T + 1, `actions`, `rewards`, `terminations` and `truncations` of
//! length T. Step `t` pairs observation `t` with observation `t + 1`; every step is kept.

use std::path::Path;

use crate::hdf5_read::{flags, floats, malformed, open, rows_of};
use crate::{DataError, TransitionColumns, Transitions, TransitionsMeta};

/// Imports a Minari file; `environment` and `source` go into the metadata.
pub fn import_minari(file: &Path, environment: &str, source: &str) -> Result<Transitions, DataError> {
    let h5 = open(file)?;
    let mut names: Vec<(u64, String)> = h5
        .member_names()
        .map_err(|e| malformed(file, "/", e.to_string()))?
        .into_iter()
        .filter_map(|name| name.strip_prefix("episode_").and_then(|i| i.parse().ok()).map(|i| (i, name.clone())))
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(malformed(file, "/", "no episode_<n> groups"));
    }
    let mut c = TransitionColumns::default();
    let mut dims: Option<(usize, usize)> = None;
    for (id, name) in &names {
        let group = h5.group(name).map_err(|e| malformed(file, name, e.to_string()))?;
        let key = |k: &str| format!("{name}/{k}");
        let (rewards, shape) = floats(file, &group, "rewards").map_err(|e| rekey(e, &key("rewards")))?;
        let t = *shape.first().ok_or_else(|| malformed(file, &key("rewards"), "scalar, expected [T]"))?;
        if t == 0 {
            return Err(malformed(file, &key("rewards"), "an episode without steps"));
        }
        let (observations, shape) = floats(file, &group, "observations").map_err(|e| rekey(e, &key("observations")))?;
        let s = rows_of(file, &key("observations"), &shape, t + 1)?;
        let (actions, shape) = floats(file, &group, "actions").map_err(|e| rekey(e, &key("actions")))?;
        let a = rows_of(file, &key("actions"), &shape, t)?;
        let terminations = flags(file, &group, "terminations").map_err(|e| rekey(e, &key("terminations")))?;
        rows_of(file, &key("terminations"), &[terminations.len()], t)?;
        let truncations = flags(file, &group, "truncations").map_err(|e| rekey(e, &key("truncations")))?;
        rows_of(file, &key("truncations"), &[truncations.len()], t)?;
        match dims {
            Some(d) if d != (s, a) => return Err(malformed(file, name, format!("|S| = {s}, |A| = {a}; earlier episodes have {d:?}"))),
            _ => dims = Some((s, a)),
        }
        c.observations.extend_from_slice(&observations[..t * s]);
        c.next_observations.extend_from_slice(&observations[s..]);
        c.actions.extend_from_slice(&actions);
        c.rewards.extend_from_slice(&rewards);
        c.terminals.extend(terminations);
        c.timeouts.extend(truncations);
        c.episode_ids.extend(std::iter::repeat_n(*id, t));
    }
    let (s, a) = dims.expect("at least one episode");
    let meta = TransitionsMeta { environment: environment.into(), source: source.into(), seed: 0, observation_dim: s, action_dim: a };
    Transitions::new(meta, c, &file.display().to_string())
}

/// The group readers name keys relative to the group; put the group in front.
fn rekey(error: DataError, key: &str) -> DataError {
    match error {
        DataError::Malformed { origin, why, .. } => DataError::Malformed { origin, column: key.into(), why },
        other => other,
    }
}
