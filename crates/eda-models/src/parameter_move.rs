//! Moves of a model's parameters, for diagnostics: how far one model lies from another, and a
//! move of chosen sizes in random directions. Together they tell whether a model breaks under
//! any small move or only under a particular one (e.g. an alignment's first steps).
//!
//! Every float parameter counts, also one that is never trained (the BDM's Fourier
//! frequencies, of scale 30, which a move of 1e-3 shifts by a negligible 3e-5 relative).

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::{Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::ModelError;

/// A module's float parameters, flattened, in traversal order.
pub(crate) fn flat_parameters<M: Module>(module: &M) -> Vec<Tensor<1>> {
    struct Flatten(Vec<Tensor<1>>);
    impl ModuleVisitor for Flatten {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let value = param.val().detach();
            let len = value.shape().num_elements();
            self.0.push(value.reshape([len]));
        }
    }
    let mut flatten = Flatten(Vec::new());
    module.visit(&mut flatten);
    flatten.0
}

fn host_values(module: &impl Module) -> Vec<Vec<f32>> {
    flat_parameters(module).into_iter().map(|t| t.into_data().convert::<f32>().try_into_vec::<f32>().expect("f32 after convert")).collect()
}

/// The size of the move between two models of one structure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MoveSize {
    /// Root mean square of the per-parameter moves.
    pub rms: f64,
    /// The largest move of one parameter.
    pub max_abs: f64,
    /// Scalar parameters compared.
    pub parameters: usize,
}

fn same_structure(from: &[Vec<f32>], to: &[Vec<f32>]) -> Result<(), ModelError> {
    let shape = |v: &[Vec<f32>]| v.iter().map(Vec::len).collect::<Vec<_>>();
    if shape(from) != shape(to) {
        return Err(ModelError::Shape { what: "parameter move".into(), expected: format!("parameters of sizes {:?}", shape(from)), got: shape(to) });
    }
    Ok(())
}

/// How far `to` lies from `from`, parameter by parameter.
pub fn parameter_move<M: Module>(from: &M, to: &M) -> Result<MoveSize, ModelError> {
    let (from, to) = (host_values(from), host_values(to));
    same_structure(&from, &to)?;
    let (mut squares, mut max_abs, mut parameters) = (0.0f64, 0.0f64, 0usize);
    for (a, b) in from.iter().flatten().zip(to.iter().flatten()) {
        let d = (*b as f64 - *a as f64).abs();
        squares += d * d;
        max_abs = max_abs.max(d);
        parameters += 1;
    }
    Ok(MoveSize { rms: (squares / parameters.max(1) as f64).sqrt(), max_abs, parameters })
}

/// Adds `size_i * (+1 or -1)` to each parameter, signs drawn in traversal order.
struct SignedMove {
    sizes: std::vec::IntoIter<Vec<f32>>,
    rng: ChaCha8Rng,
}

impl ModuleMapper for SignedMove {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let sizes = self.sizes.next().expect("one size list per parameter");
        let rng = &mut self.rng;
        param.map(|value| {
            let (shape, device) = (value.shape(), value.device());
            let values = value.into_data().convert::<f32>().try_into_vec::<f32>().expect("f32 after convert");
            let moved: Vec<f32> = values.iter().zip(&sizes).map(|(v, s)| if rng.random::<bool>() { v + s } else { v - s }).collect();
            Tensor::from_data(TensorData::new(moved, shape), &device)
        })
    }
}

/// `module` with every parameter moved by `size`, each in a random direction (seeded).
pub fn random_sign_move<M: Module>(module: M, size: f64, seed: u64) -> M {
    let sizes: Vec<Vec<f32>> = flat_parameters(&module).iter().map(|p| vec![size as f32; p.shape().num_elements()]).collect();
    module.map(&mut SignedMove { sizes: sizes.into_iter(), rng: ChaCha8Rng::seed_from_u64(seed) })
}

