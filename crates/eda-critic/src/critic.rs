//! The `Critic` trait: batched `Q(s, a)`, what alignment labels candidates with and best-of-N
//! ranks them by.

use burn::tensor::{Device, Tensor, TensorData};

use crate::{CriticError, HostCritic};

/// A learned action value.
pub trait Critic {
    /// |S| and |A| the critic takes.
    fn dims(&self) -> (usize, usize);

    /// `Q(s, a)` for each row, `[B]`, from `states` `[B, |S|]` and `actions` `[B, |A|]`.
    fn q(&self, states: Tensor<2>, actions: Tensor<2>) -> Tensor<1>;

    /// The same `Q` on the host, for loops that differentiate it in the action without an
    /// autodiff graph; None for a critic without one (those loops then use autodiff).
    fn host(&self) -> Option<HostCritic> {
        None
    }

    /// `Q(s, a)` on row-major slices, evaluated in chunks of `chunk` rows on `device`.
    fn q_values(&self, states: &[f32], actions: &[f32], chunk: usize, device: &Device) -> Result<Vec<f32>, CriticError> {
        let (state_dim, action_dim) = self.dims();
        let rows = actions.len() / action_dim;
        if actions.len() != rows * action_dim || states.len() != rows * state_dim {
            return Err(CriticError::Invalid {
                what: format!("critic input: {} state and {} action values are not {rows} rows of |S| = {state_dim}, |A| = {action_dim}", states.len(), actions.len()),
            });
        }
        let mut values = Vec::with_capacity(rows);
        for start in (0..rows).step_by(chunk.max(1)) {
            let b = chunk.max(1).min(rows - start);
            let slice = |v: &[f32], w: usize| Tensor::<2>::from_data(TensorData::new(v[start * w..(start + b) * w].to_vec(), [b, w]), device);
            let q = self.q(slice(states, state_dim), slice(actions, action_dim));
            values.extend(q.into_data().iter::<f32>());
        }
        match values.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(CriticError::Model(eda_models::ModelError::NonFinite { what: format!("Q value of row {i}") })),
            None => Ok(values),
        }
    }
}
