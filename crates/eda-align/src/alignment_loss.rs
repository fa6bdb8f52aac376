//! The alignment losses on the implicit reward `l_k = beta (f_pi - f_mu)` of K candidates per
//! state: EDA's value loss (M7), the paper's preference loss (M8), and the usual pairwise and
//! listwise preference forms (DPO on best/worst, Plackett-Luce, IPO) on the same logits.
//!
//! Every loss takes `logits` `[B, K]` (differentiable) and the candidates' values `q` `[B, K]`
//! (labels only, never differentiated) and returns the mean over the B states.

use burn::tensor::activation::{log_sigmoid, log_softmax, softmax};
use burn::tensor::{Int, Tensor};
use serde::{Deserialize, Serialize};

/// Which loss the aligner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LossKind {
    /// EDA's value loss (M7): soft labels `softmax(alpha q)`.
    Value,
    /// The paper's preference ablation (M8): a one-hot label on the best candidate.
    Preference,
    /// DPO on the best and the worst candidate.
    Dpo,
    /// Plackett-Luce over the full ranking by `q`.
    PlackettLuce,
    /// IPO on the best and the worst candidate.
    Ipo,
}

/// (M7) `l_k = beta * (f_pi(a_t^k) - f_mu(a_t^k))`.
pub fn implicit_logits(f_pi: Tensor<2>, f_mu: Tensor<2>, beta: f64) -> Tensor<2> {
    (f_pi - f_mu) * beta
}

/// (M7) `L = - sum_k softmax_k(alpha q) log softmax_k(l)`.
pub fn value_loss(logits: Tensor<2>, q: Tensor<2>, alpha: f64) -> Tensor<1> {
    let labels = softmax(q * alpha, 1);
    -(labels * log_softmax(logits, 1)).sum_dim(1).mean()
}

/// (M8) `L = - log softmax(l)[w]`, `w = argmax_k q` (the first of tied maxima).
pub fn preference_loss(logits: Tensor<2>, q: Tensor<2>) -> Tensor<1> {
    let k = q.dims()[1];
    let winner = q.argmax(1).squeeze_dim::<1>(1).one_hot::<2>(k).float();
    -(winner * log_softmax(logits, 1)).sum_dim(1).mean()
}

/// `l_w - l_l` for the best and the worst candidate of each state.
fn best_minus_worst(logits: Tensor<2>, q: Tensor<2>) -> Tensor<2> {
    let k = q.dims()[1];
    let best = q.clone().argmax(1).squeeze_dim::<1>(1).one_hot::<2>(k).float();
    let worst = q.argmin(1).squeeze_dim::<1>(1).one_hot::<2>(k).float();
    (logits * (best - worst)).sum_dim(1)
}

/// DPO on the best/worst pair: `- log sigmoid(l_w - l_l)`.
pub fn dpo_loss(logits: Tensor<2>, q: Tensor<2>) -> Tensor<1> {
    -log_sigmoid(best_minus_worst(logits, q)).mean()
}

/// IPO on the best/worst pair: `(l_w - l_l - 1 / (2 tau))^2`.
pub fn ipo_loss(logits: Tensor<2>, q: Tensor<2>, tau: f64) -> Tensor<1> {
    (best_minus_worst(logits, q) - 1.0 / (2.0 * tau)).square().mean()
}

/// Plackett-Luce over the ranking by `q`: with `s` the candidates in decreasing `q`,
/// `L = - sum_j (l_{s_j} - log sum_{i >= j} exp l_{s_i})`.
pub fn plackett_luce_loss(logits: Tensor<2>, q: Tensor<2>) -> Tensor<1> {
    let [_, k] = q.dims();
    let device = logits.device();
    let (_, order): (_, Tensor<2, Int>) = q.sort_descending_with_indices(1);
    let ranked = logits.gather(1, order);
    // Suffix log-sum-exp: exp(l - max) times a [K, K] matrix with ones where i >= j.
    let max = ranked.clone().max_dim(1).detach();
    let suffix_sums = (ranked.clone() - max.clone()).exp().matmul(Tensor::<2>::ones([k, k], &device).tril(0));
    let suffix_log_sum_exp = suffix_sums.log() + max;
    -(ranked - suffix_log_sum_exp).sum_dim(1).mean()
}

impl LossKind {
    /// The loss of this kind; `alpha` is used by the value loss, `ipo_tau` by IPO.
    pub fn loss(self, logits: Tensor<2>, q: Tensor<2>, alpha: f64, ipo_tau: f64) -> Tensor<1> {
        match self {
            LossKind::Value => value_loss(logits, q, alpha),
            LossKind::Preference => preference_loss(logits, q),
            LossKind::Dpo => dpo_loss(logits, q),
            LossKind::PlackettLuce => plackett_luce_loss(logits, q),
            LossKind::Ipo => ipo_loss(logits, q, ipo_tau),
        }
    }
}
