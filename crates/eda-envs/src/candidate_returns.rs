//! Monte-Carlo values of candidate actions, from the simulator instead of a critic: each
//! dataset state is restored into MuJoCo once per candidate ([`LocomotionEnv::set_observation`]), the candidate is executed, then a
//! policy acts for the rest of a fixed horizon; the discounted return is the candidate's value
//! under that policy. Rows of one state form a group, so a policy can give every candidate of
//! a state the same noise (common random numbers: the returns of a state's candidates then
//! differ by the candidates, not by the continuation's luck).

use crate::locomotion_env::load_model;
use crate::{EnvError, LocomotionEnv, LocomotionTask, EPISODE_LIMIT};

/// The discounted return `sum_{h < horizon} discount^h r_h` of each candidate: `states` is
/// `[M, |S|]`, `candidates` `[M * k, |A|]` grouped by state. The first action is the candidate;
/// after it, `policy(observations, groups)` acts on the live rows (`groups[i]` is row i's state
/// index). An episode that terminates earns nothing after it. Returns `[M * k]`.
pub fn candidate_returns(
    task: LocomotionTask,
    states: &[f32],
    candidates: &[f32],
    k: usize,
    horizon: usize,
    discount: f64,
    mut policy: impl FnMut(&[f32], &[usize]) -> Result<Vec<f32>, EnvError>,
) -> Result<Vec<f64>, EnvError> {
    let (s, a) = (task.observation_dim(), task.action_dim());
    let m = states.len() / s.max(1);
    if states.len() != m * s || candidates.len() != m * k * a || k == 0 || horizon == 0 || horizon > EPISODE_LIMIT {
        return Err(EnvError::Invalid {
            what: format!("candidate returns: {} state values and {} candidate values for |S| = {s}, |A| = {a}, K = {k}, horizon {horizon} (1 to {EPISODE_LIMIT})", states.len(), candidates.len()),
        });
    }
    let model = load_model(task)?;
    let rows = m * k;
    let mut envs: Vec<LocomotionEnv> = (0..rows).map(|_| LocomotionEnv::with_model(task, model.clone())).collect();
    let mut observations = Vec::with_capacity(rows);
    for (i, env) in envs.iter_mut().enumerate() {
        let state: Vec<f64> = states[(i / k) * s..(i / k + 1) * s].iter().map(|&x| x as f64).collect();
        observations.push(env.set_observation(&state)?);
    }
    let mut returns = vec![0.0; rows];
    let mut live = vec![true; rows];
    let mut actions = candidates.to_vec();
    let mut weight = 1.0;
    for h in 0..horizon {
        let alive: Vec<usize> = (0..rows).filter(|&i| live[i]).collect();
        if alive.is_empty() {
            break;
        }
        if h > 0 {
            let batch: Vec<f32> = alive.iter().flat_map(|&i| observations[i].iter().map(|&x| x as f32)).collect();
            let groups: Vec<usize> = alive.iter().map(|&i| i / k).collect();
            let acted = policy(&batch, &groups)?;
            if acted.len() != alive.len() * a {
                return Err(EnvError::Invalid { what: format!("candidate returns: the policy gave {} values for {} rows of |A| = {a}", acted.len(), alive.len()) });
            }
            for (j, &i) in alive.iter().enumerate() {
                actions[i * a..(i + 1) * a].copy_from_slice(&acted[j * a..(j + 1) * a]);
            }
        }
        for &i in &alive {
            let step = envs[i].step(&actions[i * a..(i + 1) * a])?;
            returns[i] += weight * step.reward;
            live[i] = !step.terminated;
            observations[i] = step.observation;
        }
        weight *= discount;
    }
    Ok(returns)
}
