//! Sizes of the diffusion networks (METHOD.md, "Reference architecture").
//!
//! The defaults are the reference locomotion sizes; [`NetConfig::toy`] gives the 2D-toy variant
//! (no state branch, a 224-wide action branch).

use serde::{Deserialize, Serialize};

use crate::ModelError;

/// Widths, depth and regularisation of the BDM / EpsNet trunk and its input branches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetConfig {
    /// |A|.
    pub action_dim: usize,
    /// |S|; 0 for a state-free (bandit) task, which drops the state branch.
    pub state_dim: usize,
    /// Width of the action branch `Linear(|A|, action_width)`.
    pub action_width: usize,
    /// Width of the state branch `Linear(|S|, state_width)`.
    pub state_width: usize,
    /// Number of Gaussian Fourier frequencies; the time features have twice as many values.
    pub fourier_features: usize,
    /// Standard deviation of the fixed Fourier frequencies.
    pub fourier_scale: f64,
    /// Width of the trunk; the concatenated branches must add up to it.
    pub hidden: usize,
    /// Number of residual blocks.
    pub blocks: usize,
    /// Inner width of a block, as a multiple of `hidden`.
    pub expansion: usize,
    /// Dropout at the input of each block (pretraining only).
    pub dropout: f64,
    /// LayerNorm inside each block.
    pub layer_norm: bool,
    /// LayerNorm's epsilon (PyTorch's default).
    pub layer_norm_eps: f64,
}

impl Default for NetConfig {
    fn default() -> Self {
        Self {
            action_dim: 6,
            state_dim: 17,
            action_width: 128,
            state_width: 96,
            fourier_features: 16,
            fourier_scale: 30.0,
            hidden: 256,
            blocks: 3,
            expansion: 4,
            dropout: 0.1,
            layer_norm: true,
            layer_norm_eps: 1e-5,
        }
    }
}

impl NetConfig {
    /// The 2D-toy network: no state branch, `Linear(2, 224)` beside the 32 time features.
    pub fn toy() -> Self {
        Self { action_dim: 2, state_dim: 0, action_width: 224, state_width: 0, ..Self::default() }
    }

    /// Width of the time branch (the Fourier features, then two 32-wide layers in the reference).
    pub fn time_width(&self) -> usize {
        2 * self.fourier_features
    }

    /// Checks that the branches fit the trunk and every size is usable.
    pub fn validate(&self) -> Result<(), ModelError> {
        let bad = |field: &str, why: String| Err(ModelError::Config { field: field.into(), why });
        if self.action_dim == 0 {
            return bad("action_dim", "must be at least 1".into());
        }
        if self.state_dim > 0 && self.state_width == 0 {
            return bad("state_width", "must be positive when state_dim > 0".into());
        }
        let state_width = if self.state_dim > 0 { self.state_width } else { 0 };
        let total = self.action_width + state_width + self.time_width();
        if total != self.hidden {
            return bad(
                "hidden",
                format!(
                    "the branches add up to {} (action {} + state {} + time {}), not {}",
                    total,
                    self.action_width,
                    state_width,
                    self.time_width(),
                    self.hidden
                ),
            );
        }
        if self.fourier_features == 0 || self.action_width == 0 || self.expansion == 0 {
            return bad("fourier_features/action_width/expansion", "must be positive".into());
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return bad("dropout", format!("{} is not in [0, 1)", self.dropout));
        }
        if !(self.fourier_scale.is_finite() && self.fourier_scale > 0.0) {
            return bad("fourier_scale", format!("{} is not a positive number", self.fourier_scale));
        }
        if !(self.layer_norm_eps.is_finite() && self.layer_norm_eps > 0.0) {
            return bad("layer_norm_eps", format!("{} is not a positive number", self.layer_norm_eps));
        }
        Ok(())
    }
}
