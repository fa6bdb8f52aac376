//! Behavior pretraining: Adam on a behavior model's loss over a fixed set of actions (and
//! states), minibatches shuffled per epoch, learning rate decayed linearly. The diffusion
//! models train on their denoising loss (M4), the Gaussian and GMM baselines on the negative
//! log-likelihood.

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use eda_data::gather_rows;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::adam::Adam;
use crate::checkpoint::Checkpointable;
use crate::training_loop::TrainingLoop;
use crate::training_state::TrainingCheckpoint;
use crate::bdm::Bdm;
use crate::eps_net::EpsNet;
use crate::gaussian_policy::GaussianPolicy;
use crate::gmm::Gmm;
use crate::host_bdm::HostBdm;
use crate::host_eps_net::HostEpsNet;
use crate::host_mlp::host_values;
use crate::noising::NoisedBatch;
use crate::ModelError;

/// How the learning rate moves over training.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearningRateDecay {
    /// The same rate for every step (the reference code).
    Constant,
    /// Linearly down to zero at the last step: the final weights are far less noisy.
    Linear,
}

impl LearningRateDecay {
    /// The rate at `step` (0-based) of `steps`, starting from `base`.
    pub fn rate(self, base: f64, step: usize, steps: usize) -> f64 {
        match self {
            LearningRateDecay::Constant => base,
            LearningRateDecay::Linear => base * (1.0 - step as f64 / steps as f64),
        }
    }
}

/// Budget and optimiser of a pretraining run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PretrainConfig {
    /// Adam steps.
    pub steps: usize,
    /// Rows per minibatch.
    pub batch_size: usize,
    /// Adam's (initial) learning rate.
    pub learning_rate: f64,
    /// The learning-rate schedule.
    pub decay: LearningRateDecay,
}

impl Default for PretrainConfig {
    fn default() -> Self {
        Self { steps: 4000, batch_size: 512, learning_rate: 3e-3, decay: LearningRateDecay::Linear }
    }
}

impl PretrainConfig {
    /// Rejects empty budgets and non-positive rates, naming the field.
    pub fn validate(&self) -> Result<(), ModelError> {
        let fail = |field: &str, why: &str| Err(ModelError::Config { field: field.into(), why: why.into() });
        if self.steps == 0 {
            return fail("steps", "must be at least 1");
        }
        if self.batch_size == 0 {
            return fail("batch_size", "must be at least 1");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        Ok(())
    }

    /// The learning rate at `step` (0-based).
    pub fn learning_rate_at(&self, step: usize) -> f64 {
        self.decay.rate(self.learning_rate, step, self.steps)
    }
}

/// Row-major training data: `actions` `[N, action_dim]`, `states` `[N, state_dim]` (empty when
/// `state_dim` is 0).
#[derive(Debug, Clone, Copy)]
pub struct BehaviorData<'a> {
    /// Actions, row-major.
    pub actions: &'a [f32],
    /// States, row-major; empty for a state-free task.
    pub states: &'a [f32],
    /// |A|.
    pub action_dim: usize,
    /// |S|, 0 for none.
    pub state_dim: usize,
}

impl BehaviorData<'_> {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.actions.len() / self.action_dim.max(1)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn validate(&self) -> Result<(), ModelError> {
        let rows = self.len();
        let shape = |what: &str, expected: String, got: usize| {
            Err(ModelError::Shape { what: what.into(), expected, got: vec![got] })
        };
        if rows == 0 || self.actions.len() != rows * self.action_dim {
            return shape("actions", format!("a positive multiple of {} values", self.action_dim), self.actions.len());
        }
        if self.states.len() != rows * self.state_dim {
            return shape("states", format!("{rows} x {} values", self.state_dim), self.states.len());
        }
        if let Some(bad) = self.actions.iter().chain(self.states).find(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite { what: format!("training data value {bad}") });
        }
        Ok(())
    }
}

/// A behavior model: a training loss on one minibatch of actions (and states).
pub trait BehaviorModel: Module {
    /// The loss on one minibatch; noise, times and dropout masks come from `rng`.
    fn training_loss(&self, actions: Tensor<2>, states: Option<Tensor<2>>, rng: &mut ChaCha8Rng) -> Tensor<1>;
    /// |A| and |S| the model was built for.
    fn dims(&self) -> (usize, usize);
    /// [`training_loss`](Self::training_loss)'s value and parameter gradients formed without
    /// autodiff, with the same draws from `rng`, for a model that has such a pass; none by
    /// default. Gradients are registered on the Flex device.
    fn host_loss_and_gradients(&self, _actions: &Tensor<2>, _states: &Option<Tensor<2>>, _rng: &mut ChaCha8Rng) -> Option<(f64, GradientsParams)> {
        None
    }
    /// One Adam step on one minibatch, returning the updated model and the loss: on the Flex
    /// CPU backend through [`host_loss_and_gradients`](Self::host_loss_and_gradients) where the
    /// model has it, otherwise [`training_loss`](Self::training_loss) through autodiff.
    fn training_step(self, adam: &mut Adam, actions: Tensor<2>, states: Option<Tensor<2>>, rng: &mut ChaCha8Rng) -> Result<(Self, f64), ModelError>
    where
        Self: Sized,
    {
        if actions.device() == Device::flex().autodiff() {
            if let Some((loss, grads)) = self.host_loss_and_gradients(&actions, &states, rng) {
                return adam.apply(self, grads, loss);
            }
        }
        let loss = self.training_loss(actions, states, rng);
        adam.step(self, loss)
    }
}

