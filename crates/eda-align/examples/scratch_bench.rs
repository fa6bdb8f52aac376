use burn::tensor::Device;
fn main() {
    let device = Device::flex().autodiff();
    let behavior: eda_models::Bdm = eda_models::checkpoint::load(std::path::Path::new("/tmp/loco/trial-out/cache/behavior-db7d3cbdf8fbf18a.ckpt"), &device).unwrap();
    let set = eda_align::AlignmentSet::read_parquet(std::path::Path::new("/tmp/loco/trial-out/cache/alignment_set-76cc948b433606f7.parquet")).unwrap();
    let config = eda_align::AlignConfig { alpha: 3.0, beta: 0.2, learning_rate: 1e-3, batch_states: 64, steps: 300, ..Default::default() };
    let mut last = std::time::Instant::now();
    eda_align::align(behavior, &set, &config, 1, &device, None, |step, loss| {
        if step % 50 == 0 { println!("step {step}: {:.1} ms since last print, loss {loss:.4}", last.elapsed().as_secs_f64() * 1e3); last = std::time::Instant::now(); }
    }).unwrap();
}
