//! The residual MLP trunk of METHOD.md and its explicit input vector-Jacobian product.
//!
//! `x1 = Linear(x0)`, then blocks `x + Linear(SiLU(Linear(LayerNorm(Dropout(x)))))`, then SiLU.
//! The VJP runs the same layers backwards with ordinary tensor ops, so autodiff can
//! differentiate it once more for the parameters (DESIGN.md: burn has first-order autodiff only).

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::Rng;

use crate::activation::{silu, silu_with_derivative};
use crate::dense::Dense;
use crate::layer_norm::{LayerNorm, LayerNormCache};
use crate::net_config::NetConfig;

/// One residual block `x + down(SiLU(up(LayerNorm(Dropout(x)))))`.
#[derive(Module, Debug)]
pub struct ResidualBlock {
    pub(crate) norm: Option<LayerNorm>,
    pub(crate) up: Dense,
    pub(crate) down: Dense,
}

/// The trunk: an input layer, residual blocks, and a final SiLU.
#[derive(Module, Debug)]
pub struct Trunk {
    pub(crate) input: Dense,
    pub(crate) blocks: Vec<ResidualBlock>,
}

/// Per-block state the VJP needs.
#[derive(Debug, Clone)]
struct BlockCache {
    mask: Option<Tensor<2>>,
    norm: Option<LayerNormCache>,
    silu_derivative: Tensor<2>,
}

/// What [`Trunk::input_vjp`] needs from [`Trunk::forward_cached`].
#[derive(Debug, Clone)]
pub struct TrunkCache {
    blocks: Vec<BlockCache>,
    output_silu_derivative: Tensor<2>,
}

impl ResidualBlock {
    fn new(config: &NetConfig, rng: &mut impl Rng, device: &Device) -> Self {
        let inner = config.hidden * config.expansion;
        Self {
            norm: config.layer_norm.then(|| LayerNorm::new(config.hidden, config.layer_norm_eps, device)),
            up: Dense::new(config.hidden, inner, rng, device),
            down: Dense::new(inner, config.hidden, rng, device),
        }
    }
}

impl Trunk {
    /// A trunk sized by `config` (validated by the caller).
    pub fn new(config: &NetConfig, rng: &mut impl Rng, device: &Device) -> Self {
        let input = Dense::new(config.hidden, config.hidden, rng, device);
        let blocks = (0..config.blocks).map(|_| ResidualBlock::new(config, rng, device)).collect();
        Self { input, blocks }
    }

    /// Number of residual blocks (one dropout mask each).
    pub fn depth(&self) -> usize {
        self.blocks.len()
    }

    /// The forward pass without a cache. `masks[i]`, when given, is block `i`'s dropout mask
    /// (already scaled by `1 / (1 - p)`).
    pub fn forward(&self, x0: Tensor<2>, masks: &[Option<Tensor<2>>]) -> Tensor<2> {
        let mut x = self.input.forward(x0);
        for (i, block) in self.blocks.iter().enumerate() {
            let mut d = x.clone();
            if let Some(Some(mask)) = masks.get(i) {
                d = d * mask.clone();
            }
            if let Some(norm) = &block.norm {
                d = norm.forward(d);
            }
            x = x + block.down.forward(silu(block.up.forward(d)));
        }
        silu(x)
    }

    /// The forward pass and everything the input VJP needs.
    pub fn forward_cached(&self, x0: Tensor<2>, masks: &[Option<Tensor<2>>]) -> (Tensor<2>, TrunkCache) {
        let mut x = self.input.forward(x0);
        let mut caches = Vec::with_capacity(self.blocks.len());
        for (i, block) in self.blocks.iter().enumerate() {
            let mask = masks.get(i).cloned().flatten();
            let mut d = match &mask {
                Some(mask) => x.clone() * mask.clone(),
                None => x.clone(),
            };
            let mut norm_cache = None;
            if let Some(norm) = &block.norm {
                let (y, cache) = norm.forward_cached(d);
                d = y;
                norm_cache = Some(cache);
            }
            let (h, silu_derivative) = silu_with_derivative(block.up.forward(d));
            x = x + block.down.forward(h);
            caches.push(BlockCache { mask, norm: norm_cache, silu_derivative });
        }
        let (out, output_silu_derivative) = silu_with_derivative(x);
        (out, TrunkCache { blocks: caches, output_silu_derivative })
    }

    /// Given `g = dF/d(output)` (shape `[B, hidden]`, or `[1, hidden]` broadcast over the batch),
    /// returns `dF/d x0` restricted to the input columns `cols`.
    pub fn input_vjp(&self, cache: &TrunkCache, g_out: Tensor<2>, cols: core::ops::Range<usize>) -> Tensor<2> {
        let mut g = cache.output_silu_derivative.clone() * g_out;
        for (block, c) in self.blocks.iter().zip(&cache.blocks).rev() {
            let g_h = block.down.input_vjp(g.clone()) * c.silu_derivative.clone();
            let mut g_d = block.up.input_vjp(g_h);
            if let (Some(norm), Some(norm_cache)) = (&block.norm, &c.norm) {
                g_d = norm.input_vjp(norm_cache, g_d);
            }
            if let Some(mask) = &c.mask {
                g_d = g_d * mask.clone();
            }
            g = g + g_d;
        }
        self.input.input_vjp_columns(g, cols)
    }
}
