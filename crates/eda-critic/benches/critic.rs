//! `cargo bench -p eda-critic`: the critic crate's speed table at the reference sizes.

fn main() {
    let device = burn::tensor::Device::flex();
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("eda-critic benchmark, Flex backend, {threads} hardware threads\n");
    print!("{}", eda_models::benchmark::markdown(&eda_critic::benchmark::reference_table(&device)));
}
