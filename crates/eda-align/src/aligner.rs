//! The aligner: fine-tunes a copy `pi` of the behavior BDM against the frozen original `mu` on
//! an alignment set (METHOD.md, "EDA value alignment").
//!
//! Each step takes B states with their K candidates, draws one diffusion time per state (shared
//! by its candidates) and independent noise per candidate, evaluates both energies on the noised
//! candidates and minimises the configured loss on `l_k = beta (f_pi - f_mu)`. Dropout is off
//! in both models (`energy` takes no masks).

use std::borrow::Cow;

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{gather_rows, EpochSampler};
use burn::optim::GradientsParams;
use eda_models::{in_pool, soft_update, standard_normal, Adam, Bdm, HostBdm, LearningRateDecay, NoisedBatch, TrainingCheckpoint, T_MIN};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::alignment_loss::{implicit_logits, LossKind};
use crate::alignment_progress::AlignmentProgress;
use crate::alignment_set::AlignmentSet;
use crate::AlignError;

/// Loss, temperatures, optimiser and budget of an alignment run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AlignConfig {
    /// Which loss (M7 by default).
    pub loss: LossKind,
    /// The label scale `alpha` in `softmax(alpha q)` (3 for locomotion, 1 for the toys).
    pub alpha: f64,
    /// The KL strength `beta` in the logits.
    pub beta: f64,
    /// IPO's `tau` (only used by `loss: ipo`).
    pub ipo_tau: f64,
    /// Adam's (initial) learning rate.
    pub learning_rate: f64,
    /// The learning-rate schedule.
    pub decay: LearningRateDecay,
    /// States per step (each with all its K candidates).
    pub batch_states: usize,
    /// Adam steps.
    pub steps: usize,
    /// Diffusion times are drawn from `U(T_MIN, max_time)`: 1 in METHOD.md; a smaller value
    /// aligns only near the data (a diagnostic). Left out of the serialised config when 1, so
    /// that configs and cache keys written before it existed stay as they were.
    #[serde(skip_serializing_if = "is_full_range")]
    pub max_time: f64,
    /// The weight `lambda` of the anchor (R1, docs/robust-alignment.md): `lambda` times
    /// `E || x0_pi - x0_mu ||^2`, the two models' predictions of the clean action from the
    /// batch's noised candidates, is added to the loss, so that pi's field moves only as far as
    /// the labels pay for. 0 is the paper's recipe; left out of the serialised config when 0,
    /// so that earlier cache keys stay as they were.
    #[serde(skip_serializing_if = "is_zero")]
    pub anchor: f64,
    /// The matched tilt (docs/robust-alignment.md), in nats per standard deviation: when not 0,
    /// `beta` is replaced by `alpha std / matched_tilt`, with `std` the alignment set's mean
    /// within-state standard deviation of Q, so that the target `mu exp(alpha Q / beta)` tilts
    /// by `matched_tilt` nats per standard deviation among a state's candidates (1 is about
    /// best-of-4's own tilt; [`AlignConfig::matched_to`]). 0 is off; left out of the
    /// serialised config when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub matched_tilt: f64,
    /// The decay `d` of an exponential moving average of pi's weights (R2,
    /// docs/robust-alignment.md), `w_avg <- d w_avg + (1 - d) w` after every step, started at
    /// the behavior model's weights; the average, not the last iterate, is the aligned policy.
    /// It averages out the part of each step's move that is minibatch noise. 0 is off (the
    /// paper's recipe); left out of the serialised config when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub ema: f64,
    /// Caps each state's tilt (R3, docs/robust-alignment.md): a state whose Q values spread
    /// wider than the set's mean within-state standard deviation has them shrunk toward their
    /// mean until their standard deviation is that mean ([`AlignmentSet::with_spread_capped`]).
    /// With `matched_tilt`, no state's labels then tilt by more than `matched_tilt` nats per
    /// standard deviation of its own candidates. Off (false) in the paper's recipe; left out of
    /// the serialised config when off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub cap_state_tilt: bool,
}

fn is_full_range(max_time: &f64) -> bool {
    *max_time == 1.0
}

fn is_zero(weight: &f64) -> bool {
    *weight == 0.0
}

