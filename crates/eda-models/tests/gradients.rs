//! The explicit action-gradient and the second-order parameter gradient of (M4), checked
//! against burn's autodiff and central finite differences, in f64.

use std::sync::OnceLock;

use burn::tensor::{Device, FloatDType, Tensor, TensorData};
use eda_models::{Bdm, BdmConfig, NetConfig, NoisedBatch, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A flex device whose default float type is f64 (set once for this test process).
fn device() -> Device {
    static DEVICE: OnceLock<Device> = OnceLock::new();
    DEVICE
        .get_or_init(|| {
            let mut device = Device::flex();
            device.configure(FloatDType::F64).expect("configure f64 before any tensor exists");
            device
        })
        .clone()
}

fn tensor(values: &[f64], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f64> {
    t.into_data().convert::<f64>().try_to_vec::<f64>().unwrap()
}

fn small_net(state_dim: usize, layer_norm: bool) -> NetConfig {
    NetConfig {
        action_dim: 3,
        state_dim,
        action_width: 6,
        state_width: if state_dim > 0 { 4 } else { 0 },
        fourier_features: 3,
        fourier_scale: 2.0,
        hidden: if state_dim > 0 { 16 } else { 12 },
        blocks: 2,
        expansion: 2,
        dropout: 0.0,
        layer_norm,
        layer_norm_eps: 1e-5,
    }
}

fn random(rows: usize, cols: usize, seed: u64, device: &Device) -> Tensor<2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    eda_models::standard_normal(rows, cols, &mut rng, device).cast(FloatDType::F64)
}

#[test]
fn device_really_is_f64() {
    let t = Tensor::<2>::zeros([2, 2], &device());
    assert_eq!(t.dtype(), burn::tensor::DType::F64);
    let ad = Tensor::<2>::zeros([2, 2], &device().autodiff());
    assert_eq!(ad.dtype(), burn::tensor::DType::F64);
}

/// Both the locomotion-shaped (state branch) and the toy-shaped (state-free) network, each with
/// and without LayerNorm.
fn configurations() -> Vec<BdmConfig> {
    [(5, true), (5, false), (0, true)]
        .into_iter()
        .map(|(state_dim, layer_norm)| BdmConfig { net: small_net(state_dim, layer_norm), schedule: VpSchedule::default() })
        .collect()
}

struct Inputs {
    actions: Tensor<2>,
    states: Option<Tensor<2>>,
    t: Tensor<2>,
}

fn inputs(config: &BdmConfig, rows: usize, device: &Device) -> Inputs {
    let net = &config.net;
    let actions = random(rows, net.action_dim, 1, device);
    let states = (net.state_dim > 0).then(|| random(rows, net.state_dim, 2, device));
    let times: Vec<f64> = (0..rows).map(|i| 0.05 + 0.9 * i as f64 / rows as f64).collect();
    Inputs { actions, states, t: tensor(&times, rows, 1, device) }
}

fn assert_close(name: &str, got: &[f64], want: &[f64], rel: f64) {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().map(|w| w.abs()).fold(0.0, f64::max).max(1e-12);
    let worst = got.iter().zip(want).map(|(g, w)| (g - w).abs() / scale).fold(0.0, f64::max);
    println!("{name}: max relative error {worst:.3e} (scale {scale:.3e})");
    assert!(worst < rel, "{name}: relative error {worst:e} >= {rel:e}");
}

#[test]
fn explicit_action_gradient_matches_autodiff_and_finite_differences() {
    let device = device();
    for (k, config) in configurations().into_iter().enumerate() {
        let model = Bdm::new(config.clone(), 7 + k as u64, &device).unwrap();
        let x = inputs(&config, 8, &device);
        let (_, explicit) = model.energy_and_gradient(x.actions.clone(), x.states.clone(), x.t.clone(), &[]);
        let explicit = values(explicit);

        // burn's own input gradient of sum(f).
        let ad = device.clone().autodiff();
        let ad_model = Bdm::new(config.clone(), 7 + k as u64, &ad).unwrap();
        let actions = x.actions.clone().autodiff().require_grad();
        let energy = ad_model.energy(actions.clone(), x.states.clone().map(|s| s.autodiff()), x.t.clone().autodiff());
        let grads = energy.sum().backward();
        let autodiff = values(actions.grad(&grads).unwrap());
        let autodiff_check = (explicit.clone(), autodiff);

        // Central finite differences of f, one action coordinate at a time.
        let base = values(x.actions.clone());
        let [rows, cols] = x.actions.dims();
        let h = 1e-5;
        let mut fd = vec![0.0; rows * cols];
        for i in 0..rows * cols {
            let mut plus = base.clone();
            let mut minus = base.clone();
            plus[i] += h;
            minus[i] -= h;
            let f = |v: &[f64]| values(model.energy(tensor(v, rows, cols, &device), x.states.clone(), x.t.clone()));
            let (fp, fm) = (f(&plus), f(&minus));
            fd[i] = (fp[i / cols] - fm[i / cols]) / (2.0 * h);
        }
        // burn's own input gradient is the least exact of the three (about 2e-8 on the state-free
        // LayerNorm net, where the explicit VJP is at 3e-11 of finite differences).
        assert_close(&format!("config {k}: autodiff vs finite differences"), &autodiff_check.1, &fd, 1e-6);
        assert_close(&format!("config {k}: explicit vs finite differences"), &explicit, &fd, 1e-7);
        assert_close(&format!("config {k}: explicit vs autodiff"), &autodiff_check.0, &autodiff_check.1, 1e-6);
    }
}

/// Collects one parameter tensor (by visiting order) with its gradient.
struct Collect<'a> {
    grads: &'a burn::tensor::Gradients,
    found: Vec<(Vec<usize>, Vec<f64>, Option<Vec<f64>>)>,
}

