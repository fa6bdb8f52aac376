//! SiLU, `z * sigmoid(z)`, with its derivative for the explicit action-gradient.

use burn::tensor::{Tensor, activation::sigmoid};

/// `silu(z)` and `silu'(z) = s + z s (1 - s)` with `s = sigmoid(z)`, sharing the sigmoid.
pub fn silu_with_derivative(z: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    let s = sigmoid(z.clone());
    let zs = z * s.clone();
    let derivative = s.clone() + zs.clone() * (s.neg() + 1.0);
    (zs, derivative)
}

/// `silu(z)` alone, for passes that need no gradient.
pub fn silu(z: Tensor<2>) -> Tensor<2> {
    burn::tensor::activation::silu(z)
}
