//! The BDM's denoising loss (M4) and its parameter gradients, written out on host buffers: the
//! forward pass, the explicit action-gradient (the VJP of [`Bdm::energy_and_gradient`]), then
//! the backward pass through both. This is what burn's autodiff does with the same graph, as
//! one program (issue 26): no tensor per op, the element-wise work fused and spread over the
//! rayon pool by rows (burn-flex runs an element-wise op on one thread below 256k elements,
//! which left the second core idle between products), and each product a `gemm` call.
//!
//! The numbers agree with autodiff's to float rounding, not bit for bit: the sums run in
//! another order (tested against autodiff in this file).

use burn::module::ParamId;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use rayon::prelude::*;

use crate::bdm::Bdm;
use crate::inputs::InputBranches;
use crate::trunk::Trunk;
use crate::host_mlp::{host_values, product, product_into, HostLayer};
use crate::noising::NoisedBatch;
use crate::row_passes::column_sums;
use crate::wide_kernel::wide;

/// Rows per rayon task in the element-wise passes (256-row batches split into 16 tasks).
const ROWS_PER_TASK: usize = 16;

struct HostNorm {
    gamma: Vec<f32>,
    beta: Vec<f32>,
    ids: (ParamId, ParamId),
}

struct HostBlock {
    norm: Option<HostNorm>,
    up: HostLayer,
    down: HostLayer,
}

/// A [`Bdm`]'s weights, copied to the host.
pub struct HostBdm {
    action: HostLayer,
    state: Option<HostLayer>,
    frequencies: Vec<f32>,
    time_first: HostLayer,
    time_second: HostLayer,
    input: HostLayer,
    blocks: Vec<HostBlock>,
    /// The head's weight column `[hidden]` (its bias never reaches the loss).
    head: Vec<f32>,
    head_bias: f32,
    head_ids: (ParamId, ParamId),
    epsilon: f32,
}

/// A forward pass on host buffers, with what the action-gradient and the backward pass need.
pub struct HostForward {
    rows: usize,
    noised: Vec<f32>,
    states: Option<Vec<f32>>,
    fourier: Vec<f32>,
    y1: Vec<f32>,
    sigmoid_y1: Vec<f32>,
    h1: Vec<f32>,
    x0: Vec<f32>,
    tapes: Vec<BlockTape>,
    /// The trunk's last pre-activation `x_L` and its sigmoid.
    x: Vec<f32>,
    sigmoid_x: Vec<f32>,
    /// The energy `f`, one per row.
    energy: Vec<f32>,
}

impl HostForward {
    /// The energies `f(a_t, s, t)`, one per row.
    pub fn energy(&self) -> &[f32] {
        &self.energy
    }

    /// The trunk's last pre-activation `x_L` and its sigmoid, `[rows, hidden]` each.
    pub(crate) fn trunk_output(&self) -> (&[f32], &[f32]) {
        (&self.x, &self.sigmoid_x)
    }
}

/// The explicit action-gradient of a [`HostForward`], with what its adjoint needs.
pub struct HostActionGradient {
    /// `p_i = df/dx_i`, blocks' inputs first, `x_L` last.
    ps: Vec<Vec<f32>>,
    vjps: Vec<BlockVjp>,
    g_x0a: Vec<f32>,
    /// `df/da_t`, `[rows, |A|]` row-major.
    gradient: Vec<f32>,
}

impl HostActionGradient {
    /// `df/da_t`, `[rows, |A|]` row-major.
    pub fn gradient(&self) -> &[f32] {
        &self.gradient
    }
}

/// What the forward pass of one residual block keeps.
struct BlockTape {
    /// The dropout mask (ones without dropout).
    mask: Vec<f32>,
    /// LayerNorm's `xhat` and per-row `1 / std` (empty without LayerNorm).
    xhat: Vec<f32>,
    inv_std: Vec<f32>,
    /// The up-projection's input (LayerNorm's output, or the masked `x`).
    n: Vec<f32>,
    u: Vec<f32>,
    sigmoid_u: Vec<f32>,
    h: Vec<f32>,
}

/// What the explicit action-gradient of one block keeps.
struct BlockVjp {
    /// `k = p_{i+1} D^T`, `gu = k silu'(u)`, `gn = gu U^T`.
    k: Vec<f32>,
    gu: Vec<f32>,
    gn: Vec<f32>,
    /// LayerNorm's VJP: `v = gh - mean(gh) - xhat mean(gh xhat)` and that last mean, per row.
    v: Vec<f32>,
    mean_gh_xhat: Vec<f32>,
}

/// What the adjoint of the action-gradient hands to the backward pass of one block.
struct BlockAdjoint {
    u_bar: Vec<f32>,
    xhat_bar: Vec<f32>,
    inv_std_bar: Vec<f32>,
    grad_up: Vec<f32>,
    grad_down: Vec<f32>,
    grad_gamma: Vec<f32>,
}

/// The time branch's values on its rows (the backward pass reads all but `te`).
struct TimeEmbedding {
    fourier: Vec<f32>,
    y1: Vec<f32>,
    sigmoid_y1: Vec<f32>,
    h1: Vec<f32>,
    te: Vec<f32>,
}

/// The layer widths of a [`HostBdm`].
struct Widths {
    action_dim: usize,
    action: usize,
    state: usize,
    time: usize,
    hidden: usize,
    inner: usize,
}

/// Runs `work` on a thread of the rayon pool (the caller's, when it is one already, as inside a
/// run's worker pool): each parallel pass then starts from a worker, instead of handing work
/// over from outside the pool and sleeping until it is done, dozens of times a step.
pub fn in_pool<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| work())
}

/// (M4) `mean_b || -sigma_b g_b - eps_b ||^2` for action-gradients `g` `[rows, |A|]`, and its
/// gradient with respect to `g`.
fn denoising_loss_gradient(g: &[f32], sigma: &[f32], eps: &[f32], rows: usize) -> (f64, Vec<f32>) {
    let action_dim = g.len() / rows;
    let mut loss = 0.0f64;
    let mut g_bar = vec![0.0f32; g.len()];
    for b in 0..rows {
        for j in 0..action_dim {
            let i = b * action_dim + j;
            let residual = -sigma[b] * g[i] - eps[i];
            loss += (residual as f64).powi(2);
            g_bar[i] = 2.0 / rows as f32 * residual * -sigma[b];
        }
    }
    (loss / rows as f64, g_bar)
}

/// `1 / (1 + exp(-z))`, with an exp the compiler vectorises ([`exp`]).
#[inline(always)]
pub(crate) fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + exp(-z))
}

