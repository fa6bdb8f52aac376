//! Diagnostic (issue 25): how well the critic ranks a state's candidates, measured in the
//! simulator. On some of the alignment set's states, each of the K candidates (the BDM's own
//! samples, labelled with the critic's Q) is executed from the restored state and the BDM then
//! acts plainly for a fixed horizon, every candidate of a state with the same sampler noise
//! (`eda_envs::candidate_returns`); the discounted return is the candidate's value under the
//! behavior policy, the quantity the critic's Q estimates. Per state, the critic's ranking is
//! compared with it: Spearman's correlation, and what picking by Q, by the best return or by
//! the alignment's tilt `softmax(alpha Q / beta)` gains over the candidates' mean return.
//! Across states, it also asks whether Q's pick leans the same way in every state (a bias that
//! best-of-n repeats at every step of an episode), whatever the returns say. For an EDA
//! method the candidates and the continuation are its aligned model's, so the same numbers say
//! whether a best-of-N pick still helps once the policy has been tilted toward Q.

use burn::tensor::{Device, Tensor, TensorData};
use eda_align::AlignmentSet;
use eda_envs::{candidate_returns, LocomotionTask};
use eda_models::{standard_normal, Bdm, DpmSolver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::results_store::mean_std;

/// Which states and how far; off (no rollouts) while `states` is 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CriticRankingConfig {
    /// Alignment-set states rolled out (evenly spaced over the set), K rollouts each.
    pub states: usize,
    /// Environment steps per rollout, the candidate's included (discounted by the critic's
    /// discount; 0.99^100 = 0.37 of the weight lies beyond 100 steps).
    pub horizon: usize,
    /// Measure on the states each method's own episodes visit (its evaluation's seeds, one
    /// state every `horizon` steps per live episode) with K fresh candidates of the BDM it acts
    /// with each, labelled by the critic, instead of on the alignment set's dataset states.
    pub visited: bool,
}

impl Default for CriticRankingConfig {
    fn default() -> Self {
        Self { states: 0, horizon: 100, visited: false }
    }
}

/// The critic's ranking against the simulator's returns, means over the states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticRanking {
    /// States rolled out.
    pub states: usize,
    /// Steps per rollout.
    pub horizon: usize,
    /// The candidates' mean discounted return (the behavior policy's value).
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_return: f64,
    /// Spearman's rank correlation between Q and the return among a state's K candidates.
    #[serde(deserialize_with = "nan_if_null")]
    pub spearman: f64,
    /// Share of the states where that correlation is positive.
    #[serde(deserialize_with = "nan_if_null")]
    pub positive_share: f64,
    /// Return of the candidate with the highest Q, minus the candidates' mean return.
    #[serde(deserialize_with = "nan_if_null")]
    pub top_q_gain: f64,
    /// Return of the best candidate, minus the mean: what a perfect ranking would gain.
    #[serde(deserialize_with = "nan_if_null")]
    pub best_gain: f64,
    /// Mean return under the tilt's labels `softmax(alpha Q / beta)`, minus the plain mean:
    /// how much better the alignment's target is than the behavior policy, by the simulator.
    #[serde(deserialize_with = "nan_if_null")]
    pub tilt_gain: f64,
    /// How systematically the top-Q candidate sits off its state's candidates, in the action
    /// dimension where it does most: per state, the pick's offset from the candidates' mean in
    /// their standard deviations; per dimension, Student's t of that offset over the states;
    /// the largest |t|. Picks unrelated to the action's direction give about the largest of
    /// |A| standard normals (1-2.5); a critic that prefers one direction in every state gives
    /// far more. NaN with fewer than two states.
    #[serde(default, deserialize_with = "nan_if_null")]
    pub shift_t: f64,
    /// The mean offset (in candidate standard deviations) in that dimension, with its sign.
    #[serde(default, deserialize_with = "nan_if_null")]
    pub shift: f64,
    /// That action dimension (0-based).
    #[serde(default)]
    pub shift_dimension: usize,
    /// Student's t of the pick's offset in every action dimension, with its sign (NaN where a
    /// dimension's candidates never differ, or its offsets are all equal).
    #[serde(default, deserialize_with = "nans_if_null")]
    pub shift_t_by_dimension: Vec<f64>,
}

