//! The walkthroughs of docs/extending.md, done from outside the workspace's library crates and
//! checked against answers known in closed form: a loss of one's own aligned with
//! `align_with`, a behavior model of one's own trained with `pretrain` and checkpointed, and a
//! dataset recipe of one's own against the evaluator's episodes.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_downstream_example::{bandit_shares, feedback_action, feedback_dataset, logit_regression_loss, target_share, BanditShares, MeanPolicy, MeanPolicyConfig};
use eda_envs::{evaluate, LocomotionTask};
use eda_models::checkpoint;
use eda_models::{pretrain, BehaviorData, LearningRateDecay, PretrainConfig};

/// (M1) on the bandit, for EDA's value loss and for the user's logit-regression loss: both
/// move the behavior's 0.5 near +1 to within 0.1 of e / (1 + e).
#[test]
fn a_loss_of_ones_own_aligns_the_bandit_to_its_analytic_target() {
    let BanditShares { behavior: before, value, regression } = bandit_shares();
    let target = target_share();
    println!("share near +1: behavior {before:.3}, value (M7) {value:.3}, logit regression {regression:.3}, target {target:.3}");
    assert!((before - 0.5).abs() < 0.05, "the behavior model is not bimodal: {before}");
    assert!((value - target).abs() < 0.1, "value loss: {value} against {target}");
    assert!((regression - target).abs() < 0.1, "logit regression: {regression} against {target}");
}

/// The loss is zero exactly at logits `alpha q + c` and positive elsewhere.
#[test]
fn the_logit_regression_loss_vanishes_at_alpha_q_plus_a_constant() {
    let device = Device::flex();
    let q = Tensor::<2>::from_data(TensorData::new(vec![0.0f32, 1.0, 3.0, -2.0, 0.5, 0.5], [2, 3]), &device);
    let at_optimum = q.clone() * 2.0 + 7.0;
    let off = q.clone() * 1.5;
    let loss = |logits: Tensor<2>| logit_regression_loss(logits, q.clone(), 2.0).into_scalar::<f32>();
    assert!(loss(at_optimum).abs() < 1e-5);
    // Off by 0.5 q: per state mean_k (0.5 (q_k - mean q))^2.
    let expected = (0.25 * (14.0 / 3.0) / 3.0 + 0.25 * (25.0 / 6.0) / 3.0) / 2.0;
    assert!((loss(off) - expected).abs() < 1e-5, "{} against {expected}", loss(q.clone() * 1.5));
}

/// A behavior model of one's own through the pretraining loop: least squares reaches the data's
/// mean action, and the checkpoint reads back the same parameters.
#[test]
fn a_baseline_of_ones_own_trains_to_the_mean_action_and_checkpoints() {
    let device = Device::flex().autodiff();
    let actions: Vec<f32> = (0..4000).flat_map(|i| [0.3 + ((i % 7) as f32 - 3.0) * 0.1, -0.6 + ((i % 5) as f32 - 2.0) * 0.2]).collect();
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 2, state_dim: 0 };
    let model = MeanPolicy::new(MeanPolicyConfig { action_dim: 2 }, 0, &device);
    let config = PretrainConfig { steps: 400, batch_size: 256, learning_rate: 0.05, decay: LearningRateDecay::Linear };
    let model = pretrain(model, data, &config, 0, &device, None, |_, _| {}).expect("pretraining");
    let mean = [actions.iter().step_by(2).sum::<f32>() / 4000.0, actions.iter().skip(1).step_by(2).sum::<f32>() / 4000.0];
    let fitted = model.action();
    for (f, m) in fitted.iter().zip(mean) {
        assert!((f - m).abs() < 0.01, "fitted {fitted:?}, data mean {mean:?}");
    }
    let path = std::env::temp_dir().join(format!("eda-mean-policy-{}.ckpt", std::process::id()));
    checkpoint::save(&model.valid(), &path).expect("saving");
    let loaded: MeanPolicy = checkpoint::load(&path, &Device::flex()).expect("loading");
    std::fs::remove_file(&path).ok();
    assert_eq!(loaded.action(), fitted);
}

/// A dataset recipe of one's own: the set validates, survives Parquet unchanged, and each of
/// its episodes has the length and return the evaluator gives the same policy from the same
/// reset seed.
#[test]
fn a_recipe_of_ones_own_matches_the_evaluators_episodes() {
    let task = LocomotionTask::Hopper;
    let seeds = [11, 12, 13];
    let set = feedback_dataset(task, &seeds).expect("rolling out");
    let path = std::env::temp_dir().join(format!("eda-feedback-{}.parquet", std::process::id()));
    set.write_parquet(&path).expect("writing");
    let read = eda_data::Transitions::read_parquet(&path).expect("reading");
    std::fs::remove_file(&path).ok();
    assert_eq!(read, set);

    let a = task.action_dim();
    let mut policy = |observations: &[f32], rows: usize| (0..rows).flat_map(|r| feedback_action(&observations[r * task.observation_dim()..], a)).collect::<Vec<f32>>();
    let evaluation = evaluate(task, &mut policy, &seeds, |_, _| {}).expect("evaluating");
    for (episode, outcome) in evaluation.episodes.iter().enumerate() {
        let rows: Vec<usize> = (0..set.len()).filter(|&i| set.episode_ids()[i] == episode as u64).collect();
        let dataset_return: f64 = rows.iter().map(|&i| set.rewards()[i] as f64).sum();
        assert_eq!(rows.len(), outcome.length, "episode {episode}");
        assert!((dataset_return - outcome.episode_return).abs() < 1e-3 * outcome.episode_return.abs().max(1.0), "episode {episode}: {dataset_return} against {}", outcome.episode_return);
        assert_eq!(set.terminals()[*rows.last().unwrap()], outcome.terminated);
    }
}
