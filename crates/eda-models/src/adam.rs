//! Adam with PyTorch's constants, and a step that refuses non-finite losses.
//!
//! On the Flex CPU backend each parameter's update is one fused pass over its values, gradient
//! and two moments ([`FusedAdam`]) instead of burn's dozen tensor ops, each a pass over memory
//! (issue 26). It computes burn's Adam expression in the same order in f32, so its results are
//! bit for bit burn's (tested), and it keeps burn's state type, so checkpoints are unchanged.
//! One departure: a moment that falls below f32's smallest normal number is stored as zero
//! (`flush`), which keeps the weights burn's bit for bit (tested) and spares the CPU's slow
//! path for subnormal numbers.
//! Other devices use burn's own Adam.

use burn::module::Module;
use burn::optim::{AdamConfig, AdamState, AdaptiveMomentumState, GradientsParams, LearningRate, ModuleOptimizer, Optimizer};
use burn::tensor::{Device, Tensor, TensorData};

use crate::ModelError;

const BETA_1: f32 = 0.9;
const BETA_2: f32 = 0.999;
const EPSILON: f32 = 1e-8;

/// Adam (`beta = (0.9, 0.999)`, `eps = 1e-8`, as PyTorch) at a fixed learning rate.
pub struct Adam {
    optimizer: ModuleOptimizer,
    learning_rate: f64,
}

impl Adam {
    /// A fresh optimiser.
    pub fn new(learning_rate: f64) -> Self {
        Self { optimizer: ModuleOptimizer::from(FusedAdam::new()), learning_rate }
    }

    /// burn's own Adam, one tensor op at a time: the same numbers as [`Adam::new`], kept for the
    /// A/B rows of `eda bench`.
    pub fn unfused(learning_rate: f64) -> Self {
        Self { optimizer: AdamConfig::new().with_beta_1(BETA_1).with_beta_2(BETA_2).with_epsilon(EPSILON).init(), learning_rate }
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
        let optimizer = ModuleOptimizer::from(FusedAdam::new())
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

    /// One update of `model` with gradients formed elsewhere (by hand, as the IQL critic's host
    /// path does), for a loss of `loss`. As [`Adam::step`], a NaN or infinite loss is an error
    /// and applies nothing.
    pub fn apply<M: Module>(&mut self, model: M, grads: GradientsParams, loss: f64) -> Result<(M, f64), ModelError> {
        if !loss.is_finite() {
            return Err(ModelError::NonFinite { what: format!("training loss ({loss})") });
        }
        Ok((self.optimizer.step(self.learning_rate, model, grads), loss))
    }
}

/// burn's Adam update (no weight decay, no AMSGrad) as one loop per parameter on the CPU.
#[derive(Clone)]
pub struct FusedAdam {
    /// burn's own Adam, for devices whose memory the host loop cannot reach cheaply.
    reference: burn::optim::Adam,
}

impl FusedAdam {
    /// PyTorch's constants, as [`Adam`].
    pub fn new() -> Self {
        Self { reference: AdamConfig::new().with_beta_1(BETA_1).with_beta_2(BETA_2).with_epsilon(EPSILON).build() }
    }
}

impl Default for FusedAdam {
    fn default() -> Self {
        Self::new()
    }
}

/// A moment below f32's smallest normal number, stored as zero. A dead unit's gradient is
/// exactly zero, so its moments decay geometrically (by beta1 per step) into subnormal numbers,
/// on which x86 CPUs take a microcode assist of ~100 cycles per operation: before this, Adam
/// took half of a Gaussian-BC stage's time (docs/performance.md). Such a moment's update is
/// below 1e-30, under the precision of any weight that is not itself that small, so this is
/// burn's Adam wherever burn's moments stay normal (tested bit for bit).
#[inline(always)]
fn flush(moment: f32) -> f32 {
    if moment.abs() < f32::MIN_POSITIVE {
        0.0
    } else {
        moment
    }
}

fn values<const D: usize>(tensor: Tensor<D>) -> Vec<f32> {
    tensor.into_data().try_into_vec::<f32>().expect("Adam's parameters are f32")
}

impl Optimizer for FusedAdam {
    type State<const D: usize> = AdamState<D>;

    fn step<const D: usize>(&self, lr: LearningRate, tensor: Tensor<D>, grad: Tensor<D>, state: Option<AdamState<D>>) -> (Tensor<D>, Option<AdamState<D>>) {
        let device = tensor.device();
        if device != Device::flex() {
            return self.reference.step(lr, tensor, grad, state);
        }
        let shape = tensor.shape();
        let (mut p, g) = (values(tensor), values(grad));
        let (time, mut m, mut v) = match state {
            Some(s) => (s.momentum.time + 1, values(s.momentum.moment_1), values(s.momentum.moment_2)),
            None => (1, Vec::new(), Vec::new()),
        };
        // burn's scalars, in its order: each `mul_scalar` etc. takes an f32.
        let (f1, f2) = (1.0 - BETA_1, 1.0 - BETA_2);
        let bias_correction2_sqrt = (1.0 - BETA_2.powi(time as i32)).sqrt();
        let combined = bias_correction2_sqrt / (1.0 - BETA_1.powi(time as i32));
        let eps = EPSILON * bias_correction2_sqrt;
        let lr = lr as f32;
        if m.is_empty() {
            // burn's first step: m = g (1 - beta1), v = g^2 (1 - beta2), no decay term.
            m = g.iter().map(|&g| flush(g * f1)).collect();
            v = g.iter().map(|&g| flush((g * g) * f2)).collect();
            for ((p, m), v) in p.iter_mut().zip(&m).zip(&v) {
                *p -= ((m * combined) / (v.sqrt() + eps)) * lr;
            }
        } else {
            for (((p, g), m), v) in p.iter_mut().zip(&g).zip(m.iter_mut()).zip(v.iter_mut()) {
                *m = flush(*m * BETA_1 + *g * f1);
                *v = flush(*v * BETA_2 + (*g * *g) * f2);
                *p -= ((*m * combined) / (v.sqrt() + eps)) * lr;
            }
        }
        let tensor_of = |x: Vec<f32>| Tensor::<D>::from_data(TensorData::new(x, shape.clone()), &device);
        let state = AdamState::new(AdaptiveMomentumState::new(time, tensor_of(m), tensor_of(v)));
        (tensor_of(p), Some(state))
    }

