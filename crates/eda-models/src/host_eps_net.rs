//! An [`EpsNet`]'s weights on the host: a forward pass that keeps its tape, and the backward
//! pass of a loss given its gradient at the noise prediction, giving the parameter gradients
//! and the gradient at the noised actions (which a loss through a sampling chain, Diffusion-QL's,
//! carries to the step before). The input branches and the trunk are [`HostBdm`]'s passes; only
//! the head differs: `|A|` outputs on `silu(x_L)` instead of one energy (issue 26).
//!
//! The numbers agree with autodiff's to float rounding (tested here), not bit for bit.

use burn::module::ParamId;
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

use crate::eps_net::EpsNet;
use crate::host_bdm::{each_row, matmul, register, silu_first, HostBdm, HostForward};
use crate::row_passes::column_sums;
use crate::host_mlp::{host_values, HostLayer};
use crate::noising::NoisedBatch;

/// An [`EpsNet`]'s weights, copied to the host.
pub struct HostEpsNet {
    /// The input branches and trunk (its energy head is zeros and unused).
    body: HostBdm,
    head: HostLayer,
    hidden: usize,
}

/// A forward pass of a [`HostEpsNet`], with what its backward pass needs.
pub struct HostEpsForward {
    body: HostForward,
    /// `silu(x_L)`, the head's input.
    features: Vec<f32>,
    output: Vec<f32>,
}

impl HostEpsForward {
    /// The noise prediction, `[rows, |A|]` row-major.
    pub fn output(&self) -> &[f32] {
        &self.output
    }
}

impl HostEpsNet {
    /// A copy of `net`'s current weights.
    pub fn of(net: &EpsNet) -> Self {
        let config = &net.config().net;
        let unused_head = (vec![0.0f32; config.hidden], 0.0, (ParamId::new(), ParamId::new()));
        let body = HostBdm::from_parts(&net.inputs, &net.trunk, config.layer_norm_eps, unused_head);
        Self { body, head: HostLayer::of(&net.head), hidden: config.hidden }
    }

    /// `eps_theta(a_t, s, t)` on `rows` rows: actions `noised` `[rows, |A|]`, `states`
    /// `[rows, |S|]` (none for a state-free net), times `[rows]` and one dropout mask per block
    /// (`[rows, hidden]`; none for no dropout). Run it inside the rayon pool ([`crate::in_pool`]).
    pub fn forward(&self, rows: usize, noised: Vec<f32>, states: Option<Vec<f32>>, times: &[f32], masks: Option<Vec<Vec<f32>>>) -> HostEpsForward {
        let masks = masks.unwrap_or_else(|| self.body.host_masks(&[], rows));
        let body = self.body.forward(rows, noised, states, times, masks);
        let (x, sigmoid_x) = body.trunk_output();
        let features: Vec<f32> = x.iter().zip(sigmoid_x).map(|(x, s)| x * s).collect();
        let output = self.head.affine(&features, rows);
        HostEpsForward { body, features, output }
    }

    /// The backward pass of a loss whose gradient at the prediction is `output_bar`
    /// (`[rows, |A|]`): every parameter's gradient, added into `grads` (registered on the Flex
    /// device under the parameters' ids), and the gradient at the noised actions `[rows, |A|]`.
    /// Run it inside the rayon pool.
    pub fn backward(&self, forward: &HostEpsForward, output_bar: &[f32], grads: &mut GradientsParams) -> Vec<f32> {
        let (hidden, action_dim) = (self.hidden, self.head.d_out);
        let rows = forward.output.len() / action_dim;
        register(grads, self.head.ids.0, matmul(hidden, action_dim, rows, &forward.features, true, output_bar, false), [hidden, action_dim]);
        register(grads, self.head.ids.1, column_sums(output_bar, action_dim), [action_dim]);
        let mut x_bar = matmul(rows, hidden, action_dim, output_bar, false, &self.head.weight, true);
        let (x, sigmoid_x) = forward.body.trunk_output();
        each_row(&mut x_bar, hidden, |b, row| {
            let at = b * hidden..(b + 1) * hidden;
            row.iter_mut().zip(&x[at.clone()]).zip(&sigmoid_x[at]).for_each(|((g, x), s)| *g *= silu_first(*x, *s));
        });
        self.body.backward_to_actions(&forward.body, x_bar, grads)
    }