/// JSON has no NaN (serde_json writes it as `null`): a correlation or a t over constant values
/// reads back as NaN, so a cached or recorded ranking round-trips.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_if_null`] for each value of a list.
fn nans_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// [`CriticRanking`]'s `shift_t`, `shift`, `shift_dimension` and `shift_t_by_dimension` of the
/// argmax-Q picks: `q` is `[M, K]`, `actions` `[M, K, A]`, both row-major.
pub fn selection_shift(q: &[f64], actions: &[f32], k: usize, a: usize) -> (f64, f64, usize, Vec<f64>) {
    let m = q.len() / k;
    let mut offsets = vec![Vec::with_capacity(m); a];
    for (q, x) in q.chunks_exact(k).zip(actions.chunks_exact(k * a)) {
        let pick = top_q(q);
        for (d, offsets) in offsets.iter_mut().enumerate() {
            let column: Vec<f64> = (0..k).map(|i| f64::from(x[i * a + d])).collect();
            let (mean, std) = mean_std(&column);
            if std > 0.0 {
                offsets.push((column[pick] - mean) / std);
            }
        }
    }
    let mut largest = (f64::NAN, f64::NAN, 0);
    let mut by_dimension = vec![f64::NAN; a];
    for (d, offsets) in offsets.iter().enumerate().filter(|(_, o)| o.len() >= 2) {
        let (mean, std) = mean_std(offsets);
        // A t over equal offsets is undefined (and JSON would read an infinite one back as NaN).
        if std == 0.0 {
            continue;
        }
        let t = mean * (offsets.len() as f64).sqrt() / std;
        by_dimension[d] = t;
        if largest.0.is_nan() || t.abs() > largest.0.abs() {
            largest = (t, mean, d);
        }
    }
    (largest.0.abs(), largest.1, largest.2, by_dimension)
}

/// The index of a state's highest-Q candidate.
fn top_q(q: &[f64]) -> usize {
    (0..q.len()).max_by(|&a, &b| q[a].total_cmp(&q[b])).expect("k >= 1")
}

/// Ranks (1-based) with ties given their mean rank.
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        for &o in &order[i..=j] {
            ranks[o] = (i + j) as f64 / 2.0 + 1.0;
        }
        i = j + 1;
    }
    ranks
}

/// Spearman's rank correlation (Pearson's on the ranks); 0 where either side is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    pearson(&ranks(x), &ranks(y))
}

/// Pearson's correlation; 0 where either side is constant.
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let cov: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let (vx, vy) = (x.iter().map(|a| (a - mx).powi(2)).sum::<f64>(), y.iter().map(|b| (b - my).powi(2)).sum::<f64>());
    if vx == 0.0 || vy == 0.0 {
        0.0
    } else {
        cov / (vx * vy).sqrt()
    }
}

/// The summary of `q` against `returns`, both `[M, K]` row-major, with the tilt
/// `softmax(sharpness q)` per state (`sharpness` = alpha / beta); `actions` are the
/// candidates, `[M, K, A]`.
pub fn summarise(q: &[f64], returns: &[f64], actions: &[f32], (k, a): (usize, usize), sharpness: f64, horizon: usize) -> CriticRanking {
    let m = q.len() / k;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mut corr, mut positive, mut top, mut best, mut tilt, mut value) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (q, g) in q.chunks_exact(k).zip(returns.chunks_exact(k)) {
        let plain = mean(g);
        let rho = spearman(q, g);
        corr += rho;
        positive += f64::from(u8::from(rho > 0.0));
        let argmax = top_q(q);
        top += g[argmax] - plain;
        best += g.iter().copied().fold(f64::NEG_INFINITY, f64::max) - plain;
        let q_max = q[argmax];
        let weights: Vec<f64> = q.iter().map(|&x| (sharpness * (x - q_max)).exp()).collect();
        let total: f64 = weights.iter().sum();
        tilt += weights.iter().zip(g).map(|(w, r)| w / total * r).sum::<f64>() - plain;
        value += plain;
    }
    let per = |x: f64| x / m as f64;
    let (shift_t, shift, shift_dimension, shift_t_by_dimension) = selection_shift(q, actions, k, a);
    CriticRanking {
        states: m,
        horizon,
        mean_return: per(value),
        spearman: per(corr),
        positive_share: per(positive),
        top_q_gain: per(top),
        best_gain: per(best),
        tilt_gain: per(tilt),
        shift_t,
        shift,
        shift_dimension,
        shift_t_by_dimension,
    }
}