/// Bdm and EpsNet train the same way: a noised batch, their own dropout masks and (M4). On
/// the Flex CPU backend each forms its gradients without autodiff ([`HostBdm`],
/// [`HostEpsNet`]: the same loss and gradients up to float rounding, in a third to half the time).
macro_rules! denoising_model {
    ($model:ty, $host:ty) => {
        impl BehaviorModel for $model {
            fn host_loss_and_gradients(&self, actions: &Tensor<2>, states: &Option<Tensor<2>>, rng: &mut ChaCha8Rng) -> Option<(f64, GradientsParams)> {
                // The same draws, in the same order, as `training_loss`.
                let batch = NoisedBatch::draw(actions.clone(), states.clone(), &self.config().schedule, rng);
                let masks = self.dropout_masks(batch.noised.dims()[0], rng, &batch.noised.device());
                Some(<$host>::of(self).denoising_loss_and_gradients(&batch, &masks))
            }
            fn training_loss(&self, actions: Tensor<2>, states: Option<Tensor<2>>, rng: &mut ChaCha8Rng) -> Tensor<1> {
                let batch = NoisedBatch::draw(actions, states, &self.config().schedule, rng);
                let masks = self.dropout_masks(batch.noised.dims()[0], rng, &batch.noised.device());
                self.denoising_loss(&batch, &masks)
            }
            fn dims(&self) -> (usize, usize) {
                (self.config().net.action_dim, self.config().net.state_dim)
            }
        }
    };
}

denoising_model!(Bdm, HostBdm);
denoising_model!(EpsNet, HostEpsNet);

/// The Gaussian and GMM baselines: maximum likelihood. On the Flex CPU backend the Gaussian's
/// step forms its gradients without autodiff ([`GaussianPolicy::nll_and_gradients`]).
macro_rules! likelihood_model {
    ($model:ty $(, $host_step:item)?) => {
        impl BehaviorModel for $model {
            $($host_step)?
            fn training_loss(&self, actions: Tensor<2>, states: Option<Tensor<2>>, _rng: &mut ChaCha8Rng) -> Tensor<1> {
                self.nll(states, actions).expect("pretrain checked the dimensions")
            }
            fn dims(&self) -> (usize, usize) {
                (self.config().action_dim, self.config().state_dim)
            }
        }
    };
}

likelihood_model!(
    GaussianPolicy,
    fn host_loss_and_gradients(&self, actions: &Tensor<2>, states: &Option<Tensor<2>>, _rng: &mut ChaCha8Rng) -> Option<(f64, GradientsParams)> {
        let states = states.clone().map(host_values);
        Some(self.nll_and_gradients(states.as_deref(), &host_values(actions.clone()), actions.dims()[0]))
    }
);
likelihood_model!(Gmm);

/// Trains `model` (on an autodiff `device`) for `config.steps` steps; calls `on_step(step, loss)`
/// after each. Minibatch order, noise, times and dropout all come from `seed`. With a
/// `checkpoint`, the state is saved every `checkpoint.every` steps and a run that finds a saved
/// state continues from it (the minibatch order is replayed), ending with the same weights as an
/// uninterrupted run; the file is removed at the end.
pub fn pretrain<M: BehaviorModel + Checkpointable>(
    model: M,
    data: BehaviorData<'_>,
    config: &PretrainConfig,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<M, ModelError> {
    config.validate()?;
    data.validate()?;
    let (action_dim, state_dim) = model.dims();
    if (action_dim, state_dim) != (data.action_dim, data.state_dim) {
        return Err(ModelError::Shape {
            what: "training data (|A|, |S|)".into(),
            expected: format!("({action_dim}, {state_dim}) as the model"),
            got: vec![data.action_dim, data.state_dim],
        });
    }
    let run = TrainingLoop { steps: config.steps, rows: data.len(), batch_size: config.batch_size, seed, learning_rate: config.learning_rate, device, checkpoint };
    let update = |model: M, adam: &mut Adam, rng: &mut ChaCha8Rng, step: usize, rows: &[usize]| {
        adam.set_learning_rate(config.learning_rate_at(step));
        let batch_size = rows.len();
        let tensor = |values: Vec<f32>, width: usize| Tensor::<2>::from_data(TensorData::new(values, [batch_size, width]), device);
        let actions = tensor(gather_rows(data.actions, action_dim, rows), action_dim);
        let states = (state_dim > 0).then(|| tensor(gather_rows(data.states, state_dim, rows), state_dim));
        model.training_step(adam, actions, states, rng)
    };
    run.run(model, ChaCha8Rng::seed_from_u64(seed.wrapping_add(1)), update, on_step)
}
