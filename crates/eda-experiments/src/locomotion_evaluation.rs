//! The evaluation stage of a locomotion run: each method's policy in the simulator for
//! `episodes` seeded episodes, all live episodes in one batch. Gaussian BC acts with its mean,
//! GMM and diffusion BC with a sample, AWR deterministically; best-of-N and the EDA methods take
//! the best of `best_of` BDM samples by the critic's Q; IDQL resamples its candidates with the
//! critic's expectile weights; QGPO samples the BDM guided by its energy model; Diffusion-QL
//! takes the best of `best_of` samples of its chain by Q. Diffusion samples are clipped to the
//! action box. The cached artifact is the episodes' scores and
//! returns.

use std::time::Instant;

use burn::tensor::{Device, Tensor, TensorData};
use eda_align::{sample_best_of_n, select_best, AlignmentSet, Guided};
use eda_critic::{idql_actions, Critic, DeterministicPolicy, Iql};
use eda_envs::{evaluate, BatchPolicy, EnvError};
use eda_models::checkpoint;
use eda_models::{clip_to_box, random_sign_move, sign_randomised_move, Bdm, DpmSolver, EpsNet, GaussianPolicy, Gmm, NoisePredictor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::artifact_cache::{write_json, write_seconds};
use crate::critic_lean::{shared_lean, SharedLean};
use crate::locomotion_config::{BestOfLean, CriticFreePick, IdqlModel, LocomotionConfig, Method, Perturbation};
use crate::locomotion_keys::{stage_seed, Keys};
use crate::locomotion_plan::Job;
use crate::locomotion_record::MethodResult;
use crate::locomotion_runner::LocomotionStages;
use crate::training_stage::stage_failed;
use crate::ExperimentError;

/// IDQL's actions for a batch of states, from candidates of one model type.
type IdqlActor<'a> = dyn Fn(Tensor<2>, &mut ChaCha8Rng) -> Result<Vec<f32>, String> + 'a;

/// A policy that can fail, as the evaluator's `BatchPolicy`.
pub(crate) struct FallibleActor<F>(pub(crate) F);

impl<F: FnMut(&[f32], usize) -> Result<Vec<f32>, String>> BatchPolicy for FallibleActor<F> {
    fn act(&mut self, observations: &[f32], rows: usize) -> Result<Vec<f32>, EnvError> {
        (self.0)(observations, rows).map_err(|what| EnvError::Invalid { what })
    }
}

fn to_vec(t: Tensor<2>) -> Result<Vec<f32>, String> {
    t.into_data().try_into_vec::<f32>().map_err(|e| format!("{e:?}"))
}

impl LocomotionStages<'_> {
    /// Evaluates one method of one run (cached as `eval-<key>.json`).
    pub(crate) fn eval_stage(&self, method: Method, Job { run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let (cache, log, device) = (&self.cache, self.log, &self.device);
        let path = cache.path("eval", &keys.evals[&method], "json");
        let Some(_lock) = cache.claim("eval", &keys.evals[&method], &path, &run.id, log)? else {
            return Ok(());
        };
        let c = &run.config;
        let (low, high) = &self.boxes[&c.dataset.task];
        let task = c.dataset.task;
        let fail = |e: &dyn std::fmt::Display| stage_failed(&format!("eval {method}"), &run.id, e);
        let solver = self.sampler(c).map_err(|e| fail(&e))?;
        let model_path = cache.path(c.model_stage(method), &keys.models[&method], "ckpt");
        let s = task.observation_dim();
        let mut rng = ChaCha8Rng::seed_from_u64(eval_seed(c, method));
        let states = |obs: &[f32], rows: usize| Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [rows, s]), device);
        let bar = log.bar(format!("{} {method} eval", c.dataset), c.episodes);
        let start = Instant::now();
        let seeds = episode_seeds(c);
        let mut on_step = |step: usize, live: usize| {
            if step % 50 == 0 {
                bar.set_message(format!("step {step}, {live} live"));
                bar.set_position((c.episodes - live) as u64);
            }
        };
        let evaluation = match method {
            Method::GaussianBc => {
                let policy: GaussianPolicy = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| policy.mean(Some(states(obs, rows)), rows, device).map_err(|e| e.to_string()).and_then(to_vec)), &seeds, &mut on_step)
            }
            Method::GmmBc => {
                let policy: Gmm = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                evaluate(
                    task,
                    &mut FallibleActor(|obs: &[f32], rows| policy.sample(Some(states(obs, rows)), rows, &mut rng, device).map_err(|e| e.to_string()).and_then(|a| to_vec(clip_to_box(a, low, high)))),
                    &seeds,
                    &mut on_step,
                )
            }
            Method::DiffusionBc => {
                let model: EpsNet = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| solver.sample(&model, Some(states(obs, rows)), rows, 1, &mut rng, device).map_err(|e| e.to_string()).and_then(to_vec)), &seeds, &mut on_step)
            }
            Method::IqlAwr => {
                let policy: DeterministicPolicy = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| to_vec(policy.act(states(obs, rows)))), &seeds, &mut on_step)
            }
            Method::Qgpo => {
                let behavior: Bdm = self.load("behavior", &keys.behavior, device).map_err(|e| fail(&e))?;
                let energy: Bdm = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                let guided = Guided { behavior: &behavior, energy: &energy, scale: c.qgpo.scale };
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| solver.sample(&guided, Some(states(obs, rows)), rows, 1, &mut rng, device).map_err(|e| e.to_string()).and_then(to_vec)), &seeds, &mut on_step)
            }
            Method::DiffusionQl => {
                let policy: EpsNet = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                let critic: Iql = self.load("critic", &keys.critic, device).map_err(|e| fail(&e))?;
                let chain = c.diffusion_ql.chain();
                let n = c.best_of;
                let act = |obs: &[f32], rows: usize, rng: &mut ChaCha8Rng| -> Result<Vec<f32>, String> {
                    let repeated: Vec<f32> = obs.chunks_exact(s).flat_map(|row| std::iter::repeat_n(row, n).flatten().copied()).collect();
                    let actions = to_vec(chain.sample(&policy, Some(states(&repeated, rows * n)), rows * n, low, high, rng, device))?;
                    let q = critic.q_values(&repeated, &actions, 4096, device).map_err(|e| e.to_string())?;
                    Ok(select_best(&actions, &q, n, task.action_dim()))
                };
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| act(obs, rows, &mut rng)), &seeds, &mut on_step)
            }
            Method::Idql => {
                let critic: Iql = self.load("critic", &keys.critic, device).map_err(|e| fail(&e))?;
                let mut idql = |model: &IdqlActor<'_>, rng: &mut ChaCha8Rng| {
                    evaluate(task, &mut FallibleActor(|obs: &[f32], rows| model(states(obs, rows), rng)), &seeds, &mut on_step)
                };
                let (n, tau, selection) = (c.idql.candidates, c.critic.expectile, c.idql.selection);
                if c.idql.model == IdqlModel::Behavior {
                    let model: Bdm = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                    idql(&|s, rng| idql_actions(&model, &solver, &critic, s, n, tau, selection, rng, device).map_err(|e| e.to_string()), &mut rng)
                } else {
                    let model: EpsNet = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
                    idql(&|s, rng| idql_actions(&model, &solver, &critic, s, n, tau, selection, rng, device).map_err(|e| e.to_string()), &mut rng)
                }
            }
            _ => {
                let model = self.acted_bdm(method, c, keys, None).map_err(|e| fail(&e))?;
                let pick = self.best_of_pick(c, keys).map_err(|e| fail(&e))?;
                if let BestOfPick::QWithoutLean(_, lean) = &pick {
                    log.line(format!("[{}] {method}: picks by Q minus its shared lean, slope {:?}, {:.1} % of the within-state Q variance", run.id, lean.slope, 100.0 * lean.explained));
                }
                evaluate(task, &mut FallibleActor(|obs: &[f32], rows| best_of_n(&model, &solver, &pick, states(obs, rows), rows, c.best_of, &mut rng, device)), &seeds, &mut on_step)
            }
        }
        .map_err(|e| fail(&e))?;
        bar.finish_and_clear();
        let result = MethodResult {
            method,
            scores: evaluation.episodes.iter().map(|e| e.score).collect(),
            returns: evaluation.episodes.iter().map(|e| e.episode_return).collect(),
            train_seconds: 0.0,
            eval_seconds: 0.0,
            parameter_move: None,
            score_move: Vec::new(),
            outside_box: None,
            critic_ranking: None,
        };
        // Times beside the artifact (filled into the record), so that the artifact is deterministic.
        write_seconds(&cache.path("eval", &keys.evals[&method], "seconds"), start.elapsed().as_secs_f64())?;
        write_json(&path, &result)?;
        let (mean, std) = evaluation.scores();
        log.line(format!("[{}] {method}: score {mean:.1} +- {std:.1} over {} episodes in {:.1?}", run.id, c.episodes, start.elapsed()));
        Ok(())
    }
}

