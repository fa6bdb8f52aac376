//! The robust-alignment recipe's parts (docs/robust-alignment.md) on real BDMs: the anchor (R1)
//! is the distance between the two models' predictions of the clean action, zero with a zero
//! gradient where the policy still is the behavior model; the score-move diagnostic sees no
//! move there; the matched tilt's beta is alpha times the labels' within-state spread.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use eda_align::{score_anchor, score_move, AlignConfig, Aligner, AlignmentSet, CandidateBatch};
use eda_data::ToyTask;
use eda_models::{Bdm, BdmConfig, NetConfig, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn tiny_bdm(seed: u64, device: &Device) -> Bdm {
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, seed, device).unwrap()
}

fn values(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().unwrap()
}

fn batch(set: &AlignmentSet, rng: &mut ChaCha8Rng, device: &Device) -> CandidateBatch {
    let rows: Vec<usize> = (0..32).collect();
    CandidateBatch::draw(set, &rows, &VpSchedule::default(), 1.0, rng, device)
}

#[test]
fn the_anchor_is_the_squared_distance_of_the_clean_action_predictions() {
    let device = Device::flex();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let set = AlignmentSet::from_toy(ToyTask::Moons, 64, 8, &mut rng).unwrap();
    let (pi, mu) = (tiny_bdm(1, &device), tiny_bdm(2, &device));
    let n = batch(&set, &mut rng, &device).noised;
    let grad = |m: &Bdm| m.energy_and_gradient(n.noised.clone(), n.states.clone(), n.t.clone(), &[]).1;
    let anchor = values(score_anchor(grad(&pi), grad(&mu), n.sigma.clone()).reshape([1, 1]))[0] as f64;
    // x0 = (a_t - sigma eps) / alpha from each model's own noise prediction (M3), alpha from t.
    let (a_t, t, sigma) = (values(n.noised.clone()), values(n.t.clone()), values(n.sigma.clone()));
    let eps = |m: &Bdm| values(m.noise(n.noised.clone(), n.states.clone(), n.t.clone(), n.sigma.clone(), &[]));
    let (eps_pi, eps_mu) = (eps(&pi), eps(&mu));
    let schedule = VpSchedule::default();
    let rows = t.len();
    let mut total = 0.0;
    for r in 0..rows {
        let alpha = schedule.alpha(t[r] as f64);
        for d in 0..2 {
            let x0 = |e: &[f32]| (a_t[r * 2 + d] as f64 - sigma[r] as f64 * e[r * 2 + d] as f64) / alpha;
            total += (x0(&eps_pi) - x0(&eps_mu)).powi(2);
        }
    }
    let direct = total / rows as f64;
    assert!(direct > 1e-3, "two different models must predict differently ({direct})");
    assert!((anchor - direct).abs() < 1e-3 * direct, "anchor {anchor} against the predictions' distance {direct}");
}

#[test]
fn at_the_start_the_anchor_changes_neither_the_loss_nor_the_first_step() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let set = AlignmentSet::from_toy(ToyTask::EightGaussians, 64, 8, &mut rng).unwrap();
    let config = AlignConfig { alpha: 1.0, beta: 0.3, learning_rate: 1e-3, batch_states: 32, ..AlignConfig::default() };
    let mut plain = Aligner::new(tiny_bdm(3, &device), config.clone()).unwrap();
    let mut anchored = Aligner::new(tiny_bdm(3, &device), AlignConfig { anchor: 10.0, ..config }).unwrap();
    let b = batch(&set, &mut rng, &device);
    let (l_plain, l_anchored) = (plain.step(&b, 0).unwrap(), anchored.step(&b, 0).unwrap());
    assert!((l_plain - (8f64).ln()).abs() < 1e-6 && (l_anchored - l_plain).abs() < 1e-6, "{l_plain} {l_anchored}");
    let bytes = |a: &Aligner| a.policy().clone().into_record().into_bytes().unwrap().to_vec();
    let (p, q) = (bytes(&plain), bytes(&anchored));
    let differing = p.iter().zip(&q).filter(|(x, y)| x != y).count();
    // The anchor's gradient is zero where pi = mu; only float rounding may differ.
    assert!(differing * 100 < p.len(), "{differing} of {} bytes differ after one step", p.len());
    // A second step sees pi != mu: now the anchor pulls.
    let b = batch(&set, &mut rng, &device);
    let (_, second) = (plain.step(&b, 1).unwrap(), anchored.step(&b, 1).unwrap());
    assert!(second > l_plain - 1.0, "{second}");
    assert_ne!(bytes(&plain), bytes(&anchored), "the anchor never acted");
}