/// `exp(x)` in f32 without a libm call, so that loops over it vectorise: `x = n ln 2 + r` with
/// `|r| <= ln 2 / 2`, `exp(r)` from its Taylor polynomial of degree 7 (relative error under
/// 1e-8, below f32's rounding), times `2^n` built in the exponent bits. `x` is clamped to
/// `[-87, 88]`, where `2^n` stays a normal number: beyond it `exp` under- or overflows, and
/// the sigmoid is within 1e-38 of 0 or 1 either way.
#[inline(always)]
fn exp(x: f32) -> f32 {
    const LN_2_HIGH: f32 = 0.693_145_75;
    const LN_2_LOW: f32 = 1.428_606_8e-6;
    let x = x.clamp(-87.0, 88.0);
    // Round to nearest by adding and taking away 1.5 * 2^23 (`round_ties_even` is a libm call
    // on the baseline x86-64 target).
    const ROUND: f32 = 12_582_912.0;
    let n = (x * core::f32::consts::LOG2_E + ROUND) - ROUND;
    let r = (x - n * LN_2_HIGH) - n * LN_2_LOW;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    p * f32::from_bits(((n as i32 + 127) as u32) << 23)
}

/// `silu'(z)` from `s = sigmoid(z)`.
pub(crate) fn silu_first(z: f32, s: f32) -> f32 {
    s * (1.0 + z * (1.0 - s))
}

/// `silu''(z) = s (1 - s) (2 + z (1 - 2 s))` from `s = sigmoid(z)`.
fn silu_second(z: f32, s: f32) -> f32 {
    s * (1.0 - s) * (2.0 + z * (1.0 - 2.0 * s))
}

/// `lhs [m, k] x rhs [k, n]`, an operand flagged `_t` being stored transposed (row-major
/// `[k, m]` or `[n, k]`).
pub(crate) fn matmul(m: usize, n: usize, k: usize, lhs: &[f32], lhs_t: bool, rhs: &[f32], rhs_t: bool) -> Vec<f32> {
    let (lhs_rs, lhs_cs) = if lhs_t { (1, m as isize) } else { (k as isize, 1) };
    let (rhs_rs, rhs_cs) = if rhs_t { (1, k as isize) } else { (n as isize, 1) };
    product(m, n, k, lhs, lhs_rs, lhs_cs, rhs, rhs_rs, rhs_cs)
}

#[allow(clippy::too_many_arguments)]
fn matmul_into(dst: &mut [f32], accumulate: bool, m: usize, n: usize, k: usize, lhs: &[f32], lhs_t: bool, rhs: &[f32], rhs_t: bool) {
    let (lhs_rs, lhs_cs) = if lhs_t { (1, m as isize) } else { (k as isize, 1) };
    let (rhs_rs, rhs_cs) = if rhs_t { (1, k as isize) } else { (n as isize, 1) };
    product_into(m, n, k, dst, accumulate, lhs, lhs_rs, lhs_cs, rhs, rhs_rs, rhs_cs);
}

/// Runs `f(row, out_row)` over the `width`-wide rows of `out`, spread over the rayon pool.
pub(crate) fn each_row(out: &mut [f32], width: usize, f: impl Fn(usize, &mut [f32]) + Sync + Send) {
    out.par_chunks_mut(width).with_min_len(ROWS_PER_TASK).enumerate().for_each(|(b, row)| wide(|| f(b, row)));
}

/// The sum over rows of `x * y`, element by element.
fn column_dot(x: &[f32], y: &[f32], width: usize) -> Vec<f32> {
    let mut sums = vec![0.0f32; width];
    for (xr, yr) in x.chunks_exact(width).zip(y.chunks_exact(width)) {
        for ((acc, a), b) in sums.iter_mut().zip(xr).zip(yr) {
            *acc += a * b;
        }
    }
    sums
}

/// Columns `cols` of a `width`-wide row-major matrix, as a matrix of their own.
fn columns(x: &[f32], width: usize, cols: core::ops::Range<usize>) -> Vec<f32> {
    x.chunks_exact(width).flat_map(|row| row[cols.clone()].iter().copied()).collect()
}

/// LayerNorm's VJP on one row, less its `1 / std` factor: `v = gamma gn`, then in place
/// `v - mean(v) - xhat mean(v xhat)`; returns `mean(v xhat)`, which the adjoint reads.
fn norm_vjp_row(gamma: &[f32], gn: &[f32], xhat: &[f32], v: &mut [f32]) -> f32 {
    v.iter_mut().zip(gn.iter().zip(gamma)).for_each(|(v, (g, gamma))| *v = g * gamma);
    let (c1, c2) = (mean(v), mean_product(v, xhat));
    v.iter_mut().zip(xhat).for_each(|(v, xhat)| *v = *v - c1 - xhat * c2);
    c2
}

fn mean(x: &[f32]) -> f32 {
    x.iter().sum::<f32>() / x.len() as f32
}

fn mean_product(x: &[f32], y: &[f32]) -> f32 {
    x.iter().zip(y).map(|(a, b)| a * b).sum::<f32>() / x.len() as f32
}

impl HostLayer {
    /// `x W + b` for `rows` rows of `x`.
    pub(crate) fn affine(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let mut y = matmul(rows, self.d_out, self.d_in, x, false, &self.weight, false);
        each_row(&mut y, self.d_out, |_, row| row.iter_mut().zip(&self.bias).for_each(|(y, b)| *y += b));
        y
    }
}

/// Registers `values` as `id`'s gradient, added to one already there (a parameter that several
/// passes reach, as every step of Diffusion-QL's chain reaches its net's).
pub(crate) fn register<const D: usize>(grads: &mut GradientsParams, id: ParamId, mut values: Vec<f32>, shape: [usize; D]) {
    if let Some(earlier) = grads.remove::<D>(id) {
        values.iter_mut().zip(earlier.into_data().iter::<f32>()).for_each(|(v, e)| *v += e);
    }
    grads.register(id, Tensor::<D>::from_data(TensorData::new(values, shape), &Device::flex()));
}

impl HostBdm {
    /// A copy of `bdm`'s current weights.
    pub fn of(bdm: &Bdm) -> Self {
        let (head_weight, head_bias) = bdm.head.params();
        let head = (host_values(head_weight.val()), host_values(head_bias.val())[0], (head_weight.id, head_bias.id));
        Self::from_parts(&bdm.inputs, &bdm.trunk, bdm.config().net.layer_norm_eps, head)
    }

    /// The input branches and trunk of a diffusion net, with the energy head `(weight column,
    /// bias, ids)`: zeros for a net whose own head reads the trunk ([`crate::HostEpsNet`]).
    pub(crate) fn from_parts(branches: &InputBranches, trunk: &Trunk, layer_norm_eps: f64, (head, head_bias, head_ids): (Vec<f32>, f32, (ParamId, ParamId))) -> Self {
        let blocks = trunk
            .blocks
            .iter()
            .map(|block| HostBlock {
                norm: block.norm.as_ref().map(|norm| HostNorm {
                    gamma: host_values(norm.gamma.val()),
                    beta: host_values(norm.beta.val()),
                    ids: (norm.gamma.id, norm.beta.id),
                }),
                up: HostLayer::of(&block.up),
                down: HostLayer::of(&block.down),
            })
            .collect();
        Self {
            action: HostLayer::of(&branches.action),
            state: branches.state.as_ref().map(HostLayer::of),
            frequencies: host_values(branches.time.frequencies.val()),
            time_first: HostLayer::of(&branches.time.first),
            time_second: HostLayer::of(&branches.time.second),
            input: HostLayer::of(&trunk.input),
            blocks,
            head,
            head_bias,
            head_ids,
            epsilon: layer_norm_eps as f32,
        }
    }