impl LocomotionStages<'_> {
    /// How best-of-n and the EDA methods pick among their candidates under `c`.
    pub(crate) fn best_of_pick(&self, c: &LocomotionConfig, keys: &Keys) -> Result<BestOfPick, String> {
        if let Some(lean) = c.best_of_lean {
            return Ok(BestOfPick::Coordinate(lean));
        }
        match c.best_of_without_critic {
            Some(CriticFreePick::Likelihood) => return Ok(BestOfPick::Likelihood(c.sampler.t_end)),
            Some(CriticFreePick::Central) => return Ok(BestOfPick::Central),
            None => {}
        }
        let critic: Iql = self.load("critic", &keys.critic, &self.device).map_err(|e| e.to_string())?;
        if !c.remove_critic_lean {
            return Ok(BestOfPick::Q(critic));
        }
        let (_, lean) = self.critic_set(c, keys)?;
        Ok(BestOfPick::QWithoutLean(critic, lean.expect("fitted under remove_critic_lean")))
    }

    /// The alignment set with the critic's Q as best-of-N and the EDA methods use it: without
    /// its shared lean under `remove_critic_lean`, which is then returned beside it.
    pub(crate) fn critic_set(&self, c: &LocomotionConfig, keys: &Keys) -> Result<(AlignmentSet, Option<SharedLean>), String> {
        let mut set = AlignmentSet::read_parquet(&self.cache.path("alignment_set", &keys.set, "parquet")).map_err(|e| e.to_string())?;
        if !c.remove_critic_lean {
            return Ok((set, None));
        }
        let lean = shared_lean(&set)?;
        set.values = lean.remove(&set.values, &set.actions);
        Ok((set, Some(lean)))
    }

    /// The BDM that best-of-n or an EDA method acts with: its trained model, moved as the
    /// config's perturbation says (from `behavior` when given, else from the cached one).
    pub(crate) fn acted_bdm(&self, method: Method, c: &LocomotionConfig, keys: &Keys, behavior: Option<&Bdm>) -> Result<Bdm, String> {
        let load = |stage: &str, key: &str| self.load::<Bdm>(stage, key, &self.device).map_err(|e| e.to_string());
        let model = load(method.model_stage(), &keys.models[&method])?;
        let seed = stage_seed(c.seed, "perturbation");
        match c.perturbation {
            Perturbation::None => Ok(model),
            Perturbation::RandomSigns(size) => Ok(random_sign_move(model, size, seed)),
            Perturbation::AlignmentSizes => {
                let behavior = match behavior {
                    Some(b) => b.clone(),
                    None => load("behavior", &keys.behavior)?,
                };
                sign_randomised_move(behavior, &model, seed).map_err(|e| e.to_string())
            }
        }
    }
}

