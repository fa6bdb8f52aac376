//! The conditioning input of the MLP policies: the states, or a constant column for a
//! state-free (bandit) task so that the same network serves both.

use burn::tensor::{Device, Tensor};

use crate::ModelError;

/// Width of the MLP input for `state_dim` (one constant column when there is no state).
pub fn input_width(state_dim: usize) -> usize {
    state_dim.max(1)
}

/// The MLP input for `batch` rows: `states` checked against `state_dim`, or zeros `[batch, 1]`.
pub fn policy_input(states: Option<Tensor<2>>, state_dim: usize, batch: usize, device: &Device) -> Result<Tensor<2>, ModelError> {
    match (states, state_dim) {
        (None, 0) => Ok(Tensor::zeros([batch, 1], device)),
        (Some(s), d) if d > 0 && s.dims() == [batch, d] => Ok(s),
        (s, d) => Err(ModelError::Shape {
            what: "states".into(),
            expected: if d == 0 { "none (state-free policy)".into() } else { format!("[{batch}, {d}]") },
            got: s.map(|s| s.dims().to_vec()).unwrap_or_default(),
        }),
    }
}