    /// (M4) The denoising loss of `batch` with dropout `masks` (as [`Bdm::denoising_loss`]), and
    /// its gradient with respect to every parameter that reaches it, registered on the Flex
    /// device under the parameters' ids (for [`crate::Adam::apply`]).
    pub fn denoising_loss_and_gradients(&self, batch: &NoisedBatch, masks: &[Option<Tensor<2>>]) -> (f64, GradientsParams) {
        let rows = batch.noised.dims()[0];
        let noised = host_values(batch.noised.clone());
        let states = batch.states.clone().map(host_values);
        let times = host_values(batch.t.clone());
        let sigma = host_values(batch.sigma.clone());
        let eps = host_values(batch.eps.clone());
        let masks = self.host_masks(masks, rows);
        in_pool(|| {
            let forward = self.forward(rows, noised, states, &times, masks);
            let gradient = self.action_gradient(&forward);
            let (loss, g_a_bar) = denoising_loss_gradient(gradient.gradient(), &sigma, &eps, rows);
            (loss, self.backward(&forward, Some((&gradient, &g_a_bar)), None))
        })
    }

    /// One dropout mask per block on the host, `[rows, hidden]` each: `masks`' where given, ones
    /// elsewhere (all ones for none).
    pub(crate) fn host_masks(&self, masks: &[Option<Tensor<2>>], rows: usize) -> Vec<Vec<f32>> {
        let ones = || vec![1.0f32; rows * self.input.d_out];
        (0..self.blocks.len()).map(|i| masks.get(i).cloned().flatten().map_or_else(ones, host_values)).collect()
    }

    /// (M3) `eps_theta = -sigma df/da_t` for `rows` actions `noised` `[rows, |A|]` (and their
    /// states) at one time `t`, without dropout: a sampler's step. Unlike [`forward`](Self::forward)
    /// it keeps only what the action-gradient reads (`silu'(u)`, LayerNorm's `xhat` and `1 / std`),
    /// and the time embedding, the same for every row, is formed once.
    pub fn noise(&self, rows: usize, noised: &[f32], states: Option<&[f32]>, t: f32, sigma: f32) -> Vec<f32> {
        let Widths { time: time_width, hidden, inner, .. } = self.widths();
        in_pool(|| {
            let mut fourier = vec![0.0f32; time_width];
            self.fourier_row(t, &mut fourier);
            let TimeEmbedding { te, .. } = self.time_embedding(fourier, 1);
            let za = self.action.affine(noised, rows);
            let zs = self.state_features(states, rows);
            let mut x = self.input.affine(&self.trunk_input(rows, &za, zs.as_deref(), &te), rows);
            // Per block: silu'(u), and LayerNorm's xhat and 1 / std where it has one.
            let mut kept = Vec::with_capacity(self.blocks.len());
            for block in &self.blocks {
                let (xhat, inv_std, n) = match &block.norm {
                    Some(norm) => self.norm_forward(norm, &x, rows, hidden),
                    None => (Vec::new(), Vec::new(), x.clone()),
                };
                let mut h = block.up.affine(&n, rows);
                let mut slope = vec![0.0f32; h.len()];
                h.par_chunks_mut(inner).zip(slope.par_chunks_mut(inner)).with_min_len(ROWS_PER_TASK).for_each(|(h, slope)| {
                    wide(|| {
                        for (h, slope) in h.iter_mut().zip(slope.iter_mut()) {
                            let s = sigmoid(*h);
                            *slope = silu_first(*h, s);
                            *h *= s;
                        }
                    })
                });
                let down = &block.down;
                matmul_into(&mut x, true, rows, hidden, inner, &h, false, &down.weight, false);
                each_row(&mut x, hidden, |_, row| row.iter_mut().zip(&down.bias).for_each(|(x, b)| *x += b));
                kept.push((slope, xhat, inv_std));
            }
            // The action-gradient: p = df/dx from the head down, then the input branches.
            let mut p = x;
            each_row(&mut p, hidden, |_, row| {
                for (p, w) in row.iter_mut().zip(&self.head) {
                    *p = silu_first(*p, sigmoid(*p)) * w;
                }
            });
            let mut v = Vec::new();
            for (block, (slope, xhat, inv_std)) in self.blocks.iter().zip(&kept).rev() {
                let mut gu = matmul(rows, inner, hidden, &p, false, &block.down.weight, true);
                gu.par_chunks_mut(inner).zip(slope.par_chunks(inner)).with_min_len(ROWS_PER_TASK).for_each(|(gu, slope)| {
                    wide(|| gu.iter_mut().zip(slope).for_each(|(g, s)| *g *= s))
                });
                let gn = matmul(rows, hidden, inner, &gu, false, &block.up.weight, true);
                match &block.norm {
                    Some(norm) => {
                        v.resize(rows * hidden, 0.0);
                        p.par_chunks_mut(hidden).zip(v.par_chunks_mut(hidden)).enumerate().with_min_len(ROWS_PER_TASK).for_each(|(b, (p, v))| {
                            let at = b * hidden..(b + 1) * hidden;
                            norm_vjp_row(&norm.gamma, &gn[at.clone()], &xhat[at], v);
                            let r = inv_std[b];
                            p.iter_mut().zip(v.iter()).for_each(|(p, v)| *p += r * v);
                        })
                    }
                    None => p.iter_mut().zip(&gn).for_each(|(p, g)| *p += g),
                }
            }
            let (_, mut eps) = self.through_action_branch(rows, &p);
            eps.iter_mut().for_each(|g| *g *= -sigma);
            eps
        })
    }

    /// The Fourier features `[sin(2 pi w t), cos(2 pi w t)]` of one time, into `row`.
    fn fourier_row(&self, t: f32, row: &mut [f32]) {
        let features = self.frequencies.len();
        let two_pi = (2.0 * core::f64::consts::PI) as f32;
        for (j, w) in self.frequencies.iter().enumerate() {
            let phase = t * w * two_pi;
            row[j] = phase.sin();
            row[features + j] = phase.cos();
        }
    }

    /// The time branch on `rows` rows of Fourier features: `te = Linear(silu(Linear(fourier)))`.
    fn time_embedding(&self, fourier: Vec<f32>, rows: usize) -> TimeEmbedding {
        let y1 = self.time_first.affine(&fourier, rows);
        let sigmoid_y1: Vec<f32> = y1.iter().map(|&z| sigmoid(z)).collect();
        let h1: Vec<f32> = y1.iter().zip(&sigmoid_y1).map(|(z, s)| z * s).collect();
        let te = self.time_second.affine(&h1, rows);
        TimeEmbedding { fourier, y1, sigmoid_y1, h1, te }
    }

