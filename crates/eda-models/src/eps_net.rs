//! The diffusion-BC baseline: the BDM's trunk with an |A|-dimensional noise head (no
//! bottleneck), trained with the same denoising loss (M4) and sampled with the same solver.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::dense::Dense;
use crate::dropout::dropout_masks;
use crate::inputs::InputBranches;
use crate::net_config::NetConfig;
use crate::noise_predictor::NoisePredictor;
use crate::noising::NoisedBatch;
use crate::schedule::VpSchedule;
use crate::trunk::Trunk;
use crate::ModelError;
use crate::param_ids::with_seeded_ids;

/// Everything needed to rebuild an [`EpsNet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct EpsNetConfig {
    /// Network sizes.
    pub net: NetConfig,
    /// The noise schedule the model is trained under.
    pub schedule: VpSchedule,
}

/// A plain noise-prediction network `eps_theta(a_t, s, t)`.
#[derive(Module, Debug)]
pub struct EpsNet {
    pub(crate) inputs: InputBranches,
    pub(crate) trunk: Trunk,
    pub(crate) head: Dense,
    #[module(skip)]
    config: EpsNetConfig,
}

impl EpsNet {
    /// A freshly initialised network; the same `seed` gives the same weights.
    pub fn new(config: EpsNetConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        config.net.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let inputs = InputBranches::new(&config.net, &mut rng, device);
        let trunk = Trunk::new(&config.net, &mut rng, device);
        let head = Dense::new(config.net.hidden, config.net.action_dim, &mut rng, device);
        Ok(with_seeded_ids(Self { inputs, trunk, head, config }, "eps_net", seed))
    }

    /// The network's configuration.
    pub fn config(&self) -> &EpsNetConfig {
        &self.config
    }

    /// `eps_theta(a_t, s, t)`, `[B, |A|]`.
    pub fn forward(
        &self,
        noised: Tensor<2>,
        states: Option<Tensor<2>>,
        t: Tensor<2>,
        masks: &[Option<Tensor<2>>],
    ) -> Tensor<2> {
        let x0 = self.inputs.forward(noised, states, t);
        self.head.forward(self.trunk.forward(x0, masks))
    }

    /// (M4) with a direct noise prediction.
    pub fn denoising_loss(&self, batch: &NoisedBatch, masks: &[Option<Tensor<2>>]) -> Tensor<1> {
        let predicted = self.forward(batch.noised.clone(), batch.states.clone(), batch.t.clone(), masks);
        (predicted - batch.eps.clone()).square().sum_dim(1).mean()
    }

    /// Fresh pretraining dropout masks for a batch.
    pub fn dropout_masks(&self, batch: usize, rng: &mut impl Rng, device: &Device) -> Vec<Option<Tensor<2>>> {
        let net = &self.config.net;
        dropout_masks(net.dropout, batch, net.hidden, self.trunk.depth(), rng, device)
    }
}

impl NoisePredictor for EpsNet {
    fn action_dim(&self) -> usize {
        self.config.net.action_dim
    }

    fn state_dim(&self) -> usize {
        self.config.net.state_dim
    }

    fn predict_noise(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        let rows = noised.dims()[0];
        let times = Tensor::full([rows, 1], t as f32, &noised.device());
        self.forward(noised, states, times, &[])
    }
}
