//! Checkpoints round-trip bit for bit, and every kind of bad file is an error naming it.

use burn::tensor::{Device, Tensor};
use eda_models::checkpoint::{load, save};
use eda_models::{Bdm, BdmConfig, EpsNet, EpsNetConfig, Gmm, GmmConfig, ModelError, NetConfig};

fn small() -> NetConfig {
    NetConfig { action_width: 32, hidden: 64, blocks: 1, ..NetConfig::toy() }
}

fn outputs(model: &Bdm, device: &Device) -> Vec<f32> {
    let a = Tensor::<2>::from_floats([[0.1, -0.3], [1.2, 0.7], [-2.0, 0.5]], device);
    let t = Tensor::<2>::from_floats([[0.01], [0.5], [0.9]], device);
    let (f, g) = model.energy_and_gradient(a, None, t, &[]);
    [f.into_data().try_to_vec::<f32>().unwrap(), g.into_data().try_to_vec::<f32>().unwrap()].concat()
}

fn error_text(result: Result<Bdm, ModelError>) -> String {
    match result {
        Ok(_) => panic!("a bad checkpoint loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn round_trip_is_bit_identical() {
    let device = Device::flex();
    let dir = tempdir();
    let model = Bdm::new(BdmConfig { net: small(), ..Default::default() }, 5, &device).unwrap();
    let path = dir.join("bdm.ckpt");
    save(&model, &path).unwrap();
    let back: Bdm = load(&path, &device).unwrap();
    let (a, b) = (outputs(&model, &device), outputs(&back, &device));
    assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    assert_eq!(back.config(), model.config());
    // A second model type in the same format.
    let gmm = Gmm::new(GmmConfig { state_dim: 3, action_dim: 2, components: 4, hidden: vec![16] }, 1, &device).unwrap();
    save(&gmm, &dir.join("gmm.ckpt")).unwrap();
    let back: Gmm = load(&dir.join("gmm.ckpt"), &device).unwrap();
    assert_eq!(back.config(), gmm.config());
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp-")).collect();
    assert!(leftovers.is_empty());
}

#[test]
fn bad_files_are_errors_that_name_the_file() {
    let device = Device::flex();
    let dir = tempdir();
    let path = dir.join("bdm.ckpt");
    save(&Bdm::new(BdmConfig { net: small(), ..Default::default() }, 5, &device).unwrap(), &path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let mut cases: Vec<(&str, std::path::PathBuf, &str)> = Vec::new();
    cases.push(("truncated", write("truncated.ckpt", &good[..good.len() - 100]), "truncated"));
    let mut flipped = good.clone();
    let last = flipped.len() - 10;
    flipped[last] ^= 0x40;
    cases.push(("corrupted", write("flipped.ckpt", &flipped), "checksum"));
    let mut version = good.clone();
    version[8] = 9;
    cases.push(("future version", write("version.ckpt", &version), "format version 9"));
    cases.push(("not a checkpoint", write("text.ckpt", b"hello, world, this is not a model"), "bad magic"));
    cases.push(("empty", write("empty.ckpt", b""), "bad magic"));
    cases.push(("missing", dir.join("nope.ckpt"), "nope.ckpt"));
    let eps = dir.join("eps.ckpt");
    save(&EpsNet::new(EpsNetConfig { net: small(), ..Default::default() }, 0, &device).unwrap(), &eps).unwrap();
    cases.push(("another model", eps, "expected a `bdm`"));
    // Same parameters, header claiming another width: the shapes do not fit.
    let header_len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let header = String::from_utf8(good[16..16 + header_len].to_vec()).unwrap();
    let lying = header.replace("\"action_width\":32", "\"action_width\":16").replace("\"hidden\":64", "\"hidden\":48");
    assert_ne!(lying, header);
    let mut mismatched = good[..12].to_vec();
    mismatched.extend_from_slice(&(lying.len() as u32).to_le_bytes());
    mismatched.extend_from_slice(lying.as_bytes());
    mismatched.extend_from_slice(&good[16 + header_len..]);
    cases.push(("wrong shapes", write("shapes.ckpt", &mismatched), "do not fit"));
    for (what, file, needle) in &cases {
        let message = error_text(load::<Bdm>(file, &device));
        println!("{what}: {message}");
        assert!(message.contains(needle), "{what}: `{message}` lacks `{needle}`");
        assert!(message.contains(file.file_name().unwrap().to_str().unwrap()), "{what}: message must name the file");
    }
    println!("{} bad checkpoints rejected", cases.len());
}

fn tempdir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("eda-ckpt-test-{}-{}", std::process::id(), N.fetch_add(1, Ordering::SeqCst)));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The agreement check `eda bench --device` prints: on Flex itself the two runs must agree
/// exactly (the model is a pure function of its seed, inputs are fixed).
#[test]
fn the_device_agreement_check_is_exact_on_the_same_backend() {
    let net = eda_models::NetConfig { action_width: 32, state_width: 16, hidden: 80, blocks: 1, expansion: 2, ..eda_models::NetConfig::default() };
    assert_eq!(eda_models::benchmark::agreement_with_flex(&net, 64, &burn::tensor::Device::flex()), (0.0, 0.0));
}
