//! The Bottleneck Diffusion Model: a scalar energy `f(a_t, s, t)` whose action-gradient is the
//! score (METHOD.md, M3 and M4).
//!
//! `f` and `df/da_t` come out of one pass: the trunk's forward, then its hand-written VJP from
//! the scalar head back to the action branch. The VJP is an ordinary tensor graph, so on an
//! autodiff device the denoising loss (M4) differentiates through it for the parameters.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::dense::Dense;
use crate::dropout::dropout_masks;
use crate::host_bdm::HostBdm;
use crate::host_mlp::host_values;
use crate::inputs::InputBranches;
use crate::net_config::NetConfig;
use crate::noise_predictor::NoisePredictor;
use crate::noising::NoisedBatch;
use crate::schedule::VpSchedule;
use crate::trunk::Trunk;
use crate::ModelError;
use crate::param_ids::with_seeded_ids;

/// The fewest rows for which a sampler step runs on the host. Below it copying the weights for
/// every step costs more than the tensor ops' overhead: at 40 rows (10 states x 4, an
/// evaluation step) the host pass was about 5 % slower, at 512-row pieces 1.2-1.6x faster.
pub(crate) const HOST_NOISE_ROWS: usize = 64;

/// Everything needed to rebuild a [`Bdm`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct BdmConfig {
    /// Network sizes.
    pub net: NetConfig,
    /// The noise schedule the model is trained under.
    pub schedule: VpSchedule,
}

/// A Bottleneck Diffusion Model.
#[derive(Module, Debug)]
pub struct Bdm {
    pub(crate) inputs: InputBranches,
    pub(crate) trunk: Trunk,
    pub(crate) head: Dense,
    #[module(skip)]
    config: BdmConfig,
}

impl Bdm {
    /// A freshly initialised model; the same `seed` gives the same weights.
    pub fn new(config: BdmConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        config.net.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let inputs = InputBranches::new(&config.net, &mut rng, device);
        let trunk = Trunk::new(&config.net, &mut rng, device);
        let head = Dense::new(config.net.hidden, 1, &mut rng, device);
        Ok(with_seeded_ids(Self { inputs, trunk, head, config }, "bdm", seed))
    }

    /// The model's configuration.
    pub fn config(&self) -> &BdmConfig {
        &self.config
    }

    /// The energy `f(a_t, s, t)`, `[B, 1]`, without its gradient. At small `t` it is
    /// `log mu(a | s)` up to a per-state constant.
    pub fn energy(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: Tensor<2>) -> Tensor<2> {
        let x0 = self.inputs.forward(noised, states, t);
        self.head.forward(self.trunk.forward(x0, &[]))
    }

    /// `f(a_t, s, t)` `[B, 1]` and its action-gradient `df/da_t` `[B, |A|]`, in one pass.
    /// `masks` are the trunk's dropout masks (empty for none).
    pub fn energy_and_gradient(
        &self,
        noised: Tensor<2>,
        states: Option<Tensor<2>>,
        t: Tensor<2>,
        masks: &[Option<Tensor<2>>],
    ) -> (Tensor<2>, Tensor<2>) {
        let x0 = self.inputs.forward(noised, states, t);
        let (h, cache) = self.trunk.forward_cached(x0, masks);
        let energy = self.head.forward(h);
        // d f / d h is the head's weight column, the same for every row.
        let g_h = self.head.weight().transpose();
        let g_action_features = self.trunk.input_vjp(&cache, g_h, 0..self.config.net.action_width);
        let gradient = self.inputs.action_branch().input_vjp(g_action_features);
        (energy, gradient)
    }

    /// (M3) `eps_theta = -sigma_t * df/da_t`, with `sigma` `[B, 1]`.
    pub fn noise(
        &self,
        noised: Tensor<2>,
        states: Option<Tensor<2>>,
        t: Tensor<2>,
        sigma: Tensor<2>,
        masks: &[Option<Tensor<2>>],
    ) -> Tensor<2> {
        let (_, gradient) = self.energy_and_gradient(noised, states, t, masks);
        -(gradient * sigma)
    }

    /// (M4) `L_bdm = E || eps_theta(a_t, s, t) - eps ||^2`, summed over action dimensions and
    /// averaged over the batch.
    pub fn denoising_loss(&self, batch: &NoisedBatch, masks: &[Option<Tensor<2>>]) -> Tensor<1> {
        let predicted =
            self.noise(batch.noised.clone(), batch.states.clone(), batch.t.clone(), batch.sigma.clone(), masks);
        (predicted - batch.eps.clone()).square().sum_dim(1).mean()
    }

    /// Fresh pretraining dropout masks for a batch (none when the config's dropout is 0).
    pub fn dropout_masks(&self, batch: usize, rng: &mut impl Rng, device: &Device) -> Vec<Option<Tensor<2>>> {
        let net = &self.config.net;
        dropout_masks(net.dropout, batch, net.hidden, self.trunk.depth(), rng, device)
    }
}

impl NoisePredictor for Bdm {
    fn action_dim(&self) -> usize {
        self.config.net.action_dim
    }

    fn state_dim(&self) -> usize {
        self.config.net.state_dim
    }

    /// On the plain Flex device (no graph to record), from `HOST_NOISE_ROWS` (64) rows up, through
    /// [`HostBdm::noise`]: the same numbers up to float rounding, without a tensor op per layer
    /// (issue 26).
    fn predict_noise(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        let rows = noised.dims()[0];
        let device = noised.device();
        if device == Device::flex() && rows >= HOST_NOISE_ROWS {
            let (noised, states) = (host_values(noised), states.map(host_values));
            let eps = HostBdm::of(self).noise(rows, &noised, states.as_deref(), t as f32, self.config.schedule.sigma(t) as f32);
            return Tensor::from_data(TensorData::new(eps, [rows, self.config.net.action_dim]), &device);
        }
        let times = Tensor::full([rows, 1], t as f32, &device);
        let (_, gradient) = self.energy_and_gradient(noised, states, times, &[]);
        gradient * (-self.config.schedule.sigma(t))
    }
}
