//! D4RL's normalised score: `100 (return - random) / (expert - random)` with D4RL's reference
//! returns (LOCOMOTION.md).

/// The random-policy and expert returns an environment's scores are normalised by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceReturns {
    /// Mean return of a uniform-random policy.
    pub random: f64,
    /// Mean return of D4RL's expert policy.
    pub expert: f64,
}

/// `100 (episode_return - random) / (expert - random)`: 0 for random, 100 for expert.
pub fn normalized_score(episode_return: f64, reference: ReferenceReturns) -> f64 {
    100.0 * (episode_return - reference.random) / (reference.expert - reference.random)
}