/// `from` moved by the sizes of the move from `from` to `to`, each in a random direction:
/// the same per-parameter magnitudes as that move, none of its direction.
pub fn sign_randomised_move<M: Module>(from: M, to: &M, seed: u64) -> Result<M, ModelError> {
    let (a, b) = (host_values(&from), host_values(to));
    same_structure(&a, &b)?;
    let sizes: Vec<Vec<f32>> = a.iter().zip(&b).map(|(a, b)| a.iter().zip(b).map(|(a, b)| (b - a).abs()).collect()).collect();
    Ok(from.map(&mut SignedMove { sizes: sizes.into_iter(), rng: ChaCha8Rng::seed_from_u64(seed) }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bdm, BdmConfig, NetConfig};
    use burn::tensor::Device;

    fn bdm(seed: u64) -> Bdm {
        let net = NetConfig { action_dim: 2, state_dim: 3, action_width: 8, state_width: 4, fourier_features: 4, hidden: 20, blocks: 1, ..NetConfig::default() };
        Bdm::new(BdmConfig { net, ..BdmConfig::default() }, seed, &Device::default()).unwrap()
    }

    /// A random-sign move of size e moves every parameter by exactly e (up to f32 rounding),
    /// so its RMS and largest move are e; the signs are balanced and reproducible by seed.
    #[test]
    fn a_random_sign_move_has_the_size_it_was_given() {
        let model = bdm(0);
        let moved = random_sign_move(model.clone(), 1e-3, 7);
        let size = parameter_move(&model, &moved).unwrap();
        assert!((size.rms - 1e-3).abs() < 1e-5 && (size.max_abs - 1e-3).abs() < 1e-5, "{size:?}");
        let ups: usize = host_values(&model).iter().flatten().zip(host_values(&moved).iter().flatten()).filter(|(a, b)| b > a).count();
        let share = ups as f64 / size.parameters as f64;
        // Binomial(n, 1/2): the share lies within 5 standard errors of a half.
        assert!((share - 0.5).abs() < 5.0 * 0.5 / (size.parameters as f64).sqrt(), "share of upward moves {share}");
        assert_eq!(host_values(&moved), host_values(&random_sign_move(model, 1e-3, 7)));
    }

    /// Randomising the signs of a move keeps each parameter's distance from the start: the two
    /// moves have the same size, and each parameter lands at +d or -d, never elsewhere.
    #[test]
    fn a_sign_randomised_move_keeps_each_parameters_distance() {
        let (from, to) = (bdm(0), bdm(1));
        let shuffled = sign_randomised_move(from.clone(), &to, 3).unwrap();
        let (a, b) = (parameter_move(&from, &to).unwrap(), parameter_move(&from, &shuffled).unwrap());
        assert!((a.rms - b.rms).abs() < 1e-6 * a.rms && (a.max_abs - b.max_abs).abs() < 1e-6 * a.max_abs, "{a:?} vs {b:?}");
        let (f, t, s) = (host_values(&from), host_values(&to), host_values(&shuffled));
        let (mut same, mut flipped) = (0, 0);
        for ((f, t), s) in f.iter().flatten().zip(t.iter().flatten()).zip(s.iter().flatten()) {
            let (d, e) = (t - f, s - f);
            assert!((e.abs() - d.abs()).abs() <= 1e-6 * (1.0 + f.abs()), "moved {e}, the move was {d}");
            if d != 0.0 {
                if (e > 0.0) == (d > 0.0) { same += 1 } else { flipped += 1 }
            }
        }
        // About half keep the move's direction.
        let n = (same + flipped) as f64;
        assert!((same as f64 / n - 0.5).abs() < 5.0 * 0.5 / n.sqrt(), "{same} kept, {flipped} flipped");
    }

    /// Models of different shapes are an error, not a silent partial comparison.
    #[test]
    fn models_of_different_shapes_are_refused() {
        let other = {
            let net = NetConfig { action_dim: 2, state_dim: 3, action_width: 16, state_width: 4, fourier_features: 4, hidden: 28, blocks: 1, ..NetConfig::default() };
            Bdm::new(BdmConfig { net, ..BdmConfig::default() }, 0, &Device::default()).unwrap()
        };
        assert!(matches!(parameter_move(&bdm(0), &other), Err(ModelError::Shape { .. })));
        assert!(sign_randomised_move(bdm(0), &other, 0).is_err());
    }
}