    /// The state branch's features, none for a state-free model.
    fn state_features(&self, states: Option<&[f32]>, rows: usize) -> Option<Vec<f32>> {
        match (&self.state, states) {
            (Some(layer), Some(s)) => Some(layer.affine(s, rows)),
            (None, _) => None,
            (Some(_), None) => panic!("this model has a state branch: pass states"),
        }
    }

    /// The trunk's input rows `[z_a, z_s, te]`, with `te` one row per input row, or one row for all.
    fn trunk_input(&self, rows: usize, za: &[f32], zs: Option<&[f32]>, te: &[f32]) -> Vec<f32> {
        let Widths { action: action_width, state: state_width, time: time_width, hidden, .. } = self.widths();
        let shared = te.len() == time_width;
        let mut x0 = vec![0.0f32; rows * hidden];
        each_row(&mut x0, hidden, |b, row| {
            row[..action_width].copy_from_slice(&za[b * action_width..(b + 1) * action_width]);
            if let Some(zs) = zs {
                row[action_width..action_width + state_width].copy_from_slice(&zs[b * state_width..(b + 1) * state_width]);
            }
            let t = if shared { 0 } else { b };
            row[action_width + state_width..].copy_from_slice(&te[t * time_width..(t + 1) * time_width]);
        });
        x0
    }

    /// `df/da_t` from `p_0 = df/dx_0`, through the trunk input's action rows (`df/dz_a`, which
    /// the adjoint also reads) and then the action branch: `(df/dz_a, df/da_t)`.
    fn through_action_branch(&self, rows: usize, p0: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let Widths { action_dim, action: action_width, hidden, .. } = self.widths();
        let input_action_rows = &self.input.weight[..action_width * hidden];
        let g_x0a = matmul(rows, action_width, hidden, p0, false, input_action_rows, true);
        let gradient = matmul(rows, action_dim, action_width, &g_x0a, false, &self.action.weight, true);
        (g_x0a, gradient)
    }

    fn widths(&self) -> Widths {
        let state_width = self.state.as_ref().map_or(0, |l| l.d_out);
        Widths {
            action_dim: self.action.d_in,
            action: self.action.d_out,
            state: state_width,
            time: 2 * self.frequencies.len(),
            hidden: self.input.d_out,
            inner: self.blocks.first().map_or(0, |b| b.up.d_out),
        }
    }

    /// The forward pass on `rows` rows: actions `noised` `[rows, |A|]`, `states` `[rows, |S|]`
    /// (none for a state-free model), times `[rows]`, one dropout mask per block (ones for
    /// none). Run it inside the rayon pool ([`HostBdm::denoising_loss_and_gradients`] does).
    pub fn forward(&self, rows: usize, noised: Vec<f32>, states: Option<Vec<f32>>, times: &[f32], masks: Vec<Vec<f32>>) -> HostForward {
        let Widths { time: time_width, hidden, inner, .. } = self.widths();

        // The forward pass: input branches `[Linear(a), Linear(s), time(t)]`, then the trunk.
        let za = self.action.affine(&noised, rows);
        let zs = self.state_features(states.as_deref(), rows);
        let mut fourier = vec![0.0f32; rows * time_width];
        each_row(&mut fourier, time_width, |b, row| self.fourier_row(times[b], row));
        let TimeEmbedding { fourier, y1, sigmoid_y1, h1, te } = self.time_embedding(fourier, rows);
        let x0 = self.trunk_input(rows, &za, zs.as_deref(), &te);
        let mut x = self.input.affine(&x0, rows);
        let mut tapes = Vec::with_capacity(self.blocks.len());
        for (block, mask) in self.blocks.iter().zip(masks) {
            let mut d = x.clone();
            d.par_iter_mut().zip(mask.par_iter()).with_min_len(ROWS_PER_TASK * hidden).for_each(|(d, m)| *d *= m);
            let (xhat, inv_std, n) = match &block.norm {
                Some(norm) => self.norm_forward(norm, &d, rows, hidden),
                None => (Vec::new(), Vec::new(), d),
            };
            let mut u = block.up.affine(&n, rows);
            let mut sigmoid_u = vec![0.0f32; u.len()];
            let mut h = vec![0.0f32; u.len()];
            u.par_chunks_mut(inner)
                .zip(sigmoid_u.par_chunks_mut(inner))
                .zip(h.par_chunks_mut(inner))
                .with_min_len(ROWS_PER_TASK)
                .for_each(|((u, s), h)| {
                    wide(|| {
                        for ((u, s), h) in u.iter().zip(s.iter_mut()).zip(h.iter_mut()) {
                            *s = sigmoid(*u);
                            *h = u * *s;
                        }
                    })
                });
            let mut next = matmul(rows, hidden, inner, &h, false, &block.down.weight, false);
            each_row(&mut next, hidden, |b, row| {
                let x = &x[b * hidden..(b + 1) * hidden];
                for j in 0..hidden {
                    row[j] += x[j] + block.down.bias[j];
                }
            });
            x = next;
            tapes.push(BlockTape { mask, xhat, inv_std, n, u, sigmoid_u, h });
        }
        let mut sigmoid_x = vec![0.0f32; x.len()];
        sigmoid_x.par_chunks_mut(hidden).zip(x.par_chunks(hidden)).with_min_len(ROWS_PER_TASK).for_each(|(s, x)| wide(|| s.iter_mut().zip(x).for_each(|(s, x)| *s = sigmoid(*x))));
        let energy: Vec<f32> = x
            .par_chunks(hidden)
            .zip(sigmoid_x.par_chunks(hidden))
            .map(|(x, s)| x.iter().zip(s).zip(&self.head).map(|((x, s), w)| x * s * w).sum::<f32>() + self.head_bias)
            .collect();
        HostForward { rows, noised, states, fourier, y1, sigmoid_y1, h1, x0, tapes, x, sigmoid_x, energy }
    }

    /// The energies `f(a_t, s, t)` alone, without dropout: [`forward`](Self::forward) keeping
    /// no tape, for a model whose gradients are not wanted (the frozen behavior model of an
    /// alignment step). The same arithmetic, so the same bits. Run it inside the rayon pool.
    pub fn energy(&self, rows: usize, noised: &[f32], states: Option<&[f32]>, times: &[f32]) -> Vec<f32> {
        let Widths { time: time_width, hidden, inner, .. } = self.widths();
        let za = self.action.affine(noised, rows);
        let zs = self.state_features(states, rows);
        let mut fourier = vec![0.0f32; rows * time_width];
        each_row(&mut fourier, time_width, |b, row| self.fourier_row(times[b], row));
        let TimeEmbedding { te, .. } = self.time_embedding(fourier, rows);
        let mut x = self.input.affine(&self.trunk_input(rows, &za, zs.as_deref(), &te), rows);
        for block in &self.blocks {
            let n = match &block.norm {
                Some(norm) => self.norm_forward(norm, &x, rows, hidden).2,
                None => x.clone(),
            };
            let mut h = block.up.affine(&n, rows);
            h.par_chunks_mut(inner).with_min_len(ROWS_PER_TASK).for_each(|h| wide(|| h.iter_mut().for_each(|u| *u *= sigmoid(*u))));
            let mut next = matmul(rows, hidden, inner, &h, false, &block.down.weight, false);
            each_row(&mut next, hidden, |b, row| {
                for ((next, x), bias) in row.iter_mut().zip(&x[b * hidden..(b + 1) * hidden]).zip(&block.down.bias) {
                    *next += x + bias;
                }
            });
            x = next;
        }
        x.par_chunks(hidden).map(|x| x.iter().zip(&self.head).map(|(x, w)| x * sigmoid(*x) * w).sum::<f32>() + self.head_bias).collect()
    }

