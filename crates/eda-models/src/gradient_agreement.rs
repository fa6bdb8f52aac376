//! The yardstick for hand-written gradients, here and in the crates that write their own:
//! each parameter's gradient against burn autodiff's, relative to the largest entry of
//! autodiff's.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

struct Compare<'a> {
    autodiff: &'a GradientsParams,
    host: &'a GradientsParams,
    worst: f64,
    with_gradient: (usize, usize),
}

impl ModuleVisitor for Compare<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let reference = self.autodiff.get::<D>(param.id).map(|t| t.into_data().iter::<f32>().collect::<Vec<_>>());
        let written = self.host.get::<D>(param.id).map(|t| t.into_data().iter::<f32>().collect::<Vec<_>>());
        self.with_gradient.0 += reference.is_some() as usize;
        self.with_gradient.1 += written.is_some() as usize;
        if let (Some(reference), Some(written)) = (reference, written) {
            let scale = reference.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-12);
            let error = reference.iter().zip(&written).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
            assert_eq!(reference.len(), written.len(), "gradient size");
            self.worst = self.worst.max((error / scale) as f64);
        }
    }
}

/// The largest relative error of `host`'s gradients over `model`'s parameters; panics unless
/// both give a gradient to the same number of parameters.
pub fn worst_relative_error(model: &impl Module, autodiff: &GradientsParams, host: &GradientsParams) -> f64 {
    let mut compare = Compare { autodiff, host, worst: 0.0, with_gradient: (0, 0) };
    model.visit(&mut compare);
    assert_eq!(compare.with_gradient.0, compare.with_gradient.1, "the same parameters get a gradient");
    compare.worst
}
