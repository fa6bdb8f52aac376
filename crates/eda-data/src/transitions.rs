//! A columnar set of transitions backed by Arrow arrays, with Parquet read/write.
//!
//! Columns: `observations`, `actions`, `next_observations` (fixed-size lists of f32),
//! `rewards` (f32), `terminals`, `timeouts` (bool), `episode_ids` (u64). The metadata
//! (environment, source or recipe, seed, dims) travels in the Parquet schema under the key
//! `eda.transitions`. Every constructor and every load validates: equal lengths, dims that
//! agree with the metadata, finite numbers, at least one row. Errors name the file and column.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use crate::f32_table::{f32_list_field, f32_lists, read_batches, read_f32_lists, write_batch_atomic};
use crate::DataError;

/// The schema metadata key that holds [`TransitionsMeta`] as JSON.
pub const META_KEY: &str = "eda.transitions";

/// What a transition set is and where it came from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionsMeta {
    /// The environment, e.g. `hopper` or `toy/moons`.
    pub environment: String,
    /// The source or recipe, e.g. `d4rl:hopper-medium-v2` or `generator`.
    pub source: String,
    /// The seed the data were made with (0 when unknown).
    pub seed: u64,
    /// |S|.
    pub observation_dim: usize,
    /// |A|.
    pub action_dim: usize,
}

/// Transitions in Arrow arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Transitions {
    meta: TransitionsMeta,
    observations: FixedSizeListArray,
    actions: FixedSizeListArray,
    next_observations: FixedSizeListArray,
    rewards: Float32Array,
    terminals: BooleanArray,
    timeouts: BooleanArray,
    episode_ids: UInt64Array,
}

/// Row-major columns to build [`Transitions`] from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransitionColumns {
    /// `[N, |S|]`.
    pub observations: Vec<f32>,
    /// `[N, |A|]`.
    pub actions: Vec<f32>,
    /// `[N, |S|]`.
    pub next_observations: Vec<f32>,
    /// `[N]`.
    pub rewards: Vec<f32>,
    /// `[N]`: the episode ended in a terminal state.
    pub terminals: Vec<bool>,
    /// `[N]`: the episode was cut by a time limit after this step.
    pub timeouts: Vec<bool>,
    /// `[N]`.
    pub episode_ids: Vec<u64>,
}

fn list_values(array: &FixedSizeListArray) -> &[f32] {
    let values = array.values().as_any().downcast_ref::<Float32Array>().expect("f32 lists, checked on construction");
    values.values()
}

