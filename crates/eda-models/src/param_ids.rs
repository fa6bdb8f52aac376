//! Deterministic parameter ids. burn draws a random id for every parameter, and the ids travel
//! in checkpoints and optimiser states, so two runs with the same seed would write different
//! bytes. Models renumber their parameters from their seed instead (weights are untouched).

use burn::module::{Module, ModuleMapper, Param, ParamId};
use burn::tensor::Tensor;

use crate::checkpoint::fnv1a64;

struct Renumber {
    salt: u64,
    next: u64,
}

impl ModuleMapper for Renumber {
    fn map_float<const D: usize>(&mut self, mut param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let key = [self.salt.to_le_bytes(), self.next.to_le_bytes()].concat();
        param.id = ParamId::from(fnv1a64(&key));
        self.next += 1;
        param
    }
}

/// `module` with parameter ids derived from `kind`, `seed` and each parameter's position: the
/// same for the same model and seed, distinct within the module.
pub fn with_seeded_ids<M: Module>(module: M, kind: &str, seed: u64) -> M {
    let salt = fnv1a64(kind.as_bytes()) ^ seed;
    module.map(&mut Renumber { salt, next: 0 })
}
