//! The D4RL HDF5 importer: top-level `observations`, `actions`, `rewards`, `terminals`,
//! `timeouts` (and `next_observations` when present).
//!
//! Without `next_observations` the pairs are built the way D4RL's `qlearning_dataset` does:
//! step `i` is paired with observation `i + 1`; a step flagged as a timeout is dropped (its
//! successor starts the next episode) and ends the episode; terminal steps are kept, with
//! `terminal = true`; the file's last step is dropped (it has no successor). Here the kept step
//! before a dropped timeout carries `timeout = true`, so episode ends stay visible.
//! With `next_observations`, every row is kept as it is.

use std::path::Path;

use crate::hdf5_read::{flags, floats, malformed, open, rows_of};
use crate::{DataError, TransitionColumns, Transitions, TransitionsMeta};

/// Imports a D4RL file; `environment` and `source` go into the metadata.
pub fn import_d4rl(file: &Path, environment: &str, source: &str) -> Result<Transitions, DataError> {
    let h5 = open(file)?;
    let (rewards, shape) = floats(file, &h5, "rewards")?;
    let n = shape.first().copied().unwrap_or(0);
    if rows_of(file, "rewards", &shape, n)? != 1 || rewards.len() != n {
        return Err(malformed(file, "rewards", format!("shape {shape:?}, expected one value per step")));
    }
    if n < 2 {
        return Err(malformed(file, "rewards", format!("{n} steps, need at least 2")));
    }
    let (observations, shape) = floats(file, &h5, "observations")?;
    let s = rows_of(file, "observations", &shape, n)?;
    let (actions, shape) = floats(file, &h5, "actions")?;
    let a = rows_of(file, "actions", &shape, n)?;
    let terminals = flags(file, &h5, "terminals")?;
    rows_of(file, "terminals", &[terminals.len()], n)?;
    let timeouts = flags(file, &h5, "timeouts")?;
    rows_of(file, "timeouts", &[timeouts.len()], n)?;
    let next = if h5.link_exists("next_observations") {
        let (next, shape) = floats(file, &h5, "next_observations")?;
        if rows_of(file, "next_observations", &shape, n)? != s {
            return Err(malformed(file, "next_observations", format!("width {}, observations have {s}", shape.get(1).copied().unwrap_or(1))));
        }
        Some(next)
    } else {
        None
    };
    let meta = TransitionsMeta { environment: environment.into(), source: source.into(), seed: 0, observation_dim: s, action_dim: a };
    let mut c = TransitionColumns::default();
    let mut episode = 0u64;
    let row = |values: &[f32], i: usize, w: usize| values[i * w..(i + 1) * w].to_vec();
    match next {
        Some(next) => {
            for i in 0..n {
                c.observations.extend(row(&observations, i, s));
                c.next_observations.extend(row(&next, i, s));
                c.actions.extend(row(&actions, i, a));
                c.rewards.push(rewards[i]);
                c.terminals.push(terminals[i]);
                c.timeouts.push(timeouts[i]);
                c.episode_ids.push(episode);
                if terminals[i] || timeouts[i] {
                    episode += 1;
                }
            }
        }
        None => {
            for i in 0..n - 1 {
                if timeouts[i] {
                    // qlearning_dataset skips the final step of a timed-out episode.
                    if let Some(last) = c.timeouts.last_mut().filter(|_| c.episode_ids.last() == Some(&episode)) {
                        *last = true;
                    }
                    episode += 1;
                    continue;
                }
                c.observations.extend(row(&observations, i, s));
                c.next_observations.extend(row(&observations, i + 1, s));
                c.actions.extend(row(&actions, i, a));
                c.rewards.push(rewards[i]);
                c.terminals.push(terminals[i]);
                c.timeouts.push(false);
                c.episode_ids.push(episode);
                if terminals[i] {
                    episode += 1;
                }
            }
        }
    }
    Transitions::new(meta, c, &file.display().to_string())
}