    fn to_device<const D: usize>(mut state: AdamState<D>, device: &Device) -> AdamState<D> {
        state.momentum = state.momentum.to_device(device);
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{standard_normal, Bdm, BdmConfig, NetConfig, NoisedBatch};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn bits<M: Module>(model: &M) -> Vec<u32> {
        let mut out = Vec::new();
        struct Collect<'a>(&'a mut Vec<u32>);
        impl burn::module::ModuleVisitor for Collect<'_> {
            fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
                self.0.extend(param.val().into_data().iter::<f32>().map(f32::to_bits));
            }
        }
        model.visit(&mut Collect(&mut out));
        out
    }

    /// A parameter whose gradient stops (a dead unit): after 800 steps burn's first moments
    /// have decayed into subnormal numbers, the fused ones are zero, and the weights are still
    /// burn's bit for bit.
    #[test]
    fn decayed_moments_are_stored_as_zero_and_the_weights_stay_burns() {
        let device = Device::flex();
        let (fused, reference) = (FusedAdam::new(), FusedAdam::new().reference);
        let start = Tensor::<1>::from_floats([0.5, -0.25, 1e-3, 2.0], &device);
        let first = Tensor::<1>::from_floats([1e-3, -2e-4, 5e-2, 1e-6], &device);
        let zero = Tensor::<1>::zeros([4], &device);
        let (mut a, mut a_state) = fused.step(1e-3, start.clone(), first.clone(), None);
        let (mut b, mut b_state) = reference.step(1e-3, start, first, None);
        for _ in 0..800 {
            (a, a_state) = fused.step(1e-3, a, zero.clone(), a_state);
            (b, b_state) = reference.step(1e-3, b, zero.clone(), b_state);
        }
        let first_moment = |state: Option<AdamState<1>>| values(state.expect("a state").momentum.moment_1);
        assert!(first_moment(b_state).iter().all(|m| m.is_subnormal()), "burn's moments decayed into subnormals");
        assert!(first_moment(a_state).iter().all(|&m| m == 0.0), "the fused moments are zero");
        assert_eq!(values(a).iter().map(|v| v.to_bits()).collect::<Vec<_>>(), values(b).iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    }

    /// Ten steps of the fused update give burn's Adam's weights bit for bit (a BDM: matrices,
    /// biases, LayerNorm gains; steps 1 and later take different branches), and a state saved
    /// by one continues in the other.
    #[test]
    fn fused_adam_is_burns_adam_bit_for_bit() {
        let device = Device::flex().autodiff();
        let net = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 8, fourier_features: 8, hidden: 32, ..NetConfig::default() };
        let start = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, 0, &device).unwrap();
        let burns = || AdamConfig::new().with_epsilon(1e-8).init();
        let run = |mut model: Bdm, optimizer: &mut ModuleOptimizer, steps: std::ops::Range<u64>| {
            for step in steps {
                let mut rng = ChaCha8Rng::seed_from_u64(step);
                let actions = standard_normal(64, 3, &mut rng, &device);
                let noised = NoisedBatch::draw(actions, Some(standard_normal(64, 5, &mut rng, &device)), &Default::default(), &mut rng);
                let loss = model.denoising_loss(&noised, &model.dropout_masks(64, &mut rng, &device));
                let grads = GradientsParams::from_grads(loss.backward(), &model);
                model = optimizer.step(3e-3, model, grads);
            }
            model
        };
        let (mut fused, mut reference) = (ModuleOptimizer::from(FusedAdam::new()), burns());
        let a = run(start.clone(), &mut fused, 0..10);
        let b = run(start.clone(), &mut reference, 0..10);
        assert_ne!(bits(&a), bits(&start), "the steps moved the weights");
        assert_eq!(bits(&a), bits(&b), "fused and burn's Adam differ");

        // burn's state into the fused optimiser, and back.
        let bytes = reference.into_bytes().unwrap();
        let mut resumed = ModuleOptimizer::from(FusedAdam::new()).from_bytes(bytes).unwrap();
        let a = run(a, &mut resumed, 10..13);
        let b = run(b, &mut reference, 10..13);
        assert_eq!(bits(&a), bits(&b), "a resumed fused optimiser differs from burn's");
        let mut back = burns().from_bytes(resumed.into_bytes().unwrap()).unwrap();
        let a = run(a, &mut back, 13..15);
        let b = run(b, &mut reference, 13..15);
        assert_eq!(bits(&a), bits(&b), "burn's Adam resumed from the fused state differs");
    }
}
