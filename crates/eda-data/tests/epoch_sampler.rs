//! The epoch sampler visits every row once per epoch, reproducibly.

use eda_data::{gather_rows, EpochSampler};

#[test]
fn each_epoch_is_a_permutation_and_the_seed_fixes_the_order() {
    let mut sampler = EpochSampler::new(10, 5, 7);
    for epoch in 0..3 {
        let mut seen: Vec<usize> = sampler.next_batch().to_vec();
        seen.extend_from_slice(sampler.next_batch());
        assert_eq!(sampler.epoch(), epoch);
        seen.sort();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
    }
    let a: Vec<usize> = EpochSampler::new(100, 8, 1).next_batch().to_vec();
    let b: Vec<usize> = EpochSampler::new(100, 8, 1).next_batch().to_vec();
    let c: Vec<usize> = EpochSampler::new(100, 8, 2).next_batch().to_vec();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn an_incomplete_tail_is_dropped_and_batches_hold_distinct_rows() {
    let mut sampler = EpochSampler::new(7, 3, 0);
    let mut first_epoch: Vec<usize> = sampler.next_batch().to_vec();
    first_epoch.extend_from_slice(sampler.next_batch());
    first_epoch.sort();
    first_epoch.dedup();
    assert_eq!(first_epoch.len(), 6);
    let third = sampler.next_batch().to_vec();
    assert_eq!(sampler.epoch(), 1);
    let mut distinct = third.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 3);
    assert_eq!(gather_rows(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 2, &[2, 0]), vec![4.0, 5.0, 0.0, 1.0]);
}