impl Default for AlignConfig {
    fn default() -> Self {
        Self {
            loss: LossKind::Value,
            alpha: 3.0,
            beta: 1.0,
            ipo_tau: 0.1,
            learning_rate: 5e-5,
            decay: LearningRateDecay::Constant,
            batch_states: 256,
            steps: 20_000,
            max_time: 1.0,
            anchor: 0.0,
            matched_tilt: 0.0,
            ema: 0.0,
            cap_state_tilt: false,
        }
    }
}

impl AlignConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), AlignError> {
        let fail = |field: &str, why: &str| Err(AlignError::Config { field: field.into(), why: why.into() });
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.beta) {
            return fail("beta", "must be a positive number");
        }
        if !self.alpha.is_finite() {
            return fail("alpha", "must be a finite number");
        }
        if !positive(self.ipo_tau) {
            return fail("ipo_tau", "must be a positive number");
        }
        if !positive(self.learning_rate) {
            return fail("learning_rate", "must be a positive number");
        }
        if self.batch_states == 0 {
            return fail("batch_states", "must be at least 1");
        }
        if self.steps == 0 {
            return fail("steps", "must be at least 1");
        }
        if !(self.anchor.is_finite() && self.anchor >= 0.0) {
            return fail("anchor", "must be a number >= 0");
        }
        if !(self.matched_tilt.is_finite() && self.matched_tilt >= 0.0) {
            return fail("matched_tilt", "must be a number >= 0 (0 is off)");
        }
        if !(self.ema.is_finite() && (0.0..1.0).contains(&self.ema)) {
            return fail("ema", "must be in [0, 1) (0 is off)");
        }
        if !(self.max_time > T_MIN && self.max_time <= 1.0) {
            return fail("max_time", "must be in (0.001, 1]");
        }
        Ok(())
    }

    /// The configured loss as a function of the logits and the values, both `[B, K]`.
    pub fn loss_fn(&self) -> impl Fn(Tensor<2>, Tensor<2>) -> Tensor<1> + use<> {
        let (kind, alpha, ipo_tau) = (self.loss, self.alpha, self.ipo_tau);
        move |logits, values| kind.loss(logits, values, alpha, ipo_tau)
    }

    /// The config as it aligns on `set`: with `matched_tilt`, `beta = alpha std / matched_tilt`,
    /// where `std` is the mean over states of the standard deviation of Q among a state's
    /// candidates (its labels' [`crate::LabelStatistics::within_state_std`]); otherwise itself.
    pub fn matched_to(&self, set: &AlignmentSet) -> Result<AlignConfig, AlignError> {
        if self.matched_tilt == 0.0 {
            return Ok(self.clone());
        }
        let spread = set.label_statistics(self.alpha).within_state_std;
        let beta = self.alpha * spread / self.matched_tilt;
        if !(beta.is_finite() && beta > 0.0) {
            return Err(AlignError::Config { field: "matched_tilt".into(), why: format!("alpha {} x the labels' within-state spread {spread} / {} is not a positive beta", self.alpha, self.matched_tilt) });
        }
        Ok(AlignConfig { beta, matched_tilt: 0.0, ..self.clone() })
    }

    /// `set` as this config aligns on it: with `cap_state_tilt`, each state's spread capped at
    /// the set's mean within-state standard deviation (R3); otherwise `set` itself.
    pub fn labelled<'a>(&self, set: &'a AlignmentSet) -> Cow<'a, AlignmentSet> {
        if self.cap_state_tilt {
            Cow::Owned(set.with_spread_capped(set.label_statistics(self.alpha).within_state_std))
        } else {
            Cow::Borrowed(set)
        }
    }

    fn learning_rate_at(&self, step: usize) -> f64 {
        self.decay.rate(self.learning_rate, step, self.steps)
    }
}

/// B states' candidates, noised: rows grouped by state, K per state.
#[derive(Debug, Clone)]
pub struct CandidateBatch {
    /// The noised candidates with their states and times, `[B K, .]`.
    pub noised: NoisedBatch,
    /// The candidates' values `[B, K]`.
    pub values: Tensor<2>,
}