    /// The explicit action-gradient `df/da_t` of a forward pass (the VJP of
    /// [`Bdm::energy_and_gradient`]), with `p_i = df/dx_i` kept for its adjoint.
    pub fn action_gradient(&self, forward: &HostForward) -> HostActionGradient {
        let Widths { hidden, inner, .. } = self.widths();
        let HostForward { rows, tapes, x, sigmoid_x, .. } = forward;
        let rows = *rows;
        let mut p_last = vec![0.0f32; rows * hidden];
        each_row(&mut p_last, hidden, |b, row| {
            for j in 0..hidden {
                let i = b * hidden + j;
                row[j] = silu_first(x[i], sigmoid_x[i]) * self.head[j];
            }
        });
        let mut ps = vec![p_last];
        let mut vjps = Vec::with_capacity(self.blocks.len());
        for (block, tape) in self.blocks.iter().zip(tapes).rev() {
            let p_next = ps.last().expect("p of the block above");
            let k = matmul(rows, inner, hidden, p_next, false, &block.down.weight, true);
            let mut gu = vec![0.0f32; k.len()];
            each_row(&mut gu, inner, |b, row| {
                let at = b * inner..(b + 1) * inner;
                for (((gu, k), u), s) in row.iter_mut().zip(&k[at.clone()]).zip(&tape.u[at.clone()]).zip(&tape.sigmoid_u[at]) {
                    *gu = k * silu_first(*u, *s);
                }
            });
            let gn = matmul(rows, hidden, inner, &gu, false, &block.up.weight, true);
            let mut p = p_next.clone();
            let mut v = Vec::new();
            let mut mean_gh_xhat = Vec::new();
            match &block.norm {
                Some(norm) => {
                    v = vec![0.0f32; rows * hidden];
                    mean_gh_xhat = vec![0.0f32; rows];
                    p.par_chunks_mut(hidden)
                        .zip(v.par_chunks_mut(hidden))
                        .zip(mean_gh_xhat.par_iter_mut())
                        .enumerate()
                        .with_min_len(ROWS_PER_TASK)
                        .for_each(|(b, ((p, v), c2))| {
                            let at = b * hidden..(b + 1) * hidden;
                            *c2 = norm_vjp_row(&norm.gamma, &gn[at.clone()], &tape.xhat[at.clone()], v);
                            let r = tape.inv_std[b];
                            for ((p, m), v) in p.iter_mut().zip(&tape.mask[at]).zip(v.iter()) {
                                *p += m * r * v;
                            }
                        });
                }
                None => each_row(&mut p, hidden, |b, row| {
                    for j in 0..hidden {
                        let i = b * hidden + j;
                        row[j] += tape.mask[i] * gn[i];
                    }
                }),
            }
            ps.push(p);
            vjps.push(BlockVjp { k, gu, gn, v, mean_gh_xhat });
        }
        ps.reverse();
        vjps.reverse();
        let (g_x0a, gradient) = self.through_action_branch(rows, &ps[0]);
        HostActionGradient { ps, vjps, g_x0a, gradient }
    }

