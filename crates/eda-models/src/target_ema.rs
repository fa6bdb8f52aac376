//! Target networks: `target <- (1 - rate) target + rate online`, parameter by parameter.

use burn::module::{Module, ModuleMapper, Param};
use burn::tensor::Tensor;

use crate::parameter_move::flat_parameters;

/// Replaces each parameter by its moving average with the online one (same traversal order).
struct Average {
    online: std::vec::IntoIter<Tensor<1>>,
    rate: f64,
}

impl ModuleMapper for Average {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let online = self.online.next().expect("target and online modules have the same parameters");
        let rate = self.rate;
        param.map(|target| {
            let shape = target.shape();
            let target = target.detach();
            (target * (1.0 - rate) + online.reshape(shape.clone()) * rate).detach()
        })
    }
}

/// One soft update of `target` toward `online`, which must have the same structure (the
/// target keeps its own parameter ids, so an optimiser never confuses the two).
pub fn soft_update<M: Module>(target: M, online: &M, rate: f64) -> M {
    target.map(&mut Average { online: flat_parameters(online).into_iter(), rate })
}
