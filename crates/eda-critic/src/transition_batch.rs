//! A transition set as the dense columns a critic trains on, and their minibatches as tensors.

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{gather_rows, Transitions};
use rand::Rng;

/// Row-major `s, a, r, s', d` with `d = 1` only for terminal steps: a time-limit cut
/// (`timeout`) still bootstraps from `s'`, because the state after it is not terminal.
#[derive(Debug, Clone)]
pub(crate) struct TransitionTable {
    /// |S|.
    pub(crate) state_dim: usize,
    /// |A|.
    pub(crate) action_dim: usize,
    /// `[N, |S|]`.
    pub(crate) states: Vec<f32>,
    /// `[N, |A|]`.
    pub(crate) actions: Vec<f32>,
    /// `[N]`, already scaled.
    pub(crate) rewards: Vec<f32>,
    /// `[N, |S|]`.
    pub(crate) next_states: Vec<f32>,
    /// `[N]`, 1.0 for terminal steps.
    pub(crate) dones: Vec<f32>,
}

/// One minibatch on a device.
pub(crate) struct TransitionBatch {
    pub(crate) states: Tensor<2>,
    pub(crate) actions: Tensor<2>,
    pub(crate) rewards: Tensor<1>,
    pub(crate) next_states: Tensor<2>,
    pub(crate) dones: Tensor<1>,
    /// `[B x N, |S| + |A|]`: each state N times with an action uniform in the box, for the
    /// conservative penalty (none without it).
    pub(crate) uniform_inputs: Option<Tensor<2>>,
}

impl TransitionTable {
    /// The columns of `set`, rewards multiplied by `reward_scale`.
    pub(crate) fn from_transitions(set: &Transitions, reward_scale: f32) -> Self {
        let meta = set.meta();
        Self {
            state_dim: meta.observation_dim,
            action_dim: meta.action_dim,
            states: set.observations().to_vec(),
            actions: set.actions().to_vec(),
            rewards: set.rewards().iter().map(|r| r * reward_scale).collect(),
            next_states: set.next_observations().to_vec(),
            dones: set.terminals().into_iter().map(|d| if d { 1.0 } else { 0.0 }).collect(),
        }
    }

    /// Number of transitions.
    pub(crate) fn len(&self) -> usize {
        self.rewards.len()
    }

    pub(crate) fn batch(&self, rows: &[usize], device: &Device) -> TransitionBatch {
        let b = rows.len();
        let matrix = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(gather_rows(values, width, rows), [b, width]), device);
        let vector = |values: &[f32]| Tensor::<1>::from_data(TensorData::new(gather_rows(values, 1, rows), [b]), device);
        TransitionBatch {
            states: matrix(&self.states, self.state_dim),
            actions: matrix(&self.actions, self.action_dim),
            rewards: vector(&self.rewards),
            next_states: matrix(&self.next_states, self.state_dim),
            dones: vector(&self.dones),
            uniform_inputs: None,
        }
    }

    /// The rows' states, each `n` times in a row, each with its own action uniform in
    /// `[-1, 1]^|A|`: the conservative penalty's inputs.
    pub(crate) fn uniform_inputs(&self, rows: &[usize], n: usize, rng: &mut impl Rng, device: &Device) -> Tensor<2> {
        let width = self.state_dim + self.action_dim;
        let mut values = Vec::with_capacity(rows.len() * n * width);
        for &row in rows {
            let state = &self.states[row * self.state_dim..(row + 1) * self.state_dim];
            for _ in 0..n {
                values.extend_from_slice(state);
                values.extend((0..self.action_dim).map(|_| rng.random_range(-1.0f32..1.0)));
            }
        }
        Tensor::<2>::from_data(TensorData::new(values, [rows.len() * n, width]), device)
    }
}