/// The reset seeds of a run's evaluation episodes: apart from the SAC evaluations', from each
/// other training seed's, and between the reported and the validation episodes.
pub(crate) fn episode_seeds(c: &LocomotionConfig) -> Vec<u64> {
    let first = if c.validation_episodes { 2_000_000 } else { 1_000_000 };
    (0..c.episodes as u64).map(|i| first + 1000 * c.seed + i).collect()
}

/// The seed of a method's evaluation RNG (its samples, in episode order), in the stream
/// `eval_noise` names.
pub(crate) fn eval_seed(c: &LocomotionConfig, method: Method) -> u64 {
    match c.eval_noise {
        0 => stage_seed(c.seed, &format!("eval-{method}")),
        n => stage_seed(c.seed, &format!("eval-{method}-noise-{n}")),
    }
}

/// How best-of-N picks among a state's candidates.
pub(crate) enum BestOfPick {
    /// The highest Q.
    Q(Iql),
    /// Diagnostic: the largest `sign * a[dimension]`; the critic is not asked.
    Coordinate(BestOfLean),
    /// Diagnostic: the highest `Q - w . a`, the critic without its shared lean.
    QWithoutLean(Iql, SharedLean),
    /// Diagnostic: the highest energy `f(a, s, t)` of the acting BDM at the given small `t`,
    /// its likeliest candidate; the critic is not asked.
    Likelihood(f64),
    /// Diagnostic: of each state's candidates, the one nearest their mean.
    Central,
}