    /// The parameter gradients of a loss given its gradients at the action-gradient
    /// (`gradient_bar`, `[rows, |A|]`, with the [`HostActionGradient`] it came from) and at the
    /// energies (`energy_bar`, one per row), either or both; registered on the Flex device
    /// under the parameters' ids (for [`crate::Adam::apply`]). A parameter the loss does not
    /// reach gets none, as with autodiff. Run it inside the rayon pool.
    pub fn backward(&self, forward: &HostForward, through_gradient: Option<(&HostActionGradient, &[f32])>, energy_bar: Option<&[f32]>) -> GradientsParams {
        let Widths { action_dim, action: action_width, hidden, inner, .. } = self.widths();
        let HostForward { rows, tapes, x, sigmoid_x, .. } = forward;
        let rows = *rows;
        let mut grads = GradientsParams::new();
        let mut grad_action = vec![0.0f32; action_dim * action_width];
        let mut grad_input = vec![0.0f32; hidden * hidden];
        let mut grad_head = vec![0.0f32; hidden];
        let mut x_bar = vec![0.0f32; rows * hidden];
        let mut adjoints: Vec<Option<BlockAdjoint>> = (0..self.blocks.len()).map(|_| None).collect();

        // The adjoint of the action-gradient, from the action branch up to the head.
        if let Some((HostActionGradient { ps, vjps, g_x0a, .. }, g_a_bar)) = through_gradient {
        let input_action_rows = &self.input.weight[..action_width * hidden];
        matmul_into(&mut grad_action, false, action_dim, action_width, rows, g_a_bar, true, g_x0a, false);
        let g_x0a_bar = matmul(rows, action_width, action_dim, g_a_bar, false, &self.action.weight, false);
        matmul_into(&mut grad_input[..action_width * hidden], false, action_width, hidden, rows, &g_x0a_bar, true, &ps[0], false);
        let mut p_bar = matmul(rows, hidden, action_width, &g_x0a_bar, false, input_action_rows, false);
        for (i, (block, (tape, vjp))) in self.blocks.iter().zip(tapes.iter().zip(vjps)).enumerate() {
            let mut gn_bar = vec![0.0f32; rows * hidden];
            let mut xhat_bar = Vec::new();
            let mut inv_std_bar = Vec::new();
            let mut grad_gamma = Vec::new();
            match &block.norm {
                Some(norm) => {
                    xhat_bar = vec![0.0f32; rows * hidden];
                    inv_std_bar = vec![0.0f32; rows];
                    let mut gh_bar = vec![0.0f32; rows * hidden];
                    gn_bar
                        .par_chunks_mut(hidden)
                        .zip(gh_bar.par_chunks_mut(hidden))
                        .zip(xhat_bar.par_chunks_mut(hidden))
                        .zip(inv_std_bar.par_iter_mut())
                        .enumerate()
                        .with_min_len(ROWS_PER_TASK)
                        .for_each(|(b, (((gn_bar, gh_bar), xhat_bar), r_bar))| {
                            let at = b * hidden..(b + 1) * hidden;
                            let (xhat, v, gn) = (&tape.xhat[at.clone()], &vjp.v[at.clone()], &vjp.gn[at.clone()]);
                            let r = tape.inv_std[b];
                            // gd = r v with gd_bar = mask p_bar; v_bar = r gd_bar goes to gh_bar first.
                            let (mask, p_bar) = (&tape.mask[at.clone()], &p_bar[at]);
                            let v_bar = &mut *gh_bar;
                            for j in 0..hidden {
                                v_bar[j] = r * mask[j] * p_bar[j];
                            }
                            *r_bar = mean_product(v_bar, v) * hidden as f32 / r;
                            let mean_v_bar = mean(v_bar);
                            let mean_v_bar_xhat = mean_product(v_bar, xhat);
                            let c2 = vjp.mean_gh_xhat[b];
                            for j in 0..hidden {
                                xhat_bar[j] = -c2 * v_bar[j] - gn[j] * norm.gamma[j] * mean_v_bar_xhat;
                                v_bar[j] = v_bar[j] - mean_v_bar - xhat[j] * mean_v_bar_xhat;
                                gn_bar[j] = v_bar[j] * norm.gamma[j];
                            }
                        });
                    grad_gamma = column_dot(&gh_bar, &vjp.gn, hidden);
                }
                None => each_row(&mut gn_bar, hidden, |b, row| {
                    for j in 0..hidden {
                        let i = b * hidden + j;
                        row[j] = tape.mask[i] * p_bar[i];
                    }
                }),
            }
            let gu_bar = matmul(rows, inner, hidden, &gn_bar, false, &block.up.weight, false);
            let grad_up = matmul(hidden, inner, rows, &gn_bar, true, &vjp.gu, false);
            let mut k_bar = vec![0.0f32; rows * inner];
            let mut u_bar = vec![0.0f32; rows * inner];
            k_bar.par_chunks_mut(inner).zip(u_bar.par_chunks_mut(inner)).enumerate().with_min_len(ROWS_PER_TASK).for_each(|(b, (k_bar, u_bar))| {
                let at = b * inner..(b + 1) * inner;
                let inputs = gu_bar[at.clone()].iter().zip(&vjp.k[at.clone()]).zip(&tape.u[at.clone()]).zip(&tape.sigmoid_u[at]);
                wide(|| {
                    for ((k_bar, u_bar), (((gu_bar, k), z), s)) in k_bar.iter_mut().zip(u_bar.iter_mut()).zip(inputs) {
                        *k_bar = gu_bar * silu_first(*z, *s);
                        *u_bar = gu_bar * k * silu_second(*z, *s);
                    }
                })
            });
            // p_{i+1} = ... feeds both p_i (identity) and k = p_{i+1} D^T.
            matmul_into(&mut p_bar, true, rows, hidden, inner, &k_bar, false, &block.down.weight, false);
            let grad_down = matmul(inner, hidden, rows, &k_bar, true, &ps[i + 1], false);
            adjoints[i] = Some(BlockAdjoint { u_bar, xhat_bar, inv_std_bar, grad_up, grad_down, grad_gamma });
        }
        let silu_first_x: Vec<f32> = x.iter().zip(sigmoid_x).map(|(&z, &s)| silu_first(z, s)).collect();
        grad_head = column_dot(&p_bar, &silu_first_x, hidden);
        each_row(&mut x_bar, hidden, |b, row| {
            for j in 0..hidden {
                let i = b * hidden + j;
                row[j] = p_bar[i] * self.head[j] * silu_second(x[i], sigmoid_x[i]);
            }
        });
        }

        // The energy's own path: f = silu(x_L) . w + c.
        if let Some(f_bar) = energy_bar {
            for (b, f_bar) in f_bar.iter().enumerate() {
                for j in 0..hidden {
                    let i = b * hidden + j;
                    grad_head[j] += x[i] * sigmoid_x[i] * f_bar;
                }
            }
            register(&mut grads, self.head_ids.1, vec![f_bar.iter().sum::<f32>()], [1]);
            each_row(&mut x_bar, hidden, |b, row| {
                for j in 0..hidden {
                    let i = b * hidden + j;
                    row[j] += f_bar[b] * self.head[j] * silu_first(x[i], sigmoid_x[i]);
                }
            });
        }
        register(&mut grads, self.head_ids.0, grad_head, [hidden, 1]);
        self.backward_from(forward, x_bar, adjoints, (grad_action, grad_input), &mut grads);
        grads
    }

    /// The backward pass below the head from `x_bar` (the loss's gradient at `x_L`) without an
    /// action-gradient: every gradient below the head added into `grads`, and the gradient at the
    /// noised actions, `[rows, |A|]` (for a net whose own head reads the trunk).
    pub(crate) fn backward_to_actions(&self, forward: &HostForward, x_bar: Vec<f32>, grads: &mut GradientsParams) -> Vec<f32> {
        let Widths { action_dim, action: action_width, hidden, .. } = self.widths();
        let no_adjoints = (0..self.blocks.len()).map(|_| None).collect();
        let za_bar = self.backward_from(forward, x_bar, no_adjoints, (vec![0.0f32; action_dim * action_width], vec![0.0f32; hidden * hidden]), grads);
        matmul(forward.rows, action_dim, action_width, &za_bar, false, &self.action.weight, true)
    }