#[test]
fn an_unmoved_policy_shows_no_score_move_and_leaves_the_whole_tilt_to_do() {
    let device = Device::flex();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let set = AlignmentSet::from_toy(ToyTask::Moons, 32, 8, &mut rng).unwrap();
    let mu = tiny_bdm(5, &device);
    let bins = score_move(&mu, &mu, &set, 1.0, 0.3, 4, 16, 0, &device).unwrap();
    assert_eq!(bins.len(), 4);
    for b in &bins {
        assert_eq!(b.moved, 0.0);
        assert!(b.cosine.is_nan(), "{b:?}");
        assert!(b.target > 0.0 && (b.error - b.target).abs() < 1e-9 * b.target, "{b:?}");
    }
    // A different model moved: its move is measured, and the move plus what is left covers the tilt.
    let other = tiny_bdm(6, &device);
    for b in score_move(&other, &mu, &set, 1.0, 0.3, 4, 16, 0, &device).unwrap() {
        assert!(b.moved > 0.0 && b.cosine.abs() <= 1.0 + 1e-9 && b.error <= b.moved + b.target + 1e-9 && b.error >= (b.moved - b.target).abs() - 1e-9, "{b:?}");
    }
}

#[test]
fn the_matched_tilt_sets_beta_from_the_labels_spread() {
    // Two states whose labels have standard deviations 0.5 and 1.5: the mean spread is 1.
    let set = AlignmentSet { k: 2, action_dim: 1, state_dim: 1, states: vec![0.0, 1.0], actions: vec![0.0; 4], values: vec![1.0, 2.0, -1.5, 1.5] };
    let config = AlignConfig { alpha: 3.0, beta: 0.2, matched_tilt: 1.0, ..AlignConfig::default() };
    let matched = config.matched_to(&set).unwrap();
    assert!((matched.beta - 3.0).abs() < 1e-12 && matched.matched_tilt == 0.0, "{matched:?}");
    // Half the tilt per standard deviation is twice the beta.
    let half = AlignConfig { matched_tilt: 0.5, ..config.clone() }.matched_to(&set).unwrap();
    assert!((half.beta - 6.0).abs() < 1e-12, "{half:?}");
    // Off, the config is unchanged; equal labels leave no spread to match and are refused.
    assert_eq!(AlignConfig { matched_tilt: 0.0, ..config.clone() }.matched_to(&set).unwrap().beta, 0.2);
    let flat = AlignmentSet { values: vec![1.0; 4], ..set };
    assert!(config.matched_to(&flat).unwrap_err().to_string().contains("matched_tilt"));
}

