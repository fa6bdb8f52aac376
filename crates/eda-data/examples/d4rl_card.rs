//! Imports a D4RL-layout HDF5 file and prints its dataset card: size, episodes, returns, the
//! locomotion reward scale. Without an argument it first writes a small file in that layout
//! (two 200-step episodes, one terminal and one timed out) to the temporary folder.

use std::path::PathBuf;

use eda_data::{episode_returns, import_d4rl, locomotion_reward_scale};

fn write_example(path: &PathBuf) -> hdf5::Result<()> {
    let file = hdf5::File::create(path)?;
    let n = 400;
    let observations: Vec<f32> = (0..n).flat_map(|i| [(i as f32 * 0.1).sin(), (i as f32 * 0.1).cos()]).collect();
    let actions: Vec<f32> = (0..n).map(|i| (i as f32 * 0.05).tanh()).collect();
    let rewards: Vec<f32> = (0..n).map(|i| if i < 200 { 1.0 } else { 2.0 }).collect();
    let terminals: Vec<bool> = (0..n).map(|i| i == 199).collect();
    let timeouts: Vec<bool> = (0..n).map(|i| i == n - 1).collect();
    file.new_dataset::<f32>().shape([n, 2]).create("observations")?.write_raw(&observations)?;
    file.new_dataset::<f32>().shape([n, 1]).create("actions")?.write_raw(&actions)?;
    file.new_dataset::<f32>().shape([n]).create("rewards")?.write_raw(&rewards)?;
    file.new_dataset::<bool>().shape([n]).create("terminals")?.write_raw(&terminals)?;
    file.new_dataset::<bool>().shape([n]).create("timeouts")?.write_raw(&timeouts)?;
    Ok(())
}

fn main() {
    let path = match std::env::args().nth(1) {
        Some(path) => PathBuf::from(path),
        None => {
            let path = std::env::temp_dir().join("eda-d4rl-example.hdf5");
            write_example(&path).expect("writing the example file");
            println!("wrote an example D4RL-layout file: {}", path.display());
            path
        }
    };
    let set = match import_d4rl(&path, "example", &format!("d4rl:{}", path.display())) {
        Ok(set) => set,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let returns = episode_returns(&set);
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    let (min, max) = returns.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| (a.min(r), b.max(r)));
    println!("{}: {} transitions, |S| = {}, |A| = {}", path.display(), set.len(), set.meta().observation_dim, set.meta().action_dim);
    println!("episodes {}, return mean {mean:.2}, min {min:.2}, max {max:.2}", returns.len());
    println!("terminals {}, timeouts {}", set.terminals().iter().filter(|&&t| t).count(), set.timeouts().iter().filter(|&&t| t).count());
    match locomotion_reward_scale(&set) {
        Ok(scale) => println!("locomotion reward scale 1000 / (max - min return) = {scale:.4}"),
        Err(e) => println!("no reward scale: {e}"),
    }
}