impl burn::module::ModuleVisitor for Collect<'_> {
    fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
        let value = param.val();
        let grad = value.grad(self.grads).map(values);
        self.found.push((value.dims().to_vec(), values(value), grad));
    }
}

/// Adds `delta` to element `index` of the `which`-th parameter tensor.
struct Nudge {
    which: usize,
    index: usize,
    delta: f64,
    seen: usize,
}

impl burn::module::ModuleMapper for Nudge {
    fn map_float<const D: usize>(&mut self, param: burn::module::Param<Tensor<D>>) -> burn::module::Param<Tensor<D>> {
        let hit = self.seen == self.which;
        self.seen += 1;
        if !hit {
            return param;
        }
        let (index, delta) = (self.index, self.delta);
        param.map(|t| {
            let shape = t.dims();
            let device = t.device();
            let mut v = values(t);
            v[index] += delta;
            Tensor::from_data(TensorData::new(v, shape), &device)
        })
    }
}

#[test]
fn parameter_gradient_of_m4_through_the_action_gradient_matches_finite_differences() {
    use burn::module::Module;
    let ad = device().autodiff();
    for (k, config) in configurations().into_iter().enumerate() {
        let model = Bdm::new(config.clone(), 11 + k as u64, &ad).unwrap();
        let x = inputs(&config, 6, &ad);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let batch = NoisedBatch::draw(x.actions.clone(), x.states.clone(), &config.schedule, &mut rng);
        let loss = |m: &Bdm| values(m.denoising_loss(&batch, &[]))[0];

        let grads = model.denoising_loss(&batch, &[]).backward();
        let mut collect = Collect { grads: &grads, found: Vec::new() };
        model.visit(&mut collect);
        let mut checked = 0;
        let mut worst: f64 = 0.0;
        let mut pick = ChaCha8Rng::seed_from_u64(k as u64);
        let mut without_grad = 0;
        for (which, (shape, value, grad)) in collect.found.iter().enumerate() {
            let Some(grad) = grad else {
                // Only two tensors get no gradient: the fixed Fourier frequencies, and the
                // energy head's bias, which (M3) cannot see (its finite difference is zero).
                without_grad += 1;
                if shape.as_slice() != [1, config.net.fourier_features] {
                    let plus = model.clone().map(&mut Nudge { which, index: 0, delta: 1e-3, seen: 0 });
                    assert!((loss(&plus) - loss(&model)).abs() < 1e-12, "param {which} {shape:?} has no gradient but matters");
                }
                continue;
            };
            for _ in 0..3 {
                let index = rand::Rng::random_range(&mut pick, 0..value.len());
                let h = 1e-6;
                let plus = model.clone().map(&mut Nudge { which, index, delta: h, seen: 0 });
                let minus = model.clone().map(&mut Nudge { which, index, delta: -h, seen: 0 });
                let fd = (loss(&plus) - loss(&minus)) / (2.0 * h);
                let err = (grad[index] - fd).abs() / fd.abs().max(1e-3);
                worst = worst.max(err);
                checked += 1;
                assert!(err < 1e-5, "config {k}, param {which}[{index}]: autodiff {} vs fd {fd}", grad[index]);
            }
        }
        println!("config {k}: {checked} parameter entries checked, worst relative error {worst:.2e}; {without_grad} tensors without gradient");
        assert_eq!(without_grad, 2, "the Fourier frequencies and the head bias");
        assert!(checked >= 30);
    }
}
