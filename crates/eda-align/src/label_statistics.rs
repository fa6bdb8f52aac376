//! What an alignment set's labels look like to the value loss (M7): the spread of Q among a
//! state's K candidates and how peaked the label distribution softmax(alpha Q) is. A spread
//! far above 1 / alpha makes (M7)'s labels one-hot, and the value loss acts like (M8).

use crate::AlignmentSet;

/// Summary of an [`AlignmentSet`]'s labels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelStatistics {
    /// Mean of every label.
    pub mean: f64,
    /// Smallest label.
    pub min: f64,
    /// Largest label.
    pub max: f64,
    /// Mean over states of the standard deviation among the state's K labels.
    pub within_state_std: f64,
    /// Median over states of `max_k Q - min_k Q`.
    pub median_spread: f64,
    /// Mean over states of the largest weight of `softmax_k(alpha Q)`: 1 / K for equal labels,
    /// 1 for one-hot ones.
    pub mean_top_weight: f64,
}

/// The mean and the population standard deviation of one state's labels: the spread that
/// `within_state_std` averages and [`AlignmentSet::with_spread_capped`] caps.
pub(crate) fn state_mean_and_std(labels: &[f32]) -> (f64, f64) {
    let n = labels.len() as f64;
    let mean = labels.iter().map(|&v| v as f64).sum::<f64>() / n;
    (mean, (labels.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n).sqrt())
}

impl AlignmentSet {
    /// The statistics of the labels, the softmax taken at `alpha` (M7's label scale); NaN for
    /// a set without states.
    pub fn label_statistics(&self, alpha: f64) -> LabelStatistics {
        let groups: Vec<&[f32]> = self.values.chunks_exact(self.k.max(1)).collect();
        if groups.is_empty() {
            let nan = f64::NAN;
            return LabelStatistics { mean: nan, min: nan, max: nan, within_state_std: nan, median_spread: nan, mean_top_weight: nan };
        }
        let mut spreads = Vec::with_capacity(groups.len());
        let (mut sum, mut min, mut max, mut std_sum, mut top_sum) = (0.0, f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
        for group in &groups {
            let q: Vec<f64> = group.iter().map(|&v| v as f64).collect();
            let (lo, hi) = q.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let group_sum = q.iter().sum::<f64>();
            (sum, min, max) = (sum + group_sum, min.min(lo), max.max(hi));
            std_sum += state_mean_and_std(group).1;
            // The top weight is 1 / sum_k exp(alpha (Q_k - Q_max)).
            top_sum += 1.0 / q.iter().map(|v| (alpha * (v - hi)).exp()).sum::<f64>();
            spreads.push(hi - lo);
        }
        spreads.sort_by(f64::total_cmp);
        let states = groups.len();
        let median_spread = if states % 2 == 1 { spreads[states / 2] } else { (spreads[states / 2 - 1] + spreads[states / 2]) / 2.0 };
        LabelStatistics {
            mean: sum / self.values.len() as f64,
            min,
            max,
            within_state_std: std_sum / states as f64,
            median_spread,
            mean_top_weight: top_sum / states as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(k: usize, values: Vec<f32>) -> AlignmentSet {
        let n = values.len() / k;
        AlignmentSet { k, action_dim: 1, state_dim: 0, states: vec![], actions: vec![0.0; n * k], values }
    }

    /// Two candidates `ln 3 / alpha` apart weigh 3 : 1, so the top weight is 3/4; equal labels
    /// give 1 / K; a gap of 50 / alpha is one-hot to double precision.
    #[test]
    fn top_weight_matches_the_softmax_in_closed_form() {
        let alpha = 3.0;
        let gap = (3.0f64.ln() / alpha) as f32;
        let stats = set(2, vec![10.0, 10.0 + gap]).label_statistics(alpha);
        assert!((stats.mean_top_weight - 0.75).abs() < 1e-6, "{stats:?}");
        assert!((stats.median_spread - gap as f64).abs() < 1e-6 && (stats.within_state_std - gap as f64 / 2.0).abs() < 1e-6);
        let flat = set(4, vec![5.0; 8]).label_statistics(alpha);
        assert!((flat.mean_top_weight - 0.25).abs() < 1e-12 && flat.median_spread == 0.0);
        let sharp = set(2, vec![0.0, 50.0 / alpha as f32]).label_statistics(alpha);
        assert!(sharp.mean_top_weight > 1.0 - 1e-12);
        assert!(set(2, vec![]).label_statistics(alpha).mean_top_weight.is_nan(), "an empty set has no statistics, and no panic");
    }

    /// Mean, extremes and the median spread over three states of spreads 1, 2 and 4.
    #[test]
    fn spreads_and_extremes_are_per_state() {
        let stats = set(2, vec![0.0, 1.0, 3.0, 5.0, -4.0, 0.0]).label_statistics(1.0);
        assert_eq!((stats.min, stats.max, stats.median_spread), (-4.0, 5.0, 2.0));
        assert!((stats.mean - 5.0 / 6.0).abs() < 1e-12);
    }
}