#[test]
fn the_state_tilt_cap_shrinks_only_the_wide_states_to_the_mean_spread() {
    // Three states of K = 4 with standard deviations 0.5, 1 and 3: the mean spread is 1.5.
    let spread = |v: &[f32]| {
        let m = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
        (m, (v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
    };
    let values = vec![0.5, -0.5, 0.5, -0.5, 2.0, 0.0, 2.0, 0.0, 8.0, 6.0, 7.0 + 17f32.sqrt(), 7.0 - 17f32.sqrt()];
    let set = AlignmentSet { k: 4, action_dim: 1, state_dim: 1, states: vec![0.0, 1.0, 2.0], actions: vec![0.0; 12], values };
    let before: Vec<(f64, f64)> = set.values.chunks(4).map(spread).collect();
    assert!((before[2].1 - 3.0).abs() < 1e-5 && (set.label_statistics(1.0).within_state_std - 1.5).abs() < 1e-5, "{before:?}");

    let config = AlignConfig { cap_state_tilt: true, matched_tilt: 0.5, ..AlignConfig::default() };
    let capped = config.labelled(&set);
    let after: Vec<(f64, f64)> = capped.values.chunks(4).map(spread).collect();
    // The two narrow states are untouched; the wide one keeps its mean and its order and has
    // exactly the mean spread, so its labels tilt by matched_tilt nats per its own std.
    assert_eq!(capped.values[..8], set.values[..8]);
    assert!((after[2].0 - before[2].0).abs() < 1e-5 && (after[2].1 - 1.5).abs() < 1e-5, "{after:?}");
    let order = |v: &[f32]| { let mut i: Vec<usize> = (0..v.len()).collect(); i.sort_by(|&a, &b| v[a].total_cmp(&v[b])); i };
    assert_eq!(order(&capped.values[8..]), order(&set.values[8..]));
    // The matched beta is taken before the cap, from the set's own mean spread.
    assert!((config.matched_to(&set).unwrap().beta - 3.0 * 1.5 / 0.5).abs() < 1e-5);
    // Off, the set is the one given.
    assert!(matches!(AlignConfig::default().labelled(&set), std::borrow::Cow::Borrowed(_)));
}

/// A module's float parameters in traversal order.
fn weights(model: &Bdm) -> Vec<f64> {
    struct Collect(Vec<f64>);
    impl burn::module::ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            self.0.extend(param.val().into_data().iter::<f32>().map(f64::from));
        }
    }
    let mut collect = Collect(Vec::new());
    model.visit(&mut collect);
    collect.0
}

#[test]
fn the_moving_average_is_the_geometric_average_of_the_iterates() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let set = AlignmentSet::from_toy(ToyTask::Moons, 64, 8, &mut rng).unwrap();
    let decay = 0.8;
    let config = AlignConfig { alpha: 1.0, beta: 0.3, learning_rate: 1e-2, batch_states: 32, ema: decay, ..AlignConfig::default() };
    let mut aligner = Aligner::new(tiny_bdm(8, &device), config).unwrap();
    // w_avg(n) = d^n w_0 + (1 - d) sum_k d^(n - k) w_k, from the behavior weights w_0.
    let mut expected = weights(aligner.policy());
    for step in 0..4 {
        aligner.step(&batch(&set, &mut rng, &device), step).unwrap();
        let iterate = weights(aligner.policy());
        expected.iter_mut().zip(&iterate).for_each(|(e, w)| *e = decay * *e + (1.0 - decay) * w);
    }
    let (average, last) = (weights(aligner.average().unwrap()), weights(aligner.policy()));
    let gap = average.iter().zip(&expected).map(|(a, e)| (a - e).abs()).fold(0.0, f64::max);
    let moved = average.iter().zip(&last).map(|(a, w)| (a - w).abs()).fold(0.0, f64::max);
    // f32 weights: the two sums round differently in the last bits.
    assert!(gap < 1e-5 && moved > 1e-3, "largest error {gap}, largest distance to the last iterate {moved}");
    // The average, not the last iterate, is what alignment gives back.
    assert_eq!(weights(&aligner.into_policy()), average);
}

#[test]
fn a_killed_averaged_alignment_resumes_to_the_uninterrupted_weights() {
    let device = Device::flex().autodiff();
    let set = AlignmentSet::from_toy(ToyTask::EightGaussians, 64, 8, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let config = AlignConfig { alpha: 1.0, beta: 0.3, learning_rate: 1e-2, batch_states: 16, steps: 12, ema: 0.9, ..AlignConfig::default() };
    let dir = std::env::temp_dir().join(format!("eda-align-ema-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let checkpoint = eda_models::TrainingCheckpoint { path: dir.join("align.partial"), every: 5, stop: None };
    let run = |checkpoint: Option<&eda_models::TrainingCheckpoint>, kill_at: usize| {
        eda_align::align(tiny_bdm(10, &device), &set, &config, 3, &device, checkpoint, |step, _| assert!(step < kill_at, "killed"))
    };
    let whole = run(None, usize::MAX).unwrap();
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(Some(&checkpoint), 7)));
    assert!(killed.is_err() && checkpoint.path.exists());
    let resumed = run(Some(&checkpoint), usize::MAX).unwrap();
    assert!(!checkpoint.path.exists(), "the state file is removed at the end");
    assert_eq!(weights(&resumed), weights(&whole), "a resumed run must carry the average too");
    assert_ne!(weights(&whole), weights(&tiny_bdm(10, &device)));
}
