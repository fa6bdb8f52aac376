//! QGPO (Lu et al., ICML 2023): a time-dependent energy `E_t(s, a_t)` fitted by contrastive
//! energy prediction (CEP) on an alignment set, and sampling from the frozen behavior model
//! guided by `scale * grad_a E_t`. At the CEP optimum (K -> infinity) `E_t(s, a_t) =
//! log E[exp(beta_q Q(s, a_0)) | a_t] + c(s, t)`, so the guided score at scale 1 is the score of
//! `mu(a | s) exp(beta_q Q(s, a))` diffused: the target EDA's value loss (M7) aims at with
//! alpha / beta = beta_q. EDA parametrises that energy as `beta (f_pi - f_mu)`, a fine-tuned copy
//! of the behavior model; QGPO learns it with a network of its own, here a BDM-shaped scalar
//! net (its action-gradient comes from the BDM's explicit VJP).

use burn::tensor::{Device, Tensor};
use eda_models::{Adam, Bdm, NoisePredictor, TrainingCheckpoint, TrainingLoop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::aligner::CandidateBatch;
use crate::alignment_loss::value_loss;
use crate::{AlignError, AlignmentSet};

/// The energy model's training and guidance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QgpoConfig {
    /// The labels' inverse temperature, `softmax(beta_q Q)` (QGPO's beta, `--alpha` in its
    /// release; 3 there for locomotion).
    pub beta_q: f64,
    /// The guidance scale `s` at sampling (1 is the exact target; QGPO tunes it per task).
    pub scale: f64,
    /// Adam's learning rate (QGPO's release: 3e-4).
    pub learning_rate: f64,
    /// States per step, each with its K candidates.
    pub batch_states: usize,
    /// Adam steps.
    pub steps: usize,
}

impl Default for QgpoConfig {
    fn default() -> Self {
        Self { beta_q: 3.0, scale: 1.0, learning_rate: 3e-4, batch_states: 64, steps: 1500 }
    }
}

impl QgpoConfig {
    /// Rejects values the training or the sampler cannot use, naming the field.
    pub fn validate(&self) -> Result<(), AlignError> {
        let fail = |field: &str, why: &str| Err(AlignError::Config { field: field.into(), why: why.into() });
        if !(self.beta_q.is_finite() && self.beta_q > 0.0) {
            return fail("beta_q", "must be a positive number");
        }
        if !self.scale.is_finite() {
            return fail("scale", "must be a finite number");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        if self.batch_states == 0 || self.steps == 0 {
            return fail(if self.steps == 0 { "steps" } else { "batch_states" }, "must be at least 1");
        }
        Ok(())
    }
}

/// CEP (QGPO, eq. 11): `L = - sum_k softmax_k(beta_q Q) log softmax_k(E_t(s, a_t^k))` over a
/// state's K candidates noised to one shared t: the cross-entropy of (M7) with the energy
/// model's values as the logits.
pub fn cep_loss(energies: Tensor<2>, q: Tensor<2>, beta_q: f64) -> Tensor<1> {
    value_loss(energies, q, beta_q)
}

/// Fits `energy` (a fresh BDM-shaped net on an autodiff device) by CEP on `set` for
/// `config.steps` Adam steps, states shuffled per epoch, one time in (0.001, 1) per state.
/// Everything random comes from `seed`; with a `checkpoint`, the net, Adam and RNG are saved
/// every `checkpoint.every` steps and a saved state is continued from.
pub fn train_energy(
    energy: Bdm,
    set: &AlignmentSet,
    config: &QgpoConfig,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<Bdm, AlignError> {
    config.validate()?;
    set.validate_for(&energy.config().net, "energy net")?;
    let schedule = energy.config().schedule;
    let run = TrainingLoop { steps: config.steps, rows: set.len(), batch_size: config.batch_states, seed, learning_rate: config.learning_rate, device, checkpoint };
    let update = |energy: Bdm, adam: &mut Adam, rng: &mut ChaCha8Rng, _: usize, rows: &[usize]| {
        let batch = CandidateBatch::draw(set, rows, &schedule, 1.0, rng, device);
        let [b, k] = batch.values.dims();
        let n = &batch.noised;
        let energies = energy.energy(n.noised.clone(), n.states.clone(), n.t.clone()).reshape([b, k]);
        let loss = cep_loss(energies, batch.values.clone(), config.beta_q);
        adam.step(energy, loss).map_err(AlignError::from)
    };
    run.run(energy, ChaCha8Rng::seed_from_u64(seed.wrapping_add(1)), update, on_step)
}

/// The behavior model's noise prediction guided by an energy: `eps = eps_mu - scale sigma_t
/// grad_a E_t`, i.e. the score `grad log mu_t + scale grad E_t` (M3's `eps = -sigma_t score`).
pub struct Guided<'a, M> {
    /// The frozen behavior model.
    pub behavior: &'a M,
    /// The energy model.
    pub energy: &'a Bdm,
    /// The guidance scale.
    pub scale: f64,
}

impl<M: NoisePredictor> NoisePredictor for Guided<'_, M> {
    fn action_dim(&self) -> usize {
        self.behavior.action_dim()
    }

    fn state_dim(&self) -> usize {
        self.behavior.state_dim()
    }

    fn predict_noise(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        // The BDM's own noise prediction is `-sigma_t grad f`: with f = E it is the guidance term.
        let guidance = self.energy.predict_noise(noised.clone(), states.clone(), t);
        self.behavior.predict_noise(noised, states, t) + guidance * self.scale
    }
}