    /// (M4) with a direct noise prediction, `mean_b || eps_theta - eps_b ||^2` (as
    /// [`EpsNet::denoising_loss`]), and its gradients: diffusion BC's training step.
    pub fn denoising_loss_and_gradients(&self, batch: &NoisedBatch, masks: &[Option<Tensor<2>>]) -> (f64, GradientsParams) {
        let rows = batch.noised.dims()[0];
        let eps = host_values(batch.eps.clone());
        let masks = self.body.host_masks(masks, rows);
        let (noised, states, times) = (host_values(batch.noised.clone()), batch.states.clone().map(host_values), host_values(batch.t.clone()));
        crate::in_pool(|| {
            let forward = self.forward(rows, noised, states, &times, Some(masks));
            let (loss, output_bar) = squared_error_gradient(forward.output(), &eps, rows, true);
            let mut grads = GradientsParams::new();
            self.backward(&forward, &output_bar, &mut grads);
            (loss, grads)
        })
    }
}

/// `mean_b || prediction_b - target_b ||^2` (summed over each row when `row_sums`, as (M4);
/// else the mean over every entry) and its gradient at the prediction.
pub fn squared_error_gradient(prediction: &[f32], target: &[f32], rows: usize, row_sums: bool) -> (f64, Vec<f32>) {
    let scale = if row_sums { rows } else { prediction.len() } as f32;
    let mut loss = 0.0f64;
    let gradient = prediction
        .iter()
        .zip(target)
        .map(|(p, t)| {
            let d = p - t;
            loss += (d * d) as f64;
            2.0 * d / scale
        })
        .collect();
    (loss / scale as f64, gradient)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use crate::gradient_agreement::worst_relative_error;
    use crate::{standard_normal, EpsNetConfig, NetConfig};

    fn close(host: &[f32], autodiff: &[f32], tolerance: f32) -> bool {
        let scale = autodiff.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-12);
        host.len() == autodiff.len() && host.iter().zip(autodiff).all(|(a, b)| (a - b).abs() <= tolerance * scale)
    }

    /// Diffusion BC's step ((M4) with dropout) and `sum(r . eps_theta(a, s, t))` for fixed random
    /// `r` (what a loss through the chain hands each step): the host's loss, parameter gradients
    /// and gradient at the noised actions against autodiff's. A wrong head, a dropped block or
    /// a transposed product moves them by far more than the float rounding allowed.
    #[test]
    fn the_host_noise_predictions_backpropagate_as_autodiff() {
        let small = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.2, ..Default::default() };
        let state_free = NetConfig { action_dim: 2, state_dim: 0, state_width: 0, action_width: 12, fourier_features: 2, hidden: 16, blocks: 1, expansion: 2, ..Default::default() };
        for (net, seed) in [(small.clone(), 3), (NetConfig { layer_norm: false, ..small }, 4), (state_free, 5)] {
            let device = Device::flex().autodiff();
            let model = EpsNet::new(EpsNetConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap();
            let host = HostEpsNet::of(&model);
            let rows = 21;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let actions = standard_normal(rows, net.action_dim, &mut rng, &device);
            let states = (net.state_dim > 0).then(|| standard_normal(rows, net.state_dim, &mut rng, &device));

            let batch = NoisedBatch::draw(actions.clone(), states.clone(), &model.config().schedule, &mut rng);
            let masks = model.dropout_masks(rows, &mut rng, &device);
            let loss = model.denoising_loss(&batch, &masks);
            let reference = loss.clone().into_scalar::<f64>();
            let autodiff = GradientsParams::from_grads(loss.backward(), &model);
            let (host_loss, written) = host.denoising_loss_and_gradients(&batch, &masks);
            assert!((host_loss - reference).abs() <= 1e-5 * reference.abs(), "loss {host_loss} against {reference}");
            let worst = worst_relative_error(&model, &autodiff, &written);
            assert!(worst < 2e-5, "(M4): largest relative gradient error {worst:.2e} ({net:?})");

            let noised = actions.require_grad();
            let t = Tensor::<2>::from_data(TensorData::new((0..rows).map(|i| 0.05 + 0.9 * i as f32 / rows as f32).collect::<Vec<_>>(), [rows, 1]), &device);
            let r = standard_normal(rows, net.action_dim, &mut rng, &device);
            let prediction = model.forward(noised.clone(), states.clone(), t.clone(), &[]);
            let graph = (prediction.clone() * r.clone()).sum().backward();
            let noised_grad = host_values(noised.grad(&graph).unwrap());
            let autodiff = GradientsParams::from_grads(graph, &model);
            let mut written = GradientsParams::new();
            let noised_bar = crate::in_pool(|| {
                let forward = host.forward(rows, host_values(noised.clone()), states.map(host_values), &host_values(t), None);
                assert!(close(forward.output(), &host_values(prediction), 1e-5), "predictions");
                host.backward(&forward, &host_values(r), &mut written)
            });
            assert!(close(&noised_bar, &noised_grad, 2e-5), "gradient at the noised actions: {noised_bar:?} against {noised_grad:?}");
            let worst = worst_relative_error(&model, &autodiff, &written);
            assert!(worst < 2e-5, "sum(r eps): largest relative gradient error {worst:.2e} ({net:?})");
        }
    }
}