    /// The backward pass through the forward pass below the head, from `x_bar`, the loss's
    /// gradient at the trunk's last pre-activation `x_L`, seeded by the action-gradient's block
    /// `adjoints` (all None without one) and its partial gradients of the action branch's and the
    /// trunk input's weights (zeros without one). Registers every gradient below the head into
    /// `grads` (added to any already there) and returns the gradient at the action branch's
    /// output `z_a`, `[rows, action width]`.
    fn backward_from(&self, forward: &HostForward, mut x_bar: Vec<f32>, adjoints: Vec<Option<BlockAdjoint>>, (mut grad_action, mut grad_input): (Vec<f32>, Vec<f32>), grads: &mut GradientsParams) -> Vec<f32> {
        let Widths { action_dim, action: action_width, state: state_width, time: time_width, hidden, inner } = self.widths();
        let HostForward { rows, noised, states, fourier, y1, sigmoid_y1, h1, x0, tapes, .. } = forward;
        let rows = *rows;
        for (block, (tape, adjoint)) in self.blocks.iter().zip(tapes.iter().zip(adjoints)).rev() {
            let h_bar = matmul(rows, inner, hidden, &x_bar, false, &block.down.weight, true);
            let (mut u_bar, mut grad_up, mut grad_down, mut grad_gamma, xhat_bar, inv_std_bar) = match adjoint {
                Some(a) => (a.u_bar, a.grad_up, a.grad_down, a.grad_gamma, Some(a.xhat_bar), Some(a.inv_std_bar)),
                None => (vec![0.0f32; rows * inner], vec![0.0f32; hidden * inner], vec![0.0f32; inner * hidden], vec![0.0f32; hidden], None, None),
            };
            matmul_into(&mut grad_down, true, inner, hidden, rows, &tape.h, true, &x_bar, false);
            let grad_down_bias = column_sums(&x_bar, hidden);
            each_row(&mut u_bar, inner, |b, row| {
                let at = b * inner..(b + 1) * inner;
                for (((u_bar, h_bar), u), s) in row.iter_mut().zip(&h_bar[at.clone()]).zip(&tape.u[at.clone()]).zip(&tape.sigmoid_u[at]) {
                    *u_bar += h_bar * silu_first(*u, *s);
                }
            });
            matmul_into(&mut grad_up, true, hidden, inner, rows, &tape.n, true, &u_bar, false);
            let grad_up_bias = column_sums(&u_bar, inner);
            let n_bar = matmul(rows, hidden, inner, &u_bar, false, &block.up.weight, true);
            let d_bar = match &block.norm {
                Some(norm) => {
                    column_dot(&n_bar, &tape.xhat, hidden).iter().zip(grad_gamma.iter_mut()).for_each(|(g, acc)| *acc += g);
                    register(grads, norm.ids.0, grad_gamma, [hidden]);
                    register(grads, norm.ids.1, column_sums(&n_bar, hidden), [hidden]);
                    let mut d_bar = vec![0.0f32; rows * hidden];
                    each_row(&mut d_bar, hidden, |b, row| {
                        let at = b * hidden..(b + 1) * hidden;
                        let (xhat, n_bar) = (&tape.xhat[at.clone()], &n_bar[at.clone()]);
                        // The whole of xhat_bar first, in the output row.
                        for j in 0..hidden {
                            row[j] = n_bar[j] * norm.gamma[j];
                        }
                        if let Some(xhat_bar) = &xhat_bar {
                            row.iter_mut().zip(&xhat_bar[at]).for_each(|(v, x)| *v += x);
                        }
                        let (m1, m2) = (mean(row), mean_product(row, xhat));
                        let r = tape.inv_std[b];
                        // r = (var + eps)^(-1/2) is also read by the action-gradient: dr/dd = -r^2 xhat / H.
                        let through_r = inv_std_bar.as_ref().map_or(0.0, |r_bar| r_bar[b]) * r * r / hidden as f32;
                        for j in 0..hidden {
                            row[j] = r * (row[j] - m1 - xhat[j] * m2) - through_r * xhat[j];
                        }
                    });
                    d_bar
                }
                None => n_bar,
            };
            each_row(&mut x_bar, hidden, |b, row| {
                for j in 0..hidden {
                    let i = b * hidden + j;
                    row[j] += tape.mask[i] * d_bar[i];
                }
            });
            register(grads, block.up.ids.0, grad_up, [hidden, inner]);
            register(grads, block.up.ids.1, grad_up_bias, [inner]);
            register(grads, block.down.ids.0, grad_down, [inner, hidden]);
            register(grads, block.down.ids.1, grad_down_bias, [hidden]);
        }
        matmul_into(&mut grad_input, true, hidden, hidden, rows, x0, true, &x_bar, false);
        register(grads, self.input.ids.0, grad_input, [hidden, hidden]);
        register(grads, self.input.ids.1, column_sums(&x_bar, hidden), [hidden]);
        let x0_bar = matmul(rows, hidden, hidden, &x_bar, false, &self.input.weight, true);

        // The input branches.
        let za_bar = columns(&x0_bar, hidden, 0..action_width);
        matmul_into(&mut grad_action, true, action_dim, action_width, rows, noised, true, &za_bar, false);
        register(grads, self.action.ids.0, grad_action, [action_dim, action_width]);
        register(grads, self.action.ids.1, column_sums(&za_bar, action_width), [action_width]);
        if let (Some(layer), Some(s)) = (&self.state, states) {
            let zs_bar = columns(&x0_bar, hidden, action_width..action_width + state_width);
            register(grads, layer.ids.0, matmul(layer.d_in, state_width, rows, s, true, &zs_bar, false), [layer.d_in, state_width]);
            register(grads, layer.ids.1, column_sums(&zs_bar, state_width), [state_width]);
        }
        let te_bar = columns(&x0_bar, hidden, action_width + state_width..hidden);
        let second = &self.time_second;
        register(grads, second.ids.0, matmul(time_width, time_width, rows, h1, true, &te_bar, false), [time_width, time_width]);
        register(grads, second.ids.1, column_sums(&te_bar, time_width), [time_width]);
        let h1_bar = matmul(rows, time_width, time_width, &te_bar, false, &second.weight, true);
        let y1_bar: Vec<f32> = h1_bar.iter().zip(y1.iter().zip(sigmoid_y1.iter())).map(|(g, (&z, &s))| g * silu_first(z, s)).collect();
        let first = &self.time_first;
        register(grads, first.ids.0, matmul(time_width, time_width, rows, fourier, true, &y1_bar, false), [time_width, time_width]);
        register(grads, first.ids.1, column_sums(&y1_bar, time_width), [time_width]);
        za_bar
    }

