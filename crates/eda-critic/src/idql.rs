//! IDQL's policy extraction (Hansen-Estruch et al., 2023, Sec. 4): an IQL critic fitted with
//! the expectile loss `|tau - 1(u < 0)| u^2`, `u = Q - V`, implies the policy
//! `pi(a|s) ∝ mu(a|s) |tau - 1(Q(s,a) < V(s))|`. IDQL acts by drawing N candidates from a
//! diffusion behavior model and resampling one with those weights (self-normalised importance
//! sampling of the implied policy); its greedy variant keeps the candidate of highest Q.

use burn::tensor::{Device, Tensor};
use eda_models::{DpmSolver, NoisePredictor};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{Critic, CriticError, Iql};

/// How IDQL picks one of a state's candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IdqlSelection {
    /// A draw with the expectile weights: a sample of the critic's implied policy (the
    /// release's `sample_implicit_policy`).
    #[default]
    Draw,
    /// The candidate of highest Q: best-of-N by Q (the release's `eval_actions`, what its
    /// training script evaluates with).
    Argmax,
}

/// The implied policy's weight of each candidate: `tau` where `Q > V`, `1 - tau` elsewhere
/// (IDQL's release breaks the tie at `Q = V` toward `1 - tau`). `q` holds `n` values per
/// state, `v` one.
pub fn expectile_weights(q: &[f32], v: &[f32], n: usize, tau: f64) -> Vec<f32> {
    q.chunks_exact(n).zip(v).flat_map(|(q, &v)| q.iter().map(move |&q| if q > v { tau as f32 } else { (1.0 - tau) as f32 })).collect()
}

/// For each state, one of its `n` candidates (rows grouped by state), drawn with probability
/// proportional to its weight.
pub fn draw_weighted(candidates: &[f32], weights: &[f32], n: usize, action_dim: usize, rng: &mut impl Rng) -> Vec<f32> {
    candidates
        .chunks_exact(n * action_dim)
        .zip(weights.chunks_exact(n))
        .flat_map(|(actions, weights)| {
            let total: f64 = weights.iter().map(|&w| w as f64).sum();
            let mut u = rng.random::<f64>() * total;
            // The last candidate takes what rounding leaves of `u`.
            let pick = weights.iter().position(|&w| {
                u -= w as f64;
                u < 0.0
            });
            let i = pick.unwrap_or(n - 1);
            actions[i * action_dim..(i + 1) * action_dim].to_vec()
        })
        .collect()
}

/// IDQL's actions for `states` `[B, |S|]`: `n` candidates each from `model`, one kept by
/// `selection` with `critic`'s Q and V (`tau`: the expectile the critic was trained with).
/// Returns `[B, |A|]` row-major.
#[allow(clippy::too_many_arguments)]
pub fn idql_actions(
    model: &impl NoisePredictor,
    solver: &DpmSolver,
    critic: &Iql,
    states: Tensor<2>,
    n: usize,
    tau: f64,
    selection: IdqlSelection,
    rng: &mut impl Rng,
    device: &Device,
) -> Result<Vec<f32>, CriticError> {
    let invalid = |what: String| CriticError::Invalid { what };
    if n == 0 {
        return Err(CriticError::Config { field: "candidates".into(), why: "must be at least 1".into() });
    }
    let [batch, state_dim] = states.dims();
    let v: Vec<f32> = critic.value(states.clone()).into_data().iter::<f32>().collect();
    let repeated = states.clone().unsqueeze_dim::<3>(1).repeat_dim(1, n).reshape([batch * n, state_dim]);
    let repeated = repeated.into_data().try_into_vec::<f32>().map_err(|e| invalid(format!("states: {e:?}")))?;
    let actions = solver.sample(model, Some(states), batch, n, rng, device)?;
    let actions = actions.into_data().try_into_vec::<f32>().map_err(|e| invalid(format!("candidates: {e:?}")))?;
    let q = critic.q_values(&repeated, &actions, 4096, device)?;
    let action_dim = model.action_dim();
    Ok(match selection {
        IdqlSelection::Draw => draw_weighted(&actions, &expectile_weights(&q, &v, n, tau), n, action_dim, rng),
        IdqlSelection::Argmax => actions
            .chunks_exact(n * action_dim)
            .zip(q.chunks_exact(n))
            .flat_map(|(a, q)| {
                let best = (1..n).fold(0, |best, i| if q[i] > q[best] { i } else { best });
                a[best * action_dim..(best + 1) * action_dim].to_vec()
            })
            .collect(),
    })
}
