//! Two independent Q networks on `[s, a]` (IQL's and SAC's critics); their minimum counters
//! overestimation.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::Rng;

use crate::Mlp;

/// `Q1(s, a)`, `Q2(s, a)`: ReLU MLPs on the concatenated state and action.
#[derive(Module, Debug)]
pub struct TwinQ {
    q1: Mlp,
    q2: Mlp,
}

impl TwinQ {
    /// Two networks with hidden widths `hidden`, drawn from `rng`.
    pub fn new(state_dim: usize, action_dim: usize, hidden: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        let sizes = [&[state_dim + action_dim], hidden, &[1]].concat();
        Self { q1: Mlp::new(&sizes, rng, device), q2: Mlp::new(&sizes, rng, device) }
    }

    /// The same networks with a LayerNorm after every hidden layer ([`Mlp::with_layer_norm`]).
    pub fn with_layer_norm(state_dim: usize, action_dim: usize, hidden: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        let sizes = [&[state_dim + action_dim], hidden, &[1]].concat();
        Self { q1: Mlp::with_layer_norm(&sizes, rng, device), q2: Mlp::with_layer_norm(&sizes, rng, device) }
    }

    /// The two networks, `Q1` first.
    pub fn networks(&self) -> [&Mlp; 2] {
        [&self.q1, &self.q2]
    }

    /// Both values, each `[B]`.
    pub fn both(&self, states: Tensor<2>, actions: Tensor<2>) -> (Tensor<1>, Tensor<1>) {
        let input = Tensor::cat(vec![states, actions], 1);
        (self.q1.forward(input.clone()).squeeze_dim(1), self.q2.forward(input).squeeze_dim(1))
    }

    /// `min(Q1, Q2)`, `[B]`.
    pub fn min(&self, states: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
        let (q1, q2) = self.both(states, actions);
        q1.min_pair(q2)
    }
}