    /// LayerNorm's forward pass by rows: `xhat`, `1 / std` per row, and `gamma xhat + beta`.
    fn norm_forward(&self, norm: &HostNorm, d: &[f32], rows: usize, hidden: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let mut xhat = vec![0.0f32; rows * hidden];
        let mut inv_std = vec![0.0f32; rows];
        let mut n = vec![0.0f32; rows * hidden];
        xhat.par_chunks_mut(hidden)
            .zip(n.par_chunks_mut(hidden))
            .zip(inv_std.par_iter_mut())
            .enumerate()
            .with_min_len(ROWS_PER_TASK)
            .for_each(|(b, ((xhat, n), r))| {
                wide(|| {
                    let d = &d[b * hidden..(b + 1) * hidden];
                    let mu = mean(d);
                    let var = d.iter().map(|v| (v - mu) * (v - mu)).sum::<f32>() / hidden as f32;
                    *r = 1.0 / (var + self.epsilon).sqrt();
                    for (((xhat, n), d), (gamma, beta)) in xhat.iter_mut().zip(n.iter_mut()).zip(d).zip(norm.gamma.iter().zip(&norm.beta)) {
                        *xhat = (d - mu) * *r;
                        *n = gamma * *xhat + beta;
                    }
                })
            });
        (xhat, inv_std, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{standard_normal, BdmConfig, NetConfig, NoisePredictor};
    use crate::gradient_agreement::worst_relative_error;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn check(net: NetConfig, rows: usize, seed: u64) {
        let device = Device::flex().autodiff();
        let bdm = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let actions = standard_normal(rows, net.action_dim, &mut rng, &device);
        let states = (net.state_dim > 0).then(|| standard_normal(rows, net.state_dim, &mut rng, &device));
        let batch = NoisedBatch::draw(actions, states, &bdm.config().schedule, &mut rng);
        let masks = bdm.dropout_masks(rows, &mut rng, &device);

        let loss = bdm.denoising_loss(&batch, &masks);
        let reference_loss = loss.clone().into_scalar::<f64>();
        let autodiff = GradientsParams::from_grads(loss.backward(), &bdm);
        let (host_loss, host) = HostBdm::of(&bdm).denoising_loss_and_gradients(&batch, &masks);

        assert!((host_loss - reference_loss).abs() <= 1e-5 * reference_loss.abs(), "loss {host_loss} against autodiff's {reference_loss}");
        let worst = worst_relative_error(&bdm, &autodiff, &host);
        assert!(worst < 2e-5, "largest relative gradient error {worst:.2e} ({net:?})");
    }

    /// Parameter gradients of `sum(c f) + sum(d g)` (energies `f`, action-gradients `g`, fixed
    /// random weights `c` and `d`; either term alone when the other is off), against autodiff.
    fn check_seeds(net: NetConfig, rows: usize, seed: u64, energy: bool, gradient: bool) {
        let device = Device::flex().autodiff();
        let bdm = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let actions = standard_normal(rows, net.action_dim, &mut rng, &device);
        let states = (net.state_dim > 0).then(|| standard_normal(rows, net.state_dim, &mut rng, &device));
        let t = Tensor::<2>::from_data(TensorData::new((0..rows).map(|i| 0.05 + 0.9 * i as f32 / rows as f32).collect::<Vec<_>>(), [rows, 1]), &device);
        let c = standard_normal(rows, 1, &mut rng, &device);
        let d = standard_normal(rows, net.action_dim, &mut rng, &device);

        let (f, g) = bdm.energy_and_gradient(actions.clone(), states.clone(), t.clone(), &[]);
        let mut loss = Tensor::<1>::zeros([1], &device);
        if energy {
            loss = loss + (f.clone() * c.clone()).sum();
        }
        if gradient {
            loss = loss + (g.clone() * d.clone()).sum();
        }
        let autodiff = GradientsParams::from_grads(loss.backward(), &bdm);

        let host = HostBdm::of(&bdm);
        let ones = vec![vec![1.0f32; rows * net.hidden]; net.blocks];
        let (c, d) = (host_values(c), host_values(d));
        let written = in_pool(|| {
            let forward = host.forward(rows, host_values(actions), states.map(host_values), &host_values(t), ones);
            let action_gradient = host.action_gradient(&forward);
            let close = |a: &[f32], b: Vec<f32>| a.iter().zip(&b).all(|(a, b)| (a - b).abs() <= 1e-5 * (1.0 + b.abs()));
            assert!(close(forward.energy(), host_values(f)), "energies");
            assert!(close(action_gradient.gradient(), host_values(g)), "action-gradients");
            host.backward(&forward, gradient.then_some((&action_gradient, &d[..])), energy.then_some(&c[..]))
        });
        let worst = worst_relative_error(&bdm, &autodiff, &written);
        assert!(worst < 2e-5, "largest relative gradient error {worst:.2e} (energy {energy}, gradient {gradient})");
    }

    #[test]
    fn the_energy_and_action_gradient_paths_backpropagate_as_autodiff() {
        let small = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.0, ..Default::default() };
        check_seeds(small.clone(), 23, 5, true, false);
        check_seeds(small.clone(), 23, 6, true, true);
        check_seeds(NetConfig { layer_norm: false, ..small }, 23, 7, true, true);
    }

    #[test]
    fn the_samplers_noise_on_the_host_is_the_tensor_paths() {
        // `predict_noise` on plain Flex goes through the host; `Bdm::noise` stays on tensors.
        let device = Device::flex();
        let small = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, ..Default::default() };
        for (net, seed) in [
            (small.clone(), 8),
            (NetConfig { layer_norm: false, ..small }, 9),
            (NetConfig { action_dim: 2, state_dim: 0, state_width: 0, action_width: 12, fourier_features: 2, hidden: 16, blocks: 1, expansion: 2, ..Default::default() }, 10),
            (NetConfig::default(), 11),
        ] {
            let bdm = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let rows = crate::bdm::HOST_NOISE_ROWS + 5;
            let actions = standard_normal(rows, net.action_dim, &mut rng, &device);
            let states = (net.state_dim > 0).then(|| standard_normal(rows, net.state_dim, &mut rng, &device));
            for t in [0.02, 0.5, 0.97] {
                let sigma = bdm.config().schedule.sigma(t);
                let times = Tensor::<2>::full([rows, 1], t as f32, &device);
                let reference = host_values(bdm.noise(actions.clone(), states.clone(), times, Tensor::full([rows, 1], sigma as f32, &device), &[]));
                let host = host_values(bdm.predict_noise(actions.clone(), states.clone(), t));
                let worst = reference.iter().zip(&host).fold(0.0f32, |m, (a, b)| m.max((a - b).abs() / (1.0 + a.abs())));
                assert!(worst < 1e-5, "t = {t}: largest difference {worst:.2e} ({net:?})");
            }
        }
    }

    #[test]
    fn the_tape_free_energies_are_the_forward_passes_bit_for_bit() {
        let device = Device::flex();
        let small = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.0, ..Default::default() };
        for (net, seed) in [
            (small.clone(), 12),
            (NetConfig { layer_norm: false, ..small }, 13),
            (NetConfig { action_dim: 2, state_dim: 0, state_width: 0, action_width: 12, fourier_features: 2, hidden: 16, blocks: 1, expansion: 2, dropout: 0.0, ..Default::default() }, 14),
            (NetConfig { dropout: 0.0, ..NetConfig::default() }, 15),
        ] {
            let host = HostBdm::of(&Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap());
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let rows = 70;
            let noised = host_values(standard_normal(rows, net.action_dim, &mut rng, &device));
            let states = (net.state_dim > 0).then(|| host_values(standard_normal(rows, net.state_dim, &mut rng, &device)));
            let times: Vec<f32> = (0..rows).map(|i| 0.01 + 0.98 * i as f32 / rows as f32).collect();
            let masks = vec![vec![1.0f32; rows * net.hidden]; net.blocks];
            let (forward, lean) = in_pool(|| (host.forward(rows, noised.clone(), states.clone(), &times, masks), host.energy(rows, &noised, states.as_deref(), &times)));
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lean), bits(forward.energy()), "{net:?}");
        }
    }

    #[test]
    fn the_vectorised_exp_is_exp_to_f32_rounding() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -87.0 + 175.0 * i as f64 / 200_000.0;
            worst = worst.max(((exp(x as f32) as f64) / (x as f32 as f64).exp() - 1.0).abs());
        }
        assert!(worst < 3e-7, "largest relative error {worst:.2e}");
        assert_eq!(sigmoid(-200.0), 1.0 / (1.0 + 88.0f32.exp()), "clamped far out");
        assert_eq!(sigmoid(200.0), 1.0);
    }

    #[test]
    fn the_written_out_gradients_are_autodiffs() {
        let small = NetConfig { action_dim: 3, state_dim: 5, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, ..Default::default() };
        // With LayerNorm and dropout (the pretraining case), without either, and state-free.
        check(small.clone(), 37, 1);
        check(NetConfig { layer_norm: false, dropout: 0.0, ..small.clone() }, 37, 2);
        check(NetConfig { state_dim: 0, state_width: 0, action_width: 14, ..small }, 20, 3);
        // The reference sizes, with products on the rayon pool.
        check(NetConfig::default(), 64, 4);
    }
}
