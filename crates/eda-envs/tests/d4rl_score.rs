//! D4RL normalised scores: 0 at the random reference return, 100 at the expert one.

use eda_envs::{normalized_score, LocomotionTask};

#[test]
fn reference_returns_map_to_0_and_100() {
    for task in LocomotionTask::ALL {
        let r = task.reference_returns();
        assert!(normalized_score(r.random, r).abs() < 1e-12, "{task}");
        assert!((normalized_score(r.expert, r) - 100.0).abs() < 1e-12, "{task}");
        assert!((normalized_score(0.5 * (r.random + r.expert), r) - 50.0).abs() < 1e-9, "{task}");
        assert_eq!(task.name().parse::<LocomotionTask>().unwrap(), task);
        assert_eq!(task.gymnasium_id().parse::<LocomotionTask>().unwrap(), task);
    }
    // D4RL's hopper: random -20.272305, expert 3234.3; a return of 1000 scores 31.35.
    let hopper = LocomotionTask::Hopper.reference_returns();
    assert!((normalized_score(1000.0, hopper) - 100.0 * 1020.272305 / 3254.572305).abs() < 1e-12);
    assert!("ant".parse::<LocomotionTask>().unwrap_err().to_string().contains("hopper"));
}
