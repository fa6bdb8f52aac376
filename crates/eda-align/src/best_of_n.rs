//! Best-of-N action selection (METHOD.md, "Acting"): draw N actions per state and keep the one
//! with the highest score. N = 1 is plain sampling.

use burn::tensor::{Device, Tensor};
use eda_models::{DpmSolver, NoisePredictor};
use rand::Rng;

use crate::AlignError;

/// For each of the `candidates.len() / (n * action_dim)` states, the candidate with the highest
/// score among its `n` (rows grouped by state; the first of tied maxima).
pub fn select_best(candidates: &[f32], scores: &[f32], n: usize, action_dim: usize) -> Vec<f32> {
    candidates
        .chunks_exact(n * action_dim)
        .zip(scores.chunks_exact(n))
        .flat_map(|(actions, scores)| {
            let best = (1..n).fold(0, |best, i| if scores[i] > scores[best] { i } else { best });
            actions[best * action_dim..(best + 1) * action_dim].to_vec()
        })
        .collect()
}

/// Draws `n` actions per state from `model` and keeps the best by `score(states, actions)`
/// (row-major, `n` rows per state, one score per row). Returns `[B, |A|]`.
#[allow(clippy::too_many_arguments)]
pub fn sample_best_of_n(
    model: &impl NoisePredictor,
    solver: &DpmSolver,
    states: Option<Tensor<2>>,
    batch: usize,
    n: usize,
    score: impl FnOnce(Option<&[f32]>, &[f32]) -> Vec<f32>,
    rng: &mut impl Rng,
    device: &Device,
) -> Result<Vec<f32>, AlignError> {
    if n == 0 {
        return Err(AlignError::Config { field: "best_of_n".into(), why: "must be at least 1".into() });
    }
    let repeated_states = states
        .as_ref()
        .map(|s| {
            let d = s.dims()[1];
            s.clone().unsqueeze_dim::<3>(1).repeat_dim(1, n).reshape([batch * n, d]).into_data().try_into_vec::<f32>()
        })
        .transpose()
        .map_err(|e| AlignError::Invalid { what: format!("states: {e:?}") })?;
    let actions = solver.sample(model, states, batch, n, rng, device)?;
    let actions = actions.into_data().try_into_vec::<f32>().map_err(|e| AlignError::Invalid { what: format!("actions: {e:?}") })?;
    if n == 1 {
        return Ok(actions);
    }
    let scores = score(repeated_states.as_deref(), &actions);
    Ok(select_best(&actions, &scores, n, model.action_dim()))
}
