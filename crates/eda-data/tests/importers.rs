//! The D4RL and Minari importers on small files written in exactly those layouts: every field
//! after import, and the errors for missing keys, wrong dtypes and ragged lengths.
#![cfg(feature = "hdf5")]

use std::path::PathBuf;

use eda_data::{import_d4rl, import_minari};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eda-h5-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn write_f32(group: &hdf5::Group, key: &str, values: &[f32], shape: &[usize]) {
    group.new_dataset::<f32>().shape(shape.to_vec()).create(key).unwrap().write_raw(values).unwrap();
}

fn write_bool(group: &hdf5::Group, key: &str, values: &[bool]) {
    group.new_dataset::<bool>().shape([values.len()]).create(key).unwrap().write_raw(values).unwrap();
}

/// Ten steps, |S| = 2, |A| = 1: episode A = steps 0-3 ending in a terminal at 3; episode B =
/// steps 4-8 timed out at 8; episode C = the one-step episode 9 (terminal; the file's last step).
/// Observation i is (i, -i), action i is 10 i, reward i is i / 10.
fn d4rl_file(name: &str, with_next: bool, skip: Option<&str>) -> PathBuf {
    let path = scratch(name);
    let file = hdf5::File::create(&path).unwrap();
    let n = 10;
    let obs: Vec<f32> = (0..n).flat_map(|i| [i as f32, -(i as f32)]).collect();
    let next: Vec<f32> = (0..n).flat_map(|i| [i as f32 + 0.5, -(i as f32) - 0.5]).collect();
    let actions: Vec<f32> = (0..n).map(|i| 10.0 * i as f32).collect();
    let rewards: Vec<f32> = (0..n).map(|i| i as f32 / 10.0).collect();
    let terminals: Vec<bool> = (0..n).map(|i| i == 3 || i == 9).collect();
    let timeouts: Vec<bool> = (0..n).map(|i| i == 8).collect();
    let keep = |k: &str| skip != Some(k);
    if keep("observations") { write_f32(&file, "observations", &obs, &[n, 2]); }
    if keep("actions") { write_f32(&file, "actions", &actions, &[n, 1]); }
    if keep("rewards") { write_f32(&file, "rewards", &rewards, &[n]); }
    if keep("terminals") { write_bool(&file, "terminals", &terminals); }
    if keep("timeouts") { write_bool(&file, "timeouts", &timeouts); }
    if with_next { write_f32(&file, "next_observations", &next, &[n, 2]); }
    path
}

#[test]
fn d4rl_pairs_follow_qlearning_dataset_rules() {
    let set = import_d4rl(&d4rl_file("d4rl.hdf5", false, None), "hopper", "d4rl:test").unwrap();
    // Kept: 0-3 (terminal at 3 kept), 4-7 (step 8 timed out: dropped), 9 is the last step: dropped.
    let kept: Vec<usize> = vec![0, 1, 2, 3, 4, 5, 6, 7];
    assert_eq!(set.len(), kept.len());
    assert_eq!(set.meta().observation_dim, 2);
    assert_eq!(set.meta().action_dim, 1);
    for (row, &i) in kept.iter().enumerate() {
        assert_eq!(&set.observations()[2 * row..2 * row + 2], &[i as f32, -(i as f32)]);
        assert_eq!(&set.next_observations()[2 * row..2 * row + 2], &[i as f32 + 1.0, -(i as f32) - 1.0]);
        assert_eq!(set.actions()[row], 10.0 * i as f32);
        assert_eq!(set.rewards()[row], i as f32 / 10.0);
    }
    assert_eq!(set.terminals(), vec![false, false, false, true, false, false, false, false]);
    assert_eq!(set.timeouts(), vec![false, false, false, false, false, false, false, true]);
    assert_eq!(set.episode_ids(), &[0, 0, 0, 0, 1, 1, 1, 1]);
}

#[test]
fn d4rl_with_next_observations_keeps_every_row() {
    let set = import_d4rl(&d4rl_file("d4rl_next.hdf5", true, None), "hopper", "d4rl:test").unwrap();
    assert_eq!(set.len(), 10);
    assert_eq!(&set.next_observations()[18..20], &[9.5, -9.5]);
    assert_eq!(set.terminals().iter().filter(|&&t| t).count(), 2);
    assert_eq!(set.timeouts()[8], true);
    assert_eq!(set.episode_ids(), &[0, 0, 0, 0, 1, 1, 1, 1, 1, 2]);
}

