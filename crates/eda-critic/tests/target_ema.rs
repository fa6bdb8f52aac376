//! The target Q moves by exactly the EMA rule, and only through it.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};
use eda_critic::{train_iql, Iql, IqlConfig, IqlNetConfig, TwinQ};

mod common;
use common::random_transitions;

struct Flatten(Vec<f32>);

impl ModuleVisitor for Flatten {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.0.extend(param.val().into_data().iter::<f32>());
    }
}

fn weights(q: &TwinQ) -> Vec<f32> {
    let mut flatten = Flatten(Vec::new());
    q.visit(&mut flatten);
    flatten.0
}

#[test]
fn one_step_moves_the_target_by_the_ema_rule() {
    let device = Device::flex().autodiff();
    let iql = Iql::new(IqlNetConfig { state_dim: 3, action_dim: 2, hidden: vec![16, 16], layer_norm: false }, 0, &device).unwrap();
    let online_before = weights(iql.online_q());
    assert_eq!(weights(iql.target_q()), online_before, "the target starts as a copy");

    let rate = 0.005;
    let config = IqlConfig { steps: 1, batch_size: 32, target_rate: rate, learning_rate: 1e-2, ..IqlConfig::default() };
    let iql = train_iql(iql, &random_transitions(64, 3, 2, None, 3), &config, 0, &device, None, |_, _| {}).unwrap();
    let online_after = weights(iql.online_q());
    let target_after = weights(iql.target_q());
    let moved = online_after.iter().zip(&online_before).filter(|(a, b)| a != b).count();
    assert!(moved > online_after.len() / 2, "the Q step must change the online weights ({moved} moved)");

    let mut worst = 0.0f32;
    for ((t, before), after) in target_after.iter().zip(&online_before).zip(&online_after) {
        let hand = (1.0 - rate as f32) * before + rate as f32 * after;
        worst = worst.max((t - hand).abs() / hand.abs().max(1e-3));
    }
    eprintln!("{} target weights, worst relative deviation from the hand-computed EMA {worst:.2e}", target_after.len());
    assert!(worst < 1e-6, "target deviates from (1 - rate) target + rate online by {worst}");
}