impl CandidateBatch {
    /// The candidates of `rows`, one time in `(T_MIN, max_time)` per state, independent noise
    /// per candidate.
    pub fn draw(set: &AlignmentSet, rows: &[usize], schedule: &eda_models::VpSchedule, max_time: f64, rng: &mut impl Rng, device: &Device) -> Self {
        let (b, k, a) = (rows.len(), set.k, set.action_dim);
        let actions = gather_rows(&set.actions, k * a, rows);
        let actions = Tensor::<2>::from_data(TensorData::new(actions, [b * k, a]), device);
        let states = (set.state_dim > 0).then(|| {
            let s = set.state_dim;
            let repeated: Vec<f32> = rows.iter().flat_map(|&r| std::iter::repeat_n(&set.states[r * s..(r + 1) * s], k).flatten().copied()).collect();
            Tensor::<2>::from_data(TensorData::new(repeated, [b * k, s]), device)
        });
        let times: Vec<f64> = (0..b).flat_map(|_| std::iter::repeat_n(rng.random_range(T_MIN..max_time), k)).collect();
        let eps = standard_normal(b * k, a, rng, device);
        let noised = NoisedBatch::with_times(actions, states, &times, eps, schedule);
        let values = Tensor::<2>::from_data(TensorData::new(gather_rows(&set.values, k, rows), [b, k]), device);
        Self { noised, values }
    }
}

/// The policy being aligned, its weights' moving average (with `ema`), the frozen behavior
/// model and the optimiser state.
pub struct Aligner {
    progress: AlignmentProgress,
    behavior: Bdm,
    adam: Adam,
    config: AlignConfig,
}

impl Aligner {
    /// `pi` starts as an exact copy of `behavior` (on an autodiff device); `mu` is frozen.
    pub fn new(behavior: Bdm, config: AlignConfig) -> Result<Self, AlignError> {
        config.validate()?;
        let progress = AlignmentProgress::new(behavior.clone(), config.ema > 0.0);
        let behavior = behavior.no_grad();
        Ok(Self { progress, behavior, adam: Adam::new(config.learning_rate), config })
    }

    /// The alignment config.
    pub fn config(&self) -> &AlignConfig {
        &self.config
    }

    /// The policy so far (the last iterate).
    pub fn policy(&self) -> &Bdm {
        &self.progress.policy
    }

    /// The moving average of the policy's weights so far, when `ema` is on.
    pub fn average(&self) -> Option<&Bdm> {
        self.progress.average.as_ref()
    }

    /// The frozen behavior model.
    pub fn behavior(&self) -> &Bdm {
        &self.behavior
    }

    /// Gives back the aligned policy: the weights' moving average when `ema` is on, else the
    /// last iterate.
    pub fn into_policy(self) -> Bdm {
        self.progress.into_aligned()
    }

    /// The implicit logits `[B, K]` of a batch.
    pub fn logits(&self, batch: &CandidateBatch) -> Tensor<2> {
        let k = batch.values.dims()[1];
        let b = batch.values.dims()[0];
        let energy = |model: &Bdm| {
            let n = &batch.noised;
            model.energy(n.noised.clone(), n.states.clone(), n.t.clone()).reshape([b, k])
        };
        let f_mu = energy(&self.behavior).detach();
        implicit_logits(energy(self.policy()), f_mu, self.config.beta)
    }

    /// The configured loss on a batch, with the score anchor (R1) when its weight is not 0.
    pub fn loss(&self, batch: &CandidateBatch) -> Tensor<1> {
        self.objective(batch, &self.config.loss_fn())
    }

    /// `loss(logits, values)`, plus `anchor * E || x0_pi - x0_mu ||^2` (R1) when the anchor
    /// is on. The anchored form takes f and its action-gradient from one pass per model.
    fn objective(&self, batch: &CandidateBatch, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>) -> Tensor<1> {
        let n = &batch.noised;
        if self.config.anchor == 0.0 {
            let energy = |model: &Bdm| model.energy(n.noised.clone(), n.states.clone(), n.t.clone());
            return self.objective_from(energy(self.policy()), energy(&self.behavior), None, batch, loss);
        }
        let (f_pi, grad_pi) = self.policy().energy_and_gradient(n.noised.clone(), n.states.clone(), n.t.clone(), &[]);
        let (f_mu, grad_mu) = self.behavior.energy_and_gradient(n.noised.clone(), n.states.clone(), n.t.clone(), &[]);
        self.objective_from(f_pi, f_mu, Some((grad_pi, grad_mu)), batch, loss)
    }