#[test]
fn d4rl_errors_name_the_file_and_key() {
    let path = d4rl_file("no_timeouts.hdf5", false, Some("timeouts"));
    assert_eq!(import_d4rl(&path, "hopper", "t").unwrap_err().to_string(), format!("{}: timeouts: missing", path.display()));

    let path = scratch("int_actions.hdf5");
    {
        let file = hdf5::File::create(&path).unwrap();
        write_f32(&file, "observations", &[0.0; 8], &[4, 2]);
        file.new_dataset::<i32>().shape([4, 1]).create("actions").unwrap().write_raw(&[1, 2, 3, 4]).unwrap();
        write_f32(&file, "rewards", &[0.0; 4], &[4]);
        write_bool(&file, "terminals", &[false; 4]);
        write_bool(&file, "timeouts", &[false; 4]);
    }
    let error = import_d4rl(&path, "hopper", "t").unwrap_err().to_string();
    assert!(error.starts_with(&format!("{}: actions: dtype", path.display())) && error.ends_with("expected floating point"), "{error}");

    let path = scratch("ragged.hdf5");
    {
        let file = hdf5::File::create(&path).unwrap();
        write_f32(&file, "observations", &[0.0; 8], &[4, 2]);
        write_f32(&file, "actions", &[0.0; 3], &[3, 1]);
        write_f32(&file, "rewards", &[0.0; 4], &[4]);
        write_bool(&file, "terminals", &[false; 4]);
        write_bool(&file, "timeouts", &[false; 4]);
    }
    assert_eq!(import_d4rl(&path, "hopper", "t").unwrap_err().to_string(), format!("{}: actions: 3 rows, expected 4 (ragged lengths)", path.display()));
}

/// Two episodes: T = 3 ending in a termination, and the one-step episode T = 1, truncated.
fn minari_file(name: &str, ragged: bool) -> PathBuf {
    let path = scratch(name);
    let file = hdf5::File::create(&path).unwrap();
    for (e, t, terminated) in [(0usize, 3usize, true), (1, 1, false)] {
        let g = file.create_group(&format!("episode_{e}")).unwrap();
        let obs: Vec<f32> = (0..=t).flat_map(|i| [(100 * e + i) as f32, 1.0]).collect();
        write_f32(&g, "observations", &obs, &[t + 1, 2]);
        let actions: Vec<f32> = (0..t).flat_map(|i| [i as f32, e as f32, 0.5]).collect();
        let rows = if ragged && e == 1 { t + 1 } else { t };
        let actions = if rows > t { [actions.clone(), vec![0.0; 3]].concat() } else { actions };
        write_f32(&g, "actions", &actions, &[rows, 3]);
        write_f32(&g, "rewards", &(0..t).map(|i| i as f32).collect::<Vec<_>>(), &[t]);
        write_bool(&g, "terminations", &(0..t).map(|i| terminated && i == t - 1).collect::<Vec<_>>());
        write_bool(&g, "truncations", &(0..t).map(|i| !terminated && i == t - 1).collect::<Vec<_>>());
    }
    path
}

#[test]
fn minari_episodes_become_transitions_with_next_observations() {
    let set = import_minari(&minari_file("minari.hdf5", false), "hopper", "minari:test").unwrap();
    assert_eq!(set.len(), 4);
    assert_eq!((set.meta().observation_dim, set.meta().action_dim), (2, 3));
    assert_eq!(set.observations(), &[0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 100.0, 1.0]);
    assert_eq!(set.next_observations(), &[1.0, 1.0, 2.0, 1.0, 3.0, 1.0, 101.0, 1.0]);
    assert_eq!(&set.actions()[9..12], &[0.0, 1.0, 0.5]);
    assert_eq!(set.rewards(), &[0.0, 1.0, 2.0, 0.0]);
    assert_eq!(set.terminals(), vec![false, false, true, false]);
    assert_eq!(set.timeouts(), vec![false, false, false, true]);
    assert_eq!(set.episode_ids(), &[0, 0, 0, 1]);
}

#[test]
fn minari_ragged_episodes_name_the_group_and_key() {
    let path = minari_file("minari_ragged.hdf5", true);
    assert_eq!(import_minari(&path, "hopper", "t").unwrap_err().to_string(), format!("{}: episode_1/actions: 2 rows, expected 1 (ragged lengths)", path.display()));
}