impl Transitions {
    /// Builds and validates a set; `origin` names the data in errors (a file, an importer).
    pub fn new(meta: TransitionsMeta, columns: TransitionColumns, origin: &str) -> Result<Self, DataError> {
        let c = columns;
        let (s, a) = (meta.observation_dim, meta.action_dim);
        let n = c.rewards.len();
        let bad = |column: &str, why: String| DataError::Malformed { origin: origin.into(), column: column.into(), why };
        if n == 0 {
            return Err(bad("rewards", "the set is empty".into()));
        }
        if s == 0 || a == 0 {
            return Err(bad("metadata", format!("observation_dim {s} and action_dim {a} must be positive")));
        }
        for (name, len, width) in [("observations", c.observations.len(), s), ("actions", c.actions.len(), a), ("next_observations", c.next_observations.len(), s)] {
            if len != n * width {
                return Err(bad(name, format!("{len} values, expected {n} rows x {width} (from the metadata)")));
            }
        }
        for (name, len) in [("terminals", c.terminals.len()), ("timeouts", c.timeouts.len()), ("episode_ids", c.episode_ids.len())] {
            if len != n {
                return Err(bad(name, format!("{len} rows, expected {n}")));
            }
        }
        for (name, values) in [("observations", &c.observations), ("actions", &c.actions), ("next_observations", &c.next_observations), ("rewards", &c.rewards)] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(bad(name, format!("non-finite value {} at flat index {i}", values[i])));
            }
        }
        Ok(Self {
            observations: f32_lists(c.observations, s),
            actions: f32_lists(c.actions, a),
            next_observations: f32_lists(c.next_observations, s),
            rewards: Float32Array::from(c.rewards),
            terminals: BooleanArray::from(c.terminals),
            timeouts: BooleanArray::from(c.timeouts),
            episode_ids: UInt64Array::from(c.episode_ids),
            meta,
        })
    }

    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Never true for a constructed set (validation refuses empty sets).
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// The metadata.
    pub fn meta(&self) -> &TransitionsMeta {
        &self.meta
    }

    /// Observations, row-major `[N, |S|]`.
    pub fn observations(&self) -> &[f32] {
        list_values(&self.observations)
    }

    /// Actions, row-major `[N, |A|]`.
    pub fn actions(&self) -> &[f32] {
        list_values(&self.actions)
    }

    /// Next observations, row-major `[N, |S|]`.
    pub fn next_observations(&self) -> &[f32] {
        list_values(&self.next_observations)
    }

    /// Rewards `[N]`.
    pub fn rewards(&self) -> &[f32] {
        self.rewards.values()
    }

    /// Terminal flags `[N]`.
    pub fn terminals(&self) -> Vec<bool> {
        self.terminals.iter().map(|v| v.unwrap_or(false)).collect()
    }

    /// Time-out flags `[N]`.
    pub fn timeouts(&self) -> Vec<bool> {
        self.timeouts.iter().map(|v| v.unwrap_or(false)).collect()
    }

    /// Episode ids `[N]`.
    pub fn episode_ids(&self) -> &[u64] {
        self.episode_ids.values()
    }

    /// The row-major columns (a copy).
    pub fn columns(&self) -> TransitionColumns {
        TransitionColumns {
            observations: self.observations().to_vec(),
            actions: self.actions().to_vec(),
            next_observations: self.next_observations().to_vec(),
            rewards: self.rewards().to_vec(),
            terminals: self.terminals(),
            timeouts: self.timeouts(),
            episode_ids: self.episode_ids().to_vec(),
        }
    }

    fn schema(&self) -> Schema {
        let (s, a) = (self.meta.observation_dim, self.meta.action_dim);
        let meta = serde_json::to_string(&self.meta).expect("metadata serialises");
        Schema::new(vec![
            f32_list_field("observations", s),
            f32_list_field("actions", a),
            f32_list_field("next_observations", s),
            Field::new("rewards", DataType::Float32, false),
            Field::new("terminals", DataType::Boolean, false),
            Field::new("timeouts", DataType::Boolean, false),
            Field::new("episode_ids", DataType::UInt64, false),
        ])
        .with_metadata(HashMap::from([(META_KEY.to_string(), meta)]))
    }

    /// Writes the set as one Parquet file, atomically (temporary file, then rename).
    pub fn write_parquet(&self, path: &Path) -> Result<(), DataError> {
        let columns: Vec<ArrayRef> = vec![
            Arc::new(self.observations.clone()),
            Arc::new(self.actions.clone()),
            Arc::new(self.next_observations.clone()),
            Arc::new(self.rewards.clone()),
            Arc::new(self.terminals.clone()),
            Arc::new(self.timeouts.clone()),
            Arc::new(self.episode_ids.clone()),
        ];
        write_batch_atomic(path, Arc::new(self.schema()), columns)
    }

    /// Reads and validates a file written by [`Transitions::write_parquet`].
    pub fn read_parquet(path: &Path) -> Result<Self, DataError> {
        let origin = path.display().to_string();
        let bad = |column: &str, why: String| DataError::Malformed { origin: origin.clone(), column: column.into(), why };
        let (meta, batches) = read_batches(path, META_KEY)?;
        let meta: TransitionsMeta = serde_json::from_str(&meta).map_err(|e| bad("metadata", e.to_string()))?;
        let mut c = TransitionColumns::default();
        for batch in batches {
            let column = |name: &str| batch.column_by_name(name).ok_or_else(|| bad(name, "missing column".into()));
            let floats = |name: &str, width: usize| read_f32_lists(&batch, name, Some(width), &origin).map(|(_, v)| v);
            c.observations.extend(floats("observations", meta.observation_dim)?);
            c.actions.extend(floats("actions", meta.action_dim)?);
            c.next_observations.extend(floats("next_observations", meta.observation_dim)?);
            let rewards = column("rewards")?;
            let rewards = rewards.as_any().downcast_ref::<Float32Array>().ok_or_else(|| bad("rewards", format!("expected f32, got {}", rewards.data_type())))?;
            c.rewards.extend_from_slice(rewards.values());
            for (name, target) in [("terminals", &mut c.terminals), ("timeouts", &mut c.timeouts)] {
                let array = column(name)?;
                let flags = array.as_any().downcast_ref::<BooleanArray>().ok_or_else(|| bad(name, format!("expected booleans, got {}", array.data_type())))?;
                target.extend(flags.iter().map(|v| v.unwrap_or(false)));
            }
            let ids = column("episode_ids")?;
            let ids = ids.as_any().downcast_ref::<UInt64Array>().ok_or_else(|| bad("episode_ids", format!("expected u64, got {}", ids.data_type())))?;
            c.episode_ids.extend_from_slice(ids.values());
        }
        Self::new(meta, c, &origin)
    }
}
