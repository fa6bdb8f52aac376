//! A 1D bandit aligned from the library crates alone: the behavior policy puts half its mass
//! near -1 and half near +1, the reward is 1 near +1 and 0 near -1, and (M1) says the aligned
//! policy at alpha = beta = 1 puts e / (1 + e) = 0.731 of its mass near +1. Prints the shares
//! of the behavior model, of EDA's value loss (M7) and of this crate's own logit-regression
//! loss; `tests/extending.rs` asserts them. `scripts/test.sh` builds it as
//! `target/release/eda-downstream-example`.

use eda_downstream_example::{bandit_shares, target_share};

fn main() {
    let s = bandit_shares();
    println!("share of actions near +1: behavior {:.3}, value loss (M7) {:.3}, logit regression {:.3}, (M1) target {:.3}", s.behavior, s.value, s.regression, target_share());
}