/// Best-of-N from a BDM, picked as `pick` says.
#[allow(clippy::too_many_arguments)]
pub(crate) fn best_of_n(
    model: &Bdm,
    solver: &DpmSolver,
    pick: &BestOfPick,
    states: Tensor<2>,
    rows: usize,
    n: usize,
    rng: &mut ChaCha8Rng,
    device: &Device,
) -> Result<Vec<f32>, String> {
    let a = model.action_dim();
    let mut failure = None;
    let actions = sample_best_of_n(
        model,
        solver,
        Some(states),
        rows,
        n,
        |s, actions| {
            let mut q = |critic: &Iql| {
                critic.q_values(s.unwrap_or_default(), actions, 4096, device).unwrap_or_else(|e| {
                    failure = Some(e.to_string());
                    vec![0.0; actions.len() / a]
                })
            };
            match pick {
                BestOfPick::Q(critic) => q(critic),
                BestOfPick::Coordinate(lean) => actions.chunks_exact(a).map(|x| lean.sign as f32 * x[lean.dimension]).collect(),
                BestOfPick::QWithoutLean(critic, lean) => lean.remove(&q(critic), actions),
                BestOfPick::Likelihood(t) => likeliest_scores(model, s, actions, *t, device),
                BestOfPick::Central => central_scores(actions, n, a),
            }
        },
        rng,
        device,
    )
    .map_err(|e| e.to_string())?;
    match failure {
        Some(e) => Err(e),
        None => Ok(actions),
    }
}

/// Each candidate's energy `f(a, s, t)` under `bdm`, one per row of `actions` (`states`
/// repeated to match).
fn likeliest_scores(bdm: &Bdm, states: Option<&[f32]>, actions: &[f32], t: f64, device: &Device) -> Vec<f32> {
    let rows = actions.len() / bdm.action_dim();
    let tensor = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(values.to_vec(), [rows, width]), device);
    let states = states.map(|s| tensor(s, s.len() / rows));
    let energy = bdm.energy(tensor(actions, bdm.action_dim()), states, Tensor::full([rows, 1], t as f32, device));
    energy.into_data().iter::<f32>().collect()
}