    /// The objective from both models' energies `[B K, 1]` and, for the anchor, their
    /// action-gradients `[B K, |A|]`; `mu`'s are held fixed.
    fn objective_from(&self, f_pi: Tensor<2>, f_mu: Tensor<2>, gradients: Option<(Tensor<2>, Tensor<2>)>, batch: &CandidateBatch, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>) -> Tensor<1> {
        let [b, k] = batch.values.dims();
        let logits = implicit_logits(f_pi.reshape([b, k]), f_mu.reshape([b, k]).detach(), self.config.beta);
        let value = loss(logits, batch.values.clone());
        match gradients {
            Some((grad_pi, grad_mu)) => value + score_anchor(grad_pi, grad_mu.detach(), batch.noised.sigma.clone()) * self.config.anchor,
            None => value,
        }
    }

    /// The objective's value and `pi`'s parameter gradients with both networks on the host
    /// ([`HostBdm`], the Flex backend's path: issue 26). The objective itself is
    /// [`objective_from`](Self::objective_from) on leaf tensors holding the energies (and
    /// action-gradients), so autodiff differentiates only the loss, and the host backward pass
    /// takes it from there.
    fn host_objective(&self, batch: &CandidateBatch, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>) -> (f64, GradientsParams) {
        let n = &batch.noised;
        let host = |t: Tensor<2>| t.into_data().try_into_vec::<f32>().expect("f32 tensors");
        let rows = n.noised.dims()[0];
        let action_dim = n.noised.dims()[1];
        let net = &self.behavior.config().net;
        let (noised, states, times) = (host(n.noised.clone()), n.states.clone().map(host), host(n.t.clone()));
        let no_dropout = || vec![vec![1.0f32; rows * net.hidden]; net.blocks];
        let (pi, mu) = (HostBdm::of(self.policy()), HostBdm::of(&self.behavior));
        let anchored = self.config.anchor != 0.0;
        // mu is frozen: without the anchor only its energies are read, from a pass with no tape.
        let (forward_pi, energy_mu, gradients) = in_pool(|| {
            let forward_pi = pi.forward(rows, noised.clone(), states.clone(), &times, no_dropout());
            if anchored {
                let forward_mu = mu.forward(rows, noised, states, &times, no_dropout());
                let gradients = (pi.action_gradient(&forward_pi), mu.action_gradient(&forward_mu));
                (forward_pi, forward_mu.energy().to_vec(), Some(gradients))
            } else {
                let energy_mu = mu.energy(rows, &noised, states.as_deref(), &times);
                (forward_pi, energy_mu, None)
            }
        });

        let device = n.noised.device();
        let tensor = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(values.to_vec(), [rows, width]), &device);
        let f_pi = tensor(forward_pi.energy(), 1).require_grad();
        let grad_pi = gradients.as_ref().map(|(g, _)| tensor(g.gradient(), action_dim).require_grad());
        let leaves = gradients.as_ref().zip(grad_pi.clone()).map(|((_, g_mu), g_pi)| (g_pi, tensor(g_mu.gradient(), action_dim)));
        let value = self.objective_from(f_pi.clone(), tensor(&energy_mu, 1), leaves, batch, loss);
        let loss_value = value.clone().into_scalar::<f64>();
        let graph = value.backward();
        let bar = |leaf: &Tensor<2>| leaf.grad(&graph).map_or_else(|| vec![0.0; leaf.dims().iter().product()], host);
        let f_bar = bar(&f_pi);
        let g_bar = grad_pi.as_ref().map(bar);
        let through_gradient = gradients.as_ref().zip(g_bar.as_deref()).map(|((g_pi, _), g_bar)| (g_pi, g_bar));
        (loss_value, in_pool(|| pi.backward(&forward_pi, through_gradient, Some(&f_bar))))
    }

    /// One Adam step of `pi` on the configured loss, at step index `step` (for the
    /// learning-rate schedule).
    pub fn step(&mut self, batch: &CandidateBatch, step: usize) -> Result<f64, AlignError> {
        self.step_with(batch, step, &self.config.loss_fn())
    }

    /// One Adam step of `pi` on a loss of the caller's, `loss(logits, values)` on the implicit
    /// logits and the candidates' values (both `[B, K]`): how a loss outside [`LossKind`] is
    /// aligned with (docs/extending.md).
    /// On the Flex CPU backend the networks' passes run on the host ([`HostBdm`]: the same
    /// value and gradients up to float rounding, faster); elsewhere through burn's autodiff.
    pub fn step_with(&mut self, batch: &CandidateBatch, step: usize, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>) -> Result<f64, AlignError> {
        let host = batch.values.device() == Device::flex().autodiff();
        self.step_on(batch, step, loss, host)
    }

    /// [`step_with`](Self::step_with) through burn's autodiff on any device: the reference the
    /// host path is tested and benchmarked against.
    pub fn step_through_autodiff(&mut self, batch: &CandidateBatch, step: usize, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>) -> Result<f64, AlignError> {
        self.step_on(batch, step, loss, false)
    }

    fn step_on(&mut self, batch: &CandidateBatch, step: usize, loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>, host: bool) -> Result<f64, AlignError> {
        self.adam.set_learning_rate(self.config.learning_rate_at(step));
        let policy = self.progress.policy.clone();
        let (policy, value) = if host {
            let (value, grads) = self.host_objective(batch, loss);
            self.adam.apply(policy, grads, value)?
        } else {
            let loss = self.objective(batch, loss);
            self.adam.step(policy, loss)?
        };
        self.progress.policy = policy;
        self.progress.average = self.progress.average.take().map(|average| soft_update(average, &self.progress.policy, 1.0 - self.config.ema));
        Ok(value)
    }
}

