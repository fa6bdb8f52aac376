//! The three input branches of the diffusion networks, concatenated into the trunk's input:
//! `[Linear(a), Linear(s), time(t)]` (METHOD.md). The action branch comes first so that its
//! columns of the trunk input are `0..action_width`.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::Rng;

use crate::dense::Dense;
use crate::net_config::NetConfig;
use crate::time_embedding::TimeEmbedding;

/// Action, state and time branches.
#[derive(Module, Debug)]
pub struct InputBranches {
    pub(crate) action: Dense,
    pub(crate) state: Option<Dense>,
    pub(crate) time: TimeEmbedding,
}

impl InputBranches {
    /// Branches sized by `config` (which the caller has validated).
    pub fn new(config: &NetConfig, rng: &mut impl Rng, device: &Device) -> Self {
        let action = Dense::new(config.action_dim, config.action_width, rng, device);
        let state = (config.state_dim > 0).then(|| Dense::new(config.state_dim, config.state_width, rng, device));
        let time = TimeEmbedding::new(config.fourier_features, config.fourier_scale, rng, device);
        Self { action, state, time }
    }

    /// `[B, hidden]` trunk input from actions `[B, |A|]`, states `[B, |S|]` (or `None` for a
    /// state-free model) and times `[B, 1]`.
    ///
    /// # Panics
    /// If `states` is missing for a model with a state branch. The public entry points that
    /// take user data ([`crate::DpmSolver::sample`]) check this first and return an error.
    pub fn forward(&self, actions: Tensor<2>, states: Option<Tensor<2>>, t: Tensor<2>) -> Tensor<2> {
        let mut parts = vec![self.action.forward(actions)];
        if let Some(state) = &self.state {
            parts.push(state.forward(states.expect("this model has a state branch: pass states")));
        }
        parts.push(self.time.forward(t));
        Tensor::cat(parts, 1)
    }

    /// The action branch, whose VJP closes the action-gradient.
    pub fn action_branch(&self) -> &Dense {
        &self.action
    }
}