/// Minus each candidate's squared distance to the mean of its state's `n` candidates (rows of
/// `actions` in groups of `n`, `a` coordinates each).
fn central_scores(actions: &[f32], n: usize, a: usize) -> Vec<f32> {
    actions
        .chunks_exact(n * a)
        .flat_map(|state| {
            let mean: Vec<f32> = (0..a).map(|j| state.chunks_exact(a).map(|x| x[j]).sum::<f32>() / n as f32).collect();
            state.chunks_exact(a).map(move |x| -x.iter().zip(&mean).map(|(v, m)| (v - m).powi(2)).sum::<f32>())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use eda_critic::IqlNetConfig;
    use eda_models::{BdmConfig, DpmSolverConfig, NetConfig};

    use super::*;

    /// With the lean, best-of-n returns each state's candidate with the largest (sign 1) or
    /// smallest (sign -1) value of the leaned coordinate: the candidates are redrawn from the
    /// same seed, which gives the same samples.
    #[test]
    fn the_picks_follow_the_lean_its_removal_and_the_likelihood() {
        let device = Device::flex();
        let (s, a, n, rows) = (3, 2, 4, 5);
        let net = NetConfig { state_dim: s, action_dim: a, action_width: 8, state_width: 8, hidden: 48, blocks: 1, ..NetConfig::toy() };
        let model = Bdm::new(BdmConfig { net, ..Default::default() }, 0, &device).unwrap();
        let critic = Iql::new(IqlNetConfig { state_dim: s, action_dim: a, hidden: vec![8], layer_norm: false }, 0, &device).unwrap();
        let solver = DpmSolver::new(DpmSolverConfig::default(), model.config().schedule).unwrap();
        let states = || Tensor::<2>::from_data(TensorData::new((0..rows * s).map(|i| i as f32 / 10.0).collect::<Vec<f32>>(), [rows, s]), &device);
        let candidates: Vec<f32> = solver.sample(&model, Some(states()), rows, n, &mut ChaCha8Rng::seed_from_u64(3), &device).unwrap().into_data().iter::<f32>().collect();
        for (dimension, sign) in [(1, 1.0), (1, -1.0), (0, 1.0)] {
            let lean = BestOfLean { dimension, sign };
            let picked = best_of_n(&model, &solver, &BestOfPick::Coordinate(lean), states(), rows, n, &mut ChaCha8Rng::seed_from_u64(3), &device).unwrap();
            for (state, pick) in candidates.chunks_exact(n * a).zip(picked.chunks_exact(a)) {
                let extreme = state.chunks_exact(a).map(|x| sign as f32 * x[dimension]).fold(f32::NEG_INFINITY, f32::max);
                assert_eq!(sign as f32 * pick[dimension], extreme, "dimension {dimension}, sign {sign}");
                assert!(state.chunks_exact(a).any(|x| x == pick), "the pick is one of the state's candidates");
            }
        }
        // Without its lean the critic picks by Q - w . a: a zero slope leaves Q's own pick, and
        // a slope of -1e6 along a coordinate outweighs Q, so the pick is that coordinate's
        // largest candidate (the sign of w as fitted: Q rises along +w).
        let by = |pick: &BestOfPick| best_of_n(&model, &solver, pick, states(), rows, n, &mut ChaCha8Rng::seed_from_u64(3), &device).unwrap();
        let no_lean = |slope: Vec<f64>| BestOfPick::QWithoutLean(critic.clone(), SharedLean { slope, explained: 0.0 });
        assert_eq!(by(&no_lean(vec![0.0, 0.0])), by(&BestOfPick::Q(critic.clone())));
        assert_eq!(by(&no_lean(vec![0.0, -1e6])), by(&BestOfPick::Coordinate(BestOfLean { dimension: 1, sign: 1.0 })));
        // The likelihood pick is each state's candidate of highest energy at t, each candidate's
        // energy computed here alone with its own state.
        let t = 1e-3;
        let picked = by(&BestOfPick::Likelihood(t));
        let all_states: Vec<f32> = states().into_data().iter::<f32>().collect();
        for (i, (state, pick)) in candidates.chunks_exact(n * a).zip(picked.chunks_exact(a)).enumerate() {
            let energies: Vec<f32> = state
                .chunks_exact(a)
                .map(|x| {
                    let one = |v: &[f32]| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [1, v.len()]), &device);
                    model.energy(one(x), Some(one(&all_states[i * s..(i + 1) * s])), Tensor::full([1, 1], t as f32, &device)).into_scalar()
                })
                .collect();
            let best = (0..n).max_by(|&j, &k| energies[j].total_cmp(&energies[k])).unwrap();
            assert!(energies.iter().filter(|&&e| e == energies[best]).count() == 1, "state {i}: a tie would make the pick ambiguous");
            assert_eq!(pick, &state[best * a..(best + 1) * a], "state {i}, energies {energies:?}");
        }
        // The central pick is the candidate nearest the others' mean: no other candidate is
        // nearer it, and (with n = 4 draws) it is not always the first.
        let picked = by(&BestOfPick::Central);
        let mut first = 0;
        for (state, pick) in candidates.chunks_exact(n * a).zip(picked.chunks_exact(a)) {
            let mean: Vec<f32> = (0..a).map(|j| state.chunks_exact(a).map(|x| x[j]).sum::<f32>() / n as f32).collect();
            let distance = |x: &[f32]| x.iter().zip(&mean).map(|(v, m)| (v - m).powi(2)).sum::<f32>();
            assert!(state.chunks_exact(a).all(|x| distance(pick) <= distance(x)), "{pick:?} among {state:?}");
            first += usize::from(pick == &state[..a]);
        }
        assert!(first < rows, "the central pick was always the first candidate");
    }
}
