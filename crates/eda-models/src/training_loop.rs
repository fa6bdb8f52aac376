//! The loop every single-optimiser training stage runs: one Adam step per minibatch from an
//! [`EpochSampler`], resumable from a [`TrainingCheckpoint`] with the trajectory of an
//! uninterrupted run (the saved step, weights, Adam state and RNG are restored and the
//! minibatch order is replayed up to the saved step).

use burn::tensor::{Device, Tensor};
use eda_data::EpochSampler;
use rand_chacha::ChaCha8Rng;

use crate::checkpoint::Checkpointable;
use crate::{Adam, ModelError, TrainingCheckpoint};

/// A stage's budget and where its state goes; [`TrainingLoop::run`] runs it.
#[derive(Debug, Clone, Copy)]
pub struct TrainingLoop<'a> {
    /// Gradient steps in all (a resumed loop does the rest).
    pub steps: usize,
    /// Rows the sampler draws from (dataset transitions, alignment-set states).
    pub rows: usize,
    /// Rows per minibatch.
    pub batch_size: usize,
    /// Seeds the minibatch order.
    pub seed: u64,
    /// Adam's initial learning rate (a step may set its own schedule).
    pub learning_rate: f64,
    /// Where a saved state is loaded onto (the training, autodiff device).
    pub device: &'a Device,
    /// Where the state is saved, if anywhere.
    pub checkpoint: Option<&'a TrainingCheckpoint>,
}

impl TrainingLoop<'_> {
    /// Trains `model` from a fresh Adam and `rng`, or from the saved state when there is one.
    /// `step(model, adam, rng, step, rows)` does one update on the minibatch's row indices and
    /// returns the new model and what `on_step(step, value)` is told; the state is saved when
    /// due and its file removed at the end.
    pub fn run<M: Checkpointable, V, E: From<ModelError>>(
        &self,
        model: M,
        rng: ChaCha8Rng,
        mut step: impl FnMut(M, &mut Adam, &mut ChaCha8Rng, usize, &[usize]) -> Result<(M, V), E>,
        mut on_step: impl FnMut(usize, V),
    ) -> Result<M, E> {
        let mut sampler = EpochSampler::new(self.rows, self.batch_size, self.seed);
        let resumed = match self.checkpoint {
            Some(c) => c.resume::<M>(self.device, self.learning_rate)?,
            None => None,
        };
        let (mut model, mut adam, start, mut rng) = match resumed {
            Some(state) => (state.model, state.adam, state.step, state.rng),
            None => (model, Adam::new(self.learning_rate), 0, rng),
        };
        for _ in 0..start {
            sampler.next_batch();
        }
        for i in start..self.steps {
            let (next, value) = step(model, &mut adam, &mut rng, i, sampler.next_batch())?;
            model = next;
            free_orphaned_graphs(self.device);
            on_step(i, value);
            if let Some(c) = self.checkpoint {
                c.save_if_due(i + 1, self.steps, &model, &adam, &rng)?;
            }
        }
        if let Some(c) = self.checkpoint {
            c.finish();
        }
        Ok(model)
    }
}

/// Frees the autodiff graph entries that a step without a backward pass leaves behind. burn
/// sweeps orphaned entries only inside `backward`, and the host training steps, which form
/// their gradients by hand, never call it, so the nodes of every step's parameter reads and
/// updates stayed registered: 74 KB a step, 7 GB over a 100k-step critic (issue 26). A backward
/// pass through one scalar runs the sweep.
fn free_orphaned_graphs(device: &Device) {
    if device.is_autodiff() {
        let _ = Tensor::<1>::zeros([1], device).require_grad().sum().backward();
    }
}
