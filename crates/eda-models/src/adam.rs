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

    /// The moment estimates and step counts, as bytes (burnpack).
    pub fn state_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let bytes = self.optimizer.into_bytes().map_err(|e| ModelError::Config { field: "adam".into(), why: format!("cannot encode state: {e}") })?;
        Ok(bytes.to_vec())
    }

    /// An optimiser at `learning_rate` with the state of [`Adam::state_bytes`].
    pub fn with_state(learning_rate: f64, state: &[u8]) -> Result<Self, ModelError> {
        let optimizer = AdamConfig::new()
            .with_epsilon(1e-8)
            .init()
            .from_bytes(burn::tensor::Bytes::from_bytes_vec(state.to_vec()))
            .map_err(|e| ModelError::Config { field: "adam".into(), why: format!("cannot decode state: {e}") })?;
        Ok(Self { optimizer, learning_rate })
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
