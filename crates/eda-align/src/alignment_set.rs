//! The alignment set: for each state, K candidate actions and their values (METHOD.md,
//! "Alignment set"), built once and reused by every alignment run on it.

use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::Critic;
use eda_data::ToyTask;
use eda_models::{DpmSolver, NetConfig, NoisePredictor};
use rand::Rng;

use crate::label_statistics::state_mean_and_std;
use crate::AlignError;

/// `N` states, each with `K` candidate actions and their labels, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignmentSet {
    /// Candidates per state.
    pub k: usize,
    /// |A|.
    pub action_dim: usize,
    /// |S|; 0 for a bandit.
    pub state_dim: usize,
    /// `[N, |S|]` (empty for a bandit).
    pub states: Vec<f32>,
    /// `[N, K, |A|]`.
    pub actions: Vec<f32>,
    /// `[N, K]`: the critic's Q or the toy energy of each candidate.
    pub values: Vec<f32>,
}

impl AlignmentSet {
    /// Number of states.
    pub fn len(&self) -> usize {
        self.values.len() / self.k
    }

    /// At most `count` state indices, evenly spaced over the set (all of them when it has no
    /// more): the states a diagnostic is measured on.
    pub fn spread_states(&self, count: usize) -> Vec<usize> {
        let (n, m) = (self.len(), count.min(self.len()));
        (0..m).map(|i| i * n / m).collect()
    }

    /// The set with each state's values shrunk toward their mean where their (population)
    /// standard deviation exceeds `cap`, to exactly `cap`; other states are unchanged. Labels
    /// `softmax(alpha Q / beta)` then tilt no state by more than `alpha cap / beta` nats per
    /// standard deviation of its own candidates (R3).
    pub fn with_spread_capped(&self, cap: f64) -> AlignmentSet {
        let mut values = self.values.clone();
        for group in values.chunks_exact_mut(self.k) {
            let (mean, std) = state_mean_and_std(group);
            if std > cap {
                let shrink = cap / std;
                group.iter_mut().for_each(|v| *v = (mean + (*v as f64 - mean) * shrink) as f32);
            }
        }
        AlignmentSet { values, ..self.clone() }
    }

    /// Whether there are no states.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Checks that every array has the length the dims imply and holds finite numbers.
    pub fn validate(&self) -> Result<(), AlignError> {
        let n = self.len();
        let fail = |why: String| Err(AlignError::Invalid { what: format!("alignment set: {why}") });
        if self.k < 2 {
            return fail(format!("K must be at least 2, got {}", self.k));
        }
        if n == 0 || self.values.len() != n * self.k {
            return fail(format!("{} values do not make whole groups of K = {}", self.values.len(), self.k));
        }
        if self.actions.len() != n * self.k * self.action_dim {
            return fail(format!("{} action values, expected {n} x {} x {}", self.actions.len(), self.k, self.action_dim));
        }
        if self.states.len() != n * self.state_dim {
            return fail(format!("{} state values, expected {n} x {}", self.states.len(), self.state_dim));
        }
        if self.actions.iter().chain(&self.values).chain(&self.states).any(|v| !v.is_finite()) {
            return fail("NaN or infinite entries".into());
        }
        Ok(())
    }

    /// [`Self::validate`], and that a model built for `net` (named `model` in the error) takes
    /// this set's candidates and states.
    pub fn validate_for(&self, net: &NetConfig, model: &str) -> Result<(), AlignError> {
        self.validate()?;
        if (net.action_dim, net.state_dim) != (self.action_dim, self.state_dim) {
            return Err(AlignError::Invalid {
                what: format!("alignment set has |A| = {}, |S| = {}; the {model} was built for |A| = {}, |S| = {}", self.action_dim, self.state_dim, net.action_dim, net.state_dim),
            });
        }
        Ok(())
    }

    /// The toy alignment set: `groups` groups of K behavior samples from the task's generator,
    /// labelled by their energies (as the reference code does; no behavior model involved).
    pub fn from_toy(task: ToyTask, groups: usize, k: usize, rng: &mut impl Rng) -> Result<Self, AlignError> {
        let samples = task.sample(groups * k, rng);
        let set = Self { k, action_dim: 2, state_dim: 0, states: vec![], actions: samples.points, values: samples.energies };
        set.validate()?;
        Ok(set)
    }

    /// K candidates per state from a behavior model's sampler, labelled by the critic's
    /// `Q(s, a)`, in chunks of `chunk` states.
    #[allow(clippy::too_many_arguments)]
    pub fn from_critic(
        model: &impl NoisePredictor,
        solver: &DpmSolver,
        states: &[f32],
        k: usize,
        chunk: usize,
        critic: &impl Critic,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Self, AlignError> {
        let (action_dim, state_dim) = (model.action_dim(), model.state_dim());
        if critic.dims() != (state_dim, action_dim) {
            return Err(AlignError::Invalid { what: format!("the critic takes (|S|, |A|) = {:?}, the behavior model {:?}", critic.dims(), (state_dim, action_dim)) });
        }
        if state_dim == 0 || states.is_empty() || states.len() % state_dim != 0 {
            return Err(AlignError::Invalid { what: format!("states: {} values are not whole rows of {state_dim}", states.len()) });
        }
        let mut set = Self { k, action_dim, state_dim, states: states.to_vec(), actions: vec![], values: vec![] };
        for rows in states.chunks(chunk.max(1) * state_dim) {
            let b = rows.len() / state_dim;
            let tensor = Tensor::<2>::from_data(TensorData::new(rows.to_vec(), [b, state_dim]), device);
            let actions = solver.sample(model, Some(tensor), b, k, rng, device)?;
            let actions = actions.into_data().try_into_vec::<f32>().map_err(|e| AlignError::Invalid { what: format!("{e:?}") })?;
            let repeated: Vec<f32> = rows.chunks(state_dim).flat_map(|s| std::iter::repeat_n(s, k).flatten().copied()).collect();
            let values = critic.q_values(&repeated, &actions, b * k, device)?;
            set.actions.extend(actions);
            set.values.extend(values);
        }
        set.validate()?;
        Ok(set)
    }
}
