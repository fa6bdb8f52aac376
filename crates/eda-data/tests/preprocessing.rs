//! Observation normalisation, the locomotion reward scale and nested data-fraction subsets.

use eda_data::benchmark::random_transitions;
use eda_data::{fraction_subset, locomotion_reward_scale, ObservationNormalizer, TransitionColumns, Transitions, TransitionsMeta};

#[test]
fn normalised_observations_have_zero_mean_and_unit_std_and_the_stats_round_trip() {
    let set = random_transitions(5000, 4, 2, 1).unwrap();
    let stats = ObservationNormalizer::fit(&set);
    let mut obs = set.observations().to_vec();
    stats.apply(&mut obs).unwrap();
    for j in 0..4 {
        let column: Vec<f64> = obs.iter().skip(j).step_by(4).map(|&v| v as f64).collect();
        let mean = column.iter().sum::<f64>() / column.len() as f64;
        let var = column.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / column.len() as f64;
        assert!(mean.abs() < 1e-5 && (var - 1.0).abs() < 1e-4, "dim {j}: mean {mean}, var {var}");
    }
    let path = std::env::temp_dir().join(format!("eda-norm-{}.json", std::process::id()));
    stats.save(&path).unwrap();
    assert_eq!(ObservationNormalizer::load(&path).unwrap(), stats);
    let mut wrong = vec![0.0; 10];
    assert_eq!(stats.apply(&mut wrong).unwrap_err().to_string(), "observations: 10 values are not rows of 4 (the normalizer's width)");
}

fn episodes(returns: &[&[f32]]) -> Transitions {
    let rewards: Vec<f32> = returns.iter().flat_map(|e| e.iter().copied()).collect();
    let ids: Vec<u64> = returns.iter().enumerate().flat_map(|(i, e)| std::iter::repeat_n(i as u64, e.len())).collect();
    let n = rewards.len();
    let meta = TransitionsMeta { environment: "test".into(), source: "hand".into(), seed: 0, observation_dim: 1, action_dim: 1 };
    let columns = TransitionColumns {
        observations: vec![0.0; n],
        actions: vec![0.0; n],
        next_observations: vec![0.0; n],
        rewards,
        terminals: vec![false; n],
        timeouts: vec![false; n],
        episode_ids: ids,
    };
    Transitions::new(meta, columns, "hand").unwrap()
}

#[test]
fn the_reward_scale_is_1000_over_the_episode_return_range() {
    // Returns 6, 1 and 10.5: the range is 9.5.
    let set = episodes(&[&[1.0, 2.0, 3.0], &[1.0], &[10.0, 0.5]]);
    assert!((locomotion_reward_scale(&set).unwrap() - 1000.0 / 9.5).abs() < 1e-9);
    let flat = episodes(&[&[1.0, 1.0], &[2.0]]);
    assert!(locomotion_reward_scale(&flat).unwrap_err().to_string().contains("all 2 episodes return 2"));
}

#[test]
fn fraction_subsets_have_exact_sizes_are_reproducible_and_nested() {
    let n = 123_457;
    let one = fraction_subset(n, 0.01, 5).unwrap();
    let ten = fraction_subset(n, 0.1, 5).unwrap();
    let all = fraction_subset(n, 1.0, 5).unwrap();
    assert_eq!((one.len(), ten.len(), all.len()), (1235, 12346, n));
    assert_eq!(fraction_subset(n, 0.01, 5).unwrap(), one);
    assert_ne!(fraction_subset(n, 0.01, 6).unwrap(), one);
    let ten_set: std::collections::HashSet<usize> = ten.iter().copied().collect();
    assert!(one.iter().all(|i| ten_set.contains(i)), "the 1 % subset is not inside the 10 % one");
    assert!(fraction_subset(n, 0.0, 5).is_err() && fraction_subset(n, 1.5, 5).is_err());
    let set = random_transitions(1000, 3, 2, 0).unwrap();
    let sub = set.subset(&fraction_subset(1000, 0.1, 1).unwrap()).unwrap();
    assert_eq!(sub.len(), 100);
    assert_eq!(sub.meta(), set.meta());
}
