//! `cargo bench -p eda-models`: the model crate's speed table at the reference sizes.

fn main() {
    let device = burn::tensor::Device::flex();
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("eda-models benchmark, Flex backend, {threads} hardware threads\n");
    print!("{}", eda_models::benchmark::markdown(&eda_models::benchmark::reference_table(&device)));
}
