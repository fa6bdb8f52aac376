//! SAC's replay buffer: every transition the agent has seen, append-only (its capacity is the
//! whole run), sampled uniformly with replacement; stored as a [`Transitions`] file.

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use rand::Rng;

use crate::EnvError;

/// The transitions so far, row-major.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayBuffer {
    columns: TransitionColumns,
    state_dim: usize,
    action_dim: usize,
}

/// A sampled minibatch on a device.
pub(crate) struct ReplayBatch {
    pub(crate) states: Tensor<2>,
    pub(crate) actions: Tensor<2>,
    pub(crate) rewards: Tensor<1>,
    pub(crate) next_states: Tensor<2>,
    /// 1 for terminal steps (time-limit cuts bootstrap).
    pub(crate) dones: Tensor<1>,
}

impl ReplayBuffer {
    /// An empty buffer for |S| = `state_dim`, |A| = `action_dim`.
    pub fn new(state_dim: usize, action_dim: usize) -> Self {
        Self { columns: TransitionColumns::default(), state_dim, action_dim }
    }

    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.columns.rewards.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.columns.rewards.is_empty()
    }

    /// Appends one transition.
    #[allow(clippy::too_many_arguments)]
    pub fn push(&mut self, state: &[f64], action: &[f32], reward: f64, next_state: &[f64], terminal: bool, timeout: bool, episode: u64) {
        let c = &mut self.columns;
        c.observations.extend(state.iter().map(|&x| x as f32));
        c.actions.extend_from_slice(action);
        c.rewards.push(reward as f32);
        c.next_observations.extend(next_state.iter().map(|&x| x as f32));
        c.terminals.push(terminal);
        c.timeouts.push(timeout);
        c.episode_ids.push(episode);
    }

    /// `batch` rows drawn uniformly with replacement.
    pub(crate) fn sample(&self, batch: usize, rng: &mut impl Rng, device: &Device) -> ReplayBatch {
        let rows: Vec<usize> = (0..batch).map(|_| rng.random_range(0..self.len())).collect();
        let c = &self.columns;
        let matrix = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(eda_data::gather_rows(values, width, &rows), [batch, width]), device);
        let vector = |values: Vec<f32>| Tensor::<1>::from_data(TensorData::new(values, [batch]), device);
        ReplayBatch {
            states: matrix(&c.observations, self.state_dim),
            actions: matrix(&c.actions, self.action_dim),
            rewards: vector(rows.iter().map(|&i| c.rewards[i]).collect()),
            next_states: matrix(&c.next_observations, self.state_dim),
            dones: vector(rows.iter().map(|&i| if c.terminals[i] { 1.0 } else { 0.0 }).collect()),
        }
    }

    /// The buffer as a transition set (for checkpoints and the medium-replay recipe).
    pub fn to_transitions(&self, meta: TransitionsMeta) -> Result<Transitions, EnvError> {
        Transitions::new(meta, self.columns.clone(), "replay buffer").map_err(|e| EnvError::Invalid { what: e.to_string() })
    }

    /// A buffer holding the first `len` transitions of `set`.
    pub fn from_transitions(set: &Transitions, len: usize) -> Result<Self, EnvError> {
        let (s, a) = (set.meta().observation_dim, set.meta().action_dim);
        if len > set.len() {
            return Err(EnvError::Invalid { what: format!("replay buffer file holds {} transitions, the training state needs {len}", set.len()) });
        }
        let c = set.columns();
        let columns = TransitionColumns {
            observations: c.observations[..len * s].to_vec(),
            actions: c.actions[..len * a].to_vec(),
            next_observations: c.next_observations[..len * s].to_vec(),
            rewards: c.rewards[..len].to_vec(),
            terminals: c.terminals[..len].to_vec(),
            timeouts: c.timeouts[..len].to_vec(),
            episode_ids: c.episode_ids[..len].to_vec(),
        };
        Ok(Self { columns, state_dim: s, action_dim: a })
    }
}
