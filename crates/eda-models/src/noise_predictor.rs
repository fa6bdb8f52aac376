//! The one trait the sampler needs: a noise prediction `eps_theta(a_t, s, t)`.

use burn::tensor::Tensor;

/// A diffusion model seen through its noise prediction. Both the [`crate::Bdm`] (through its
/// action-gradient, M3) and the plain [`crate::EpsNet`] implement it, so they share one sampler.
/// `Sync`, since the sampler solves pieces of a batch on several threads.
pub trait NoisePredictor: Sync {
    /// |A|.
    fn action_dim(&self) -> usize;
    /// |S|, 0 for a state-free model.
    fn state_dim(&self) -> usize;
    /// `eps_theta(a_t, s, t)` for `a_t` `[B, |A|]`, `s` `[B, |S|]` (None if state-free) and
    /// the time `t` shared by the whole batch; returns `[B, |A|]`.
    fn predict_noise(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: f64) -> Tensor<2>;
}
