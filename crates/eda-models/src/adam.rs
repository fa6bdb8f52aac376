//! Adam with PyTorch's constants, and a step that refuses non-finite losses.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Tensor;

use crate::ModelError;

/// Adam (`beta = (0.9, 0.999)`, `eps = 1e-8`, as PyTorch) at a fixed learning rate.
pub struct Adam {
    optimizer: ModuleOptimizer,
    learning_rate: f64,
}

impl Adam {
    /// A fresh optimiser.
    pub fn new(learning_rate: f64) -> Self {
        Self { optimizer: AdamConfig::new().with_epsilon(1e-8).init(), learning_rate }
    }

    /// Changes the learning rate for the following steps (a schedule is the caller's loop).
    pub fn set_learning_rate(&mut self, learning_rate: f64) {
        self.learning_rate = learning_rate;
    }

    /// One update of `model` against `loss`. A NaN or infinite loss is an error and applies
    /// nothing, so the last good weights (and checkpoint) stay intact.
    pub fn step<M: Module>(&mut self, model: M, loss: Tensor<1>) -> Result<(M, f64), ModelError> {
        let value = loss.clone().into_scalar::<f64>();
        if !value.is_finite() {
            return Err(ModelError::NonFinite { what: format!("training loss ({value})") });
        }
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        Ok((self.optimizer.step(self.learning_rate, model, grads), value))
    }
}
