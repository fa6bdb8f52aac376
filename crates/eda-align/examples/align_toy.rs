//! Pretrains a toy BDM, aligns it with the EDA value loss (M7) and prints TOY.md's metrics:
//! `align_toy [task] [beta]` (default 8gaussians, 0.3), at the quickstart budget.

use burn::tensor::Device;
use eda_align::toy_pipeline::{run_toy, ToyConfig};
use eda_align::AlignConfig;
use eda_data::ToyTask;

fn main() {
    let mut args = std::env::args().skip(1);
    let task: ToyTask = args.next().unwrap_or_else(|| "8gaussians".into()).parse().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let beta: f64 = args.next().map(|b| b.parse().expect("beta is a number")).unwrap_or(0.3);
    let defaults = ToyConfig::default();
    let config = ToyConfig { task, align: AlignConfig { beta, ..defaults.align.clone() }, ..defaults };
    let started = std::time::Instant::now();
    let r = run_toy(&config, &Device::flex()).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    }).result;
    println!("{task}, alpha {} beta {beta} ({:.0?}):", config.align.alpha, started.elapsed());
    println!("  behavior TV to data {:.3} (noise floor {:.3})", r.behavior_vs_data.tv, r.behavior_vs_data.noise_floor);
    println!("  TV to the target: behavior {:.3}, aligned {:.3} (floor {:.3})", r.behavior_vs_target.tv, r.aligned_vs_target.tv, r.aligned_vs_target.noise_floor);
    let (b, a, t) = (r.behavior_vs_target.mean_energy, r.aligned_vs_target.mean_energy, r.aligned_vs_target.target_mean_energy);
    println!("  mean energy: behavior {b:.3}, aligned {a:.3}, target {t:.3} (gap closed {:.2})", (a - b) / (t - b));
}
