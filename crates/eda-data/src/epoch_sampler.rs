//! Minibatch indices: every index once per epoch in a fresh seeded order, no replacement.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Yields batches of row indices into a set of `len` rows. A batch never straddles two
/// epochs: the tail of an epoch that does not fill a batch is dropped (as PyTorch's
/// `drop_last`), so every batch has exactly `batch_size` distinct rows.
#[derive(Debug, Clone)]
pub struct EpochSampler {
    order: Vec<usize>,
    batch_size: usize,
    cursor: usize,
    epoch: usize,
    rng: ChaCha8Rng,
}

impl EpochSampler {
    /// A sampler over `len` rows; `batch_size` is capped at `len`. `len` must be positive.
    pub fn new(len: usize, batch_size: usize, seed: u64) -> Self {
        assert!(len > 0 && batch_size > 0, "an epoch sampler needs rows and a positive batch size");
        let mut sampler = Self {
            order: (0..len).collect(),
            batch_size: batch_size.min(len),
            cursor: 0,
            epoch: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        sampler.order.shuffle(&mut sampler.rng);
        sampler
    }

    /// The next batch of distinct indices.
    pub fn next_batch(&mut self) -> &[usize] {
        if self.cursor + self.batch_size > self.order.len() {
            self.order.shuffle(&mut self.rng);
            self.cursor = 0;
            self.epoch += 1;
        }
        let batch = &self.order[self.cursor..self.cursor + self.batch_size];
        self.cursor += self.batch_size;
        batch
    }

    /// How many epochs have started after the first.
    pub fn epoch(&self) -> usize {
        self.epoch
    }
}

/// The rows `indices` of a row-major `[_, width]` array, concatenated.
pub fn gather_rows(values: &[f32], width: usize, indices: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(indices.len() * width);
    for &i in indices {
        out.extend_from_slice(&values[i * width..(i + 1) * width]);
    }
    out
}
