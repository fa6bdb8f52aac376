//! Random transitions for the critic tests that need data of some shape and no meaning.

use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `rows` transitions with uniform [-1, 1) states, actions and rewards, terminal every
/// `terminal_every` rows (never for `None`), one episode, drawn from `seed`.
pub fn random_transitions(rows: usize, state_dim: usize, action_dim: usize, terminal_every: Option<usize>, seed: u64) -> Transitions {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut values = |n: usize| (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<_>>();
    let columns = TransitionColumns {
        observations: values(rows * state_dim),
        actions: values(rows * action_dim),
        next_observations: values(rows * state_dim),
        rewards: values(rows),
        terminals: (0..rows).map(|i| terminal_every.is_some_and(|every| i % every == 0)).collect(),
        timeouts: vec![false; rows],
        episode_ids: vec![0; rows],
    };
    let meta = TransitionsMeta { environment: "test".into(), source: "random".into(), seed, observation_dim: state_dim, action_dim };
    Transitions::new(meta, columns, "random").unwrap()
}
