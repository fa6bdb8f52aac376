//! An alignment set as a Parquet file, so it is built once per (behavior model, critic, K,
//! data fraction) and read back by every alignment run on it.
//!
//! One row per state: `states` (|S| values; absent for a bandit), `actions` (K x |A|) and
//! `values` (K); the dims in the schema metadata under `eda.alignment_set`.

use std::path::Path;

use eda_data::{read_f32_table, write_f32_table, DataError, F32Column};
use serde::{Deserialize, Serialize};

use crate::{AlignError, AlignmentSet};

const META_KEY: &str = "eda.alignment_set";

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Dims {
    k: usize,
    action_dim: usize,
    state_dim: usize,
}

impl AlignmentSet {
    /// Writes the set to `path` atomically.
    pub fn write_parquet(&self, path: &Path) -> Result<(), AlignError> {
        self.validate()?;
        let dims = serde_json::to_string(&Dims { k: self.k, action_dim: self.action_dim, state_dim: self.state_dim }).expect("dims serialise");
        let mut columns = vec![
            F32Column { name: "actions".into(), width: self.k * self.action_dim, values: self.actions.clone() },
            F32Column { name: "values".into(), width: self.k, values: self.values.clone() },
        ];
        if self.state_dim > 0 {
            columns.push(F32Column { name: "states".into(), width: self.state_dim, values: self.states.clone() });
        }
        Ok(write_f32_table(path, META_KEY, &dims, columns)?)
    }

    /// Reads and validates a file written by [`AlignmentSet::write_parquet`].
    pub fn read_parquet(path: &Path) -> Result<Self, AlignError> {
        let malformed = |column: &str, why: String| AlignError::Data(DataError::Malformed { origin: path.display().to_string(), column: column.into(), why });
        let (dims, mut columns) = read_f32_table(path, META_KEY)?;
        let dims: Dims = serde_json::from_str(&dims).map_err(|e| malformed("metadata", e.to_string()))?;
        let mut take = |name: &str| match columns.iter().position(|c| c.name == name) {
            Some(i) => Ok(columns.swap_remove(i)),
            None => Err(malformed(name, "missing column".into())),
        };
        let (actions, values) = (take("actions")?, take("values")?);
        let states = if dims.state_dim > 0 { take("states")? } else { F32Column { name: "states".into(), width: 0, values: vec![] } };
        for (column, expected) in [(&actions, dims.k * dims.action_dim), (&values, dims.k), (&states, dims.state_dim)] {
            if column.width != expected {
                return Err(malformed(&column.name, format!("vectors of {} values, the metadata says {expected}", column.width)));
            }
        }
        let set = Self { k: dims.k, action_dim: dims.action_dim, state_dim: dims.state_dim, states: states.values, actions: actions.values, values: values.values };
        set.validate().map_err(|e| malformed("-", e.to_string()))?;
        Ok(set)
    }
}
