//! A twin-Q critic on the host: `Q(s, a) = min(Q1, Q2)` and its gradient in the action, without
//! an autodiff graph, for training loops that differentiate a frozen critic (Diffusion-QL's
//! policy loss; issue 26).

use eda_models::{HostMlp, TwinQ};

/// The two networks of a [`TwinQ`], copied to the host.
pub struct HostCritic {
    nets: [HostMlp; 2],
    state_dim: usize,
}

impl HostCritic {
    /// A copy of `q`'s networks, which take `[s, a]` with `state_dim` state columns first.
    pub fn of(q: &TwinQ, state_dim: usize) -> Self {
        Self { nets: q.networks().map(HostMlp::of), state_dim }
    }

    /// `min(Q1, Q2)` per row of `states` `[rows, |S|]` and `actions` `[rows, |A|]`, and its
    /// gradient in the action, `[rows, |A|]`: through the smaller network, as autodiff's through
    /// `min_pair` (Q1 on a tie). Run it inside the rayon pool.
    pub fn q_and_action_gradient(&self, states: &[f32], actions: &[f32], rows: usize) -> (Vec<f32>, Vec<f32>) {
        let (state_dim, action_dim) = (self.state_dim, actions.len() / rows);
        let width = state_dim + action_dim;
        let mut input = Vec::with_capacity(rows * width);
        for b in 0..rows {
            input.extend_from_slice(&states[b * state_dim..(b + 1) * state_dim]);
            input.extend_from_slice(&actions[b * action_dim..(b + 1) * action_dim]);
        }
        let [first, second] = &self.nets;
        let (a1, a2) = (first.forward(input.clone(), rows), second.forward(input, rows));
        let first_smaller: Vec<bool> = a1.output().iter().zip(a2.output()).map(|(q1, q2)| q1 <= q2).collect();
        let q = a1.output().iter().zip(a2.output()).map(|(q1, q2)| q1.min(*q2)).collect();
        let seed = |first: bool| first_smaller.iter().map(|&s| if s == first { 1.0f32 } else { 0.0 }).collect::<Vec<_>>();
        let g1 = first.input_gradient(&a1, seed(true));
        let g2 = second.input_gradient(&a2, seed(false));
        let mut gradient = Vec::with_capacity(rows * action_dim);
        for b in 0..rows {
            let at = b * width + state_dim..(b + 1) * width;
            gradient.extend(g1[at.clone()].iter().zip(&g2[at]).map(|(a, b)| a + b));
        }
        (q, gradient)
    }
}
