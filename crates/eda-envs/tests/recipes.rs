//! The dataset recipes on the snapshots of a tiny SAC run: deterministic regeneration (same
//! bytes for the same seed), the medium-snapshot rule, how each recipe composes its data, and
//! a published series (only the files the recipes read) giving the same bytes.
#![cfg(feature = "mujoco")]

use burn::tensor::Device;
use eda_envs::{generate, medium_snapshot, publish_snapshots, train_sac, LocomotionTask, Recipe, SacConfig};

/// Whether the two sets' Parquet files (written into `dir` under `name`) have the same bytes.
fn same_bytes(dir: &std::path::Path, name: &str, a: &eda_data::Transitions, b: &eda_data::Transitions) -> bool {
    let (path_a, path_b) = (dir.join(format!("{name}-a.parquet")), dir.join(format!("{name}-b.parquet")));
    a.write_parquet(&path_a).unwrap();
    b.write_parquet(&path_b).unwrap();
    std::fs::read(&path_a).unwrap() == std::fs::read(&path_b).unwrap()
}

#[test]
fn recipes_regenerate_identically_and_compose_as_specified() {
    let task = LocomotionTask::Hopper;
    let run = std::env::temp_dir().join(format!("eda-recipes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&run);
    let config = SacConfig { hidden: vec![32, 32], batch_size: 64, warmup_steps: 300, total_steps: 3000, eval_every: 1000, eval_episodes: 2, checkpoint_every: 1000, ..SacConfig::default() };
    let snapshots = train_sac(task, &config, 3, &run, &Device::flex().autodiff(), |_, _| {}, |_| {}).unwrap();
    let medium = medium_snapshot(&snapshots).unwrap();
    let expert = snapshots.last().unwrap();
    assert!(medium.return_mean >= expert.return_mean / 3.0);
    assert!(snapshots.iter().take_while(|s| s.step < medium.step).all(|s| s.return_mean < expert.return_mean / 3.0), "medium is the first to reach a third");

    let device = Device::flex();
    let size = 2000;
    let dir = run.join("data");
    std::fs::create_dir_all(&dir).unwrap();
    for recipe in Recipe::ALL {
        let (set, card) = generate(task, recipe, &run, size, 11, &device).unwrap();
        let (again, _) = generate(task, recipe, &run, size, 11, &device).unwrap();
        assert!(same_bytes(&dir, &format!("{recipe}-again"), &set, &again), "{recipe}: regeneration changed the bytes");
        let (other, _) = generate(task, recipe, &run, size, 12, &device).unwrap();
        assert_ne!(other.actions(), set.actions(), "{recipe}: another seed should give other data");
        eprintln!("{}: {} transitions, {} episodes, return {:.1} +- {:.1} [{:.1}, {:.1}], score {:.1}, snapshots {:?}", card.name, card.size, card.episodes, card.return_mean, card.return_std, card.return_min, card.return_max, card.score, card.snapshots);
        assert_eq!(card.return_histogram.iter().sum::<usize>(), card.episodes, "{recipe}: every episode in one bin");
        // Episodes end in a terminal or a timeout, and nowhere else.
        let ends: Vec<usize> = (0..set.len()).filter(|&i| i + 1 == set.len() || set.episode_ids()[i + 1] != set.episode_ids()[i]).collect();
        assert!(ends.iter().all(|&i| set.terminals()[i] || set.timeouts()[i]), "{recipe}: an episode ends without a flag");
        match recipe {
            Recipe::Random => assert!(card.snapshots.is_empty() && set.len() == size),
            Recipe::Medium => assert_eq!((card.snapshots.clone(), set.len()), (vec![medium.step], size)),
            Recipe::Expert => assert_eq!((card.snapshots.clone(), set.len()), (vec![expert.step], size)),
            Recipe::MediumExpert => assert_eq!((card.snapshots.clone(), set.len()), (vec![medium.step, expert.step], size)),
            Recipe::MediumReplay => {
                let upto: Vec<usize> = snapshots.iter().filter(|s| s.step <= medium.step).map(|s| s.step).collect();
                assert_eq!(card.snapshots, upto);
                assert_eq!(set.len(), medium.step, "as many transitions as the agent saw up to the medium snapshot");
            }
        }
    }

    // A published series holds only what the recipes read, and gives the same bytes.
    let published = run.join("published");
    let copied = publish_snapshots(&run, &published).unwrap();
    let expected: Vec<usize> = snapshots.iter().filter(|s| s.step <= medium.step || s.step == expert.step).map(|s| s.step).collect();
    assert_eq!(copied.iter().map(|s| s.step).collect::<Vec<_>>(), expected);
    assert_eq!(std::fs::read_dir(published.join("snapshots")).unwrap().count(), expected.len() + 1, "the files and the manifest");
    for recipe in Recipe::ALL {
        let (from_run, _) = generate(task, recipe, &run, size, 11, &device).unwrap();
        let (from_published, _) = generate(task, recipe, &published, size, 11, &device).unwrap();
        assert!(same_bytes(&dir, &format!("{recipe}-published"), &from_run, &from_published), "{recipe}: the published series gives other bytes");
    }

    let e = generate(task, Recipe::Medium, &run.join("nothing"), size, 0, &device).unwrap_err().to_string();
    assert!(e.contains("no policy snapshots") && e.contains("eda sac"), "{e}");
}