/// (R1) `E || x0_pi - x0_mu ||^2`, summed over action dimensions and averaged over the rows,
/// where `x0 = (a_t - sigma_t eps) / alpha_t` is a model's prediction of the clean action (what
/// DPM-Solver++ integrates) and `eps = -sigma_t grad f` (M3): `x0_pi - x0_mu =
/// (sigma_t^2 / alpha_t) (grad f_pi - grad f_mu)`, with `alpha_t^2 = 1 - sigma_t^2` (VP). In
/// eps units the weight is `sigma_t^2 / alpha_t^2`: the tilt's own move shrinks as `alpha_t /
/// sigma_t` (eda_align::score_move), so the anchor holds every time to the same share of it.
pub fn score_anchor(grad_pi: Tensor<2>, grad_mu: Tensor<2>, sigma: Tensor<2>) -> Tensor<1> {
    let variance = sigma.square();
    let alpha = (-variance.clone() + 1.0).sqrt();
    ((grad_pi - grad_mu) * (variance / alpha)).square().sum_dim(1).mean()
}

/// Aligns a copy of `behavior` on `set` for `config.steps` steps (states shuffled per epoch);
/// calls `on_step(step, loss)` after each. Everything random comes from `seed`. With a
/// `checkpoint`, the policy, Adam and RNG are saved every `checkpoint.every` steps and a saved
/// state is continued from (the file is removed at the end).
pub fn align(
    behavior: Bdm,
    set: &AlignmentSet,
    config: &AlignConfig,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<Bdm, AlignError> {
    align_with(behavior, set, config, &config.loss_fn(), seed, device, checkpoint, on_step)
}

/// [`align`] on a loss of the caller's instead of `config.loss`: `loss(logits, values)` on the
/// implicit logits `beta (f_pi - f_mu)` and the candidates' values, both `[B, K]`, returning the
/// mean over the B states. Everything else (times, noise, Adam, resume) is [`align`]'s.
#[allow(clippy::too_many_arguments)]
pub fn align_with(
    behavior: Bdm,
    set: &AlignmentSet,
    config: &AlignConfig,
    loss: &dyn Fn(Tensor<2>, Tensor<2>) -> Tensor<1>,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    mut on_step: impl FnMut(usize, f64),
) -> Result<Bdm, AlignError> {
    set.validate_for(&behavior.config().net, "behavior model")?;
    let schedule = behavior.config().schedule;
    let config = &config.matched_to(set)?;
    let set = &*config.labelled(set);
    let mut aligner = Aligner::new(behavior, config.clone())?;
    let mut sampler = EpochSampler::new(set.len(), config.batch_states, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(1));
    let mut start = 0;
    if let Some(c) = checkpoint
        && let Some(state) = c.resume::<AlignmentProgress>(device, config.learning_rate)?
    {
        if state.model.average.is_some() != aligner.progress.average.is_some() {
            return Err(AlignError::Invalid { what: format!("the saved alignment state {} was written with a different `ema` setting", c.path.display()) });
        }
        aligner.progress = state.model;
        aligner.adam = state.adam;
        rng = state.rng;
        start = state.step;
    }
    for _ in 0..start {
        sampler.next_batch();
    }
    for step in start..config.steps {
        let batch = CandidateBatch::draw(set, sampler.next_batch(), &schedule, config.max_time, &mut rng, device);
        let value = aligner.step_with(&batch, step, loss)?;
        on_step(step, value);
        if let Some(c) = checkpoint {
            c.save_if_due(step + 1, config.steps, &aligner.progress, &aligner.adam, &rng)?;
        }
    }
    checkpoint.inspect(|c| c.finish());
    Ok(aligner.into_policy())
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::{ModuleVisitor, Param};
    use eda_models::{BdmConfig, NetConfig, VpSchedule};

    /// The largest difference between two gradient sets over `model`'s parameters, relative to
    /// each parameter's largest entry, and whether both give gradients to the same parameters.
    /// A gradient under 1e-6 in both counts as 0 in both: the head's bias has a gradient of 0 up
    /// to rounding (about 1e-8 here) when the labels sum to 1 per state.
    fn largest_difference(model: &Bdm, a: &GradientsParams, b: &GradientsParams) -> (f64, bool) {
        struct Collect<'a>(&'a GradientsParams, &'a GradientsParams, Vec<(Vec<f32>, Vec<f32>)>, bool);
        impl ModuleVisitor for Collect<'_> {
            fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
                let values = |g: &GradientsParams| g.get::<D>(param.id).map(|t| t.into_data().iter::<f32>().collect::<Vec<_>>());
                match (values(self.0), values(self.1)) {
                    (Some(a), Some(b)) => self.2.push((a, b)),
                    (None, None) => {}
                    _ => self.3 = false,
                }
            }
        }
        let mut collect = Collect(a, b, Vec::new(), true);
        model.visit(&mut collect);
        let largest = |v: &[f32]| v.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        let worst = collect.2.iter().filter(|(a, b)| largest(a).max(largest(b)) >= 1e-6).map(|(a, b)| {
            let error = a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
            (error / largest(a)) as f64
        });
        (worst.fold(0.0, f64::max), collect.3)
    }

    #[test]
    fn the_host_objective_has_the_graphs_value_and_gradients() {
        let device = Device::flex().autodiff();
        let net = NetConfig { action_dim: 3, state_dim: 4, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.0, ..Default::default() };
        let bdm = |seed| Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, seed, &device).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (states, k) = (5, 4);
        let mut uniform = |n: usize| (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
        let set = AlignmentSet { k, action_dim: 3, state_dim: 4, states: uniform(states * 4), actions: uniform(states * k * 3), values: uniform(states * k) };
        let rows: Vec<usize> = (0..states).collect();
        for (loss, anchor) in [(LossKind::Value, 0.0), (LossKind::Value, 0.7), (LossKind::Dpo, 0.0)] {
            let config = AlignConfig { loss, anchor, batch_states: states, ..AlignConfig::default() };
            let mut aligner = Aligner::new(bdm(0), config).unwrap();
            // A policy away from mu, so that the logits and the anchor's difference are not 0.
            aligner.progress.policy = bdm(1);
            let batch = CandidateBatch::draw(&set, &rows, &VpSchedule::default(), 1.0, &mut rng, &device);
            let graph = aligner.objective(&batch, &aligner.config.loss_fn());
            let graph_value = graph.clone().into_scalar::<f64>();
            let graph_grads = GradientsParams::from_grads(graph.backward(), aligner.policy());
            let (host_value, host_grads) = aligner.host_objective(&batch, &aligner.config.loss_fn());
            assert!((host_value - graph_value).abs() <= 1e-5 * graph_value.abs().max(1.0), "{loss:?}, anchor {anchor}: value {host_value} against {graph_value}");
            let (difference, same_parameters) = largest_difference(aligner.policy(), &graph_grads, &host_grads);
            assert!(same_parameters, "{loss:?}, anchor {anchor}: the same parameters get a gradient");
            assert!(difference < 2e-5, "{loss:?}, anchor {anchor}: largest relative gradient difference {difference:.2e}");
        }
    }
}
