//! SiLU, `z * sigmoid(z)`, with its derivative for the explicit action-gradient.
//!
//! The sigmoid is `1 / (1 + exp(-z))` from two tensor ops: on Flex that is about 40 % faster
//! than burn's `sigmoid` (a branchy scalar kernel), and SiLU dominates the element-wise time of
//! the trunk. For very negative `z`, `exp(-z)` overflows to infinity and the sigmoid is exactly
//! 0, which is its correctly rounded value.

use burn::tensor::Tensor;

fn sigmoid(z: Tensor<2>) -> Tensor<2> {
    ((-z).exp() + 1.0).recip()
}

/// `silu(z)` and `silu'(z) = s + z s (1 - s)` with `s = sigmoid(z)`, sharing the sigmoid.
pub fn silu_with_derivative(z: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    let s = sigmoid(z.clone());
    let zs = z * s.clone();
    let derivative = s.clone() + zs.clone() * (s.neg() + 1.0);
    (zs, derivative)
}

/// `silu(z)` alone, for passes that need no gradient.
pub fn silu(z: Tensor<2>) -> Tensor<2> {
    z.clone() * sigmoid(z)
}