/// Rolls out every candidate of `count` of `set`'s states (evenly spaced; `behavior`
/// continuing with `solver`'s plain samples, common noise per state) and summarises the set's
/// labels against the returns.
#[allow(clippy::too_many_arguments)]
pub fn critic_ranking(
    task: LocomotionTask,
    set: &AlignmentSet,
    count: usize,
    behavior: &Bdm,
    solver: &DpmSolver,
    horizon: usize,
    (discount, sharpness): (f64, f64),
    seed: u64,
    device: &Device,
) -> Result<CriticRanking, String> {
    let rows = set.spread_states(count);
    let (s, a, k, m) = (set.state_dim, set.action_dim, set.k, rows.len());
    let states = eda_data::gather_rows(&set.states, s, &rows);
    let candidates = eda_data::gather_rows(&set.actions, k * a, &rows);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let policy = |observations: &[f32], groups: &[usize]| -> Result<Vec<f32>, eda_envs::EnvError> {
        let noise: Vec<f32> = standard_normal(m, a, &mut rng, device).into_data().iter::<f32>().collect();
        let x: Vec<f32> = groups.iter().flat_map(|&g| noise[g * a..(g + 1) * a].iter().copied()).collect();
        let n = groups.len();
        let x = Tensor::<2>::from_data(TensorData::new(x, [n, a]), device);
        let obs = Tensor::<2>::from_data(TensorData::new(observations.to_vec(), [n, s]), device);
        Ok(solver.sample_from_noise(behavior, x, Some(obs)).into_data().iter::<f32>().collect())
    };
    let returns = candidate_returns(task, &states, &candidates, k, horizon, discount, policy).map_err(|e| e.to_string())?;
    let q: Vec<f64> = eda_data::gather_rows(&set.values, k, &rows).into_iter().map(f64::from).collect();
    Ok(summarise(&q, &returns, &candidates, (k, a), sharpness, horizon))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_matches_its_closed_form() {
        // No ties: 1 - 6 sum d^2 / (n (n^2 - 1)); d = (0, 1, 1, 0) gives 1 - 12 / 60.
        assert!((spearman(&[1.0, 2.0, 3.0, 4.0], &[10.0, 30.0, 20.0, 40.0]) - 0.8).abs() < 1e-12);
        assert!((spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        // Ties share their mean rank: ranks (1.5, 1.5, 3) against (1, 2, 3): r = 0.866.
        assert!((spearman(&[5.0, 5.0, 7.0], &[1.0, 2.0, 3.0]) - 0.75f64.sqrt()).abs() < 1e-12);
        assert_eq!(spearman(&[1.0, 1.0], &[1.0, 2.0]), 0.0);
    }

    #[test]
    fn a_critic_that_is_the_return_ranks_perfectly_and_its_negation_worst() {
        let returns = [1.0, 4.0, 2.0, 3.0, 8.0, 6.0, 7.0, 5.0];
        let actions = [0.0; 8];
        let exact = summarise(&returns, &returns, &actions, (4, 1), 1e6, 100);
        assert_eq!((exact.states, exact.spearman, exact.positive_share), (2, 1.0, 1.0));
        assert!((exact.mean_return - 4.5).abs() < 1e-12);
        assert!((exact.top_q_gain - 1.5).abs() < 1e-12 && (exact.best_gain - 1.5).abs() < 1e-12);
        // A very sharp tilt is the argmax.
        assert!((exact.tilt_gain - 1.5).abs() < 1e-9);
        let negated: Vec<f64> = returns.iter().map(|r| -r).collect();
        let backwards = summarise(&negated, &returns, &actions, (4, 1), 0.0, 100);
        assert_eq!((backwards.spearman, backwards.positive_share), (-1.0, 0.0));
        assert!((backwards.top_q_gain + 1.5).abs() < 1e-12);
        // A flat tilt (sharpness 0) is the plain mean.
        assert!(backwards.tilt_gain.abs() < 1e-12);
    }

    #[test]
    fn a_critic_that_prefers_one_direction_shifts_its_picks_and_an_unrelated_one_does_not() {
        use rand::Rng;
        // Box-Muller: one standard normal from two uniforms.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut normal = move || (-2.0 * (1.0 - rng.random::<f64>()).ln()).sqrt() * (std::f64::consts::TAU * rng.random::<f64>()).cos();
        let (m, k, a) = (200, 16, 3);
        let actions: Vec<f32> = (0..m * k * a).map(|_| normal() as f32).collect();
        // Q = -a_1 in every state: the pick is each state's smallest a_1, whose offset from the
        // mean of 16 normals is -1.80 sample standard deviations on average (std 0.36 over
        // states, by simulation), so t is about 1.80 / 0.36 * sqrt(200) = 70.
        let leaning: Vec<f64> = (0..m * k).map(|r| -f64::from(actions[r * a + 1])).collect();
        let (t, shift, dimension, by_dimension) = selection_shift(&leaning, &actions, k, a);
        assert!(t > 40.0 && (shift + 1.8).abs() < 0.1 && dimension == 1, "t {t}, shift {shift}, dimension {dimension}");
        // Signed: the lean is toward smaller a_1; the other coordinates are unrelated to Q.
        assert!(by_dimension[1] == -t && by_dimension[0].abs() < 3.5 && by_dimension[2].abs() < 3.5, "{by_dimension:?}");
        // Q independent of the actions: the picks' offsets average out (|t| of 3 standard
        // normals stays under 3.5 with probability > 0.998).
        let unrelated: Vec<f64> = (0..m * k).map(|_| normal()).collect();
        let (t, shift, _, _) = selection_shift(&unrelated, &actions, k, a);
        assert!(t < 3.5 && shift.abs() < 0.3, "t {t}, shift {shift}");
    }

    #[test]
    fn a_ranking_with_nans_reads_back_from_json() {
        let returns = [1.0, 2.0, 3.0, 4.0];
        let mut ranking = summarise(&returns, &returns, &[0.0; 4], (4, 1), 1.0, 10);
        // One state: no t over states, and a dimension whose candidates never differ.
        assert!(ranking.shift_t.is_nan());
        ranking.shift_t_by_dimension = vec![f64::NAN, 2.0];
        let json = serde_json::to_string(&ranking).unwrap();
        assert!(json.contains("null"), "{json}");
        let back: CriticRanking = serde_json::from_str(&json).unwrap();
        assert!(back.shift_t.is_nan() && back.shift.is_nan() && back.shift_t_by_dimension[0].is_nan());
        assert_eq!((back.spearman, back.shift_t_by_dimension[1], back.states), (ranking.spearman, 2.0, ranking.states));
    }
}
