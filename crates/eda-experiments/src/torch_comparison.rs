//! `eda bench --compare-torch`: this project's workloads beside the project's own PyTorch
//! implementation of them (`scripts/bench/torch_bench.py`), on the same CPU in one run, at 1 and
//! at 2 threads, with the ratios.
//!
//! Each thread count runs the eda rows inside a rayon pool of that many threads (burn-flex
//! splits its GEMMs over the current pool), then the PyTorch script with
//! `torch.set_num_threads(n)`, one after the other, so the two see the same machine state as
//! far as a noisy machine allows. PyTorch lives in `.deps/torch` (a virtual environment made on
//! first use by `scripts/bench/setup-torch.sh`, a few GB: PyPI's Linux wheel brings CUDA's
//! libraries, which it loads even on the CPU).

use std::path::{Path, PathBuf};
use std::process::Command;

use burn::tensor::Device;
use eda_models::benchmark::{self, BenchRow};
use eda_models::{DpmSolverConfig, NetConfig};
use serde::Deserialize;

use crate::ExperimentError;

/// The PyTorch script, relative to the repository root.
pub const TORCH_SCRIPT: &str = "scripts/bench/torch_bench.py";
/// The script that makes `.deps/torch`.
pub const TORCH_SETUP: &str = "scripts/bench/setup-torch.sh";

/// The eda side: the rows `torch_bench.py` has, under the same names, at the reference sizes,
/// and A/B rows without PyTorch's counterpart (burn's unfused Adam, the BDM, alignment and IQL
/// steps through burn's autodiff, the sampler in one piece and on burn's tensor ops: eda before
/// issue 26's kernels).
pub fn eda_rows(device: &Device) -> Vec<BenchRow> {
    let net = NetConfig::default();
    vec![
        benchmark::gemm_rate(2048, 256, 1024, device),
        benchmark::bdm_train_step(&net, 256, device),
        benchmark::bdm_train_step_unfused(&net, 256, device),
        benchmark::bdm_train_step_autodiff(&net, 256, device),
        benchmark::bdm_train_step(&net, 2048, device),
        benchmark::bdm_train_step_autodiff(&net, 2048, device),
        eda_align::benchmark::alignment_step(&net, 256, 16, device),
        eda_align::benchmark::alignment_step_autodiff(&net, 256, 16, device),
        eda_critic::benchmark::iql_update(&eda_critic::IqlNetConfig::default(), 256, device),
        eda_critic::benchmark::iql_update_autodiff(&eda_critic::IqlNetConfig::default(), 256, device),
        benchmark::bdm_sampling(&net, 256, 16, &DpmSolverConfig::default(), device),
        benchmark::bdm_sampling_one_piece(&net, 256, 16, &DpmSolverConfig::default(), device),
        benchmark::bdm_sampling_tensor_ops(&net, 256, 16, &DpmSolverConfig::default(), device),
    ]
}

/// One run of the PyTorch script.
#[derive(Debug, Deserialize)]
pub struct TorchRun {
    /// `torch.__version__`.
    pub torch: String,
    /// `torch.get_num_threads()` during the run.
    pub threads: usize,
    /// Median milliseconds per workload.
    pub rows: Vec<TorchRow>,
}

/// One timed workload of the PyTorch script.
#[derive(Debug, Deserialize)]
pub struct TorchRow {
    /// The workload, named as eda's row.
    pub name: String,
    /// Median wall time of one call.
    pub ms: f64,
}

/// The Python of `.deps/torch` under `root`, made with [`TORCH_SETUP`] when missing.
pub fn torch_python(root: &Path) -> Result<PathBuf, ExperimentError> {
    let python = root.join(".deps/torch/bin/python3");
    let setup = root.join(TORCH_SETUP);
    if !setup.exists() {
        return Err(ExperimentError::io(&setup, "not found; run `eda bench --compare-torch` from the repository root"));
    }
    // The setup script is idempotent and quick once done; it checks the pinned version.
    eprintln!("bench: checking PyTorch in .deps/torch ({TORCH_SETUP}; the first time downloads a few GB from PyPI)");
    let status = Command::new("bash").arg(&setup).current_dir(root).status().map_err(|e| ExperimentError::io(&setup, e))?;
    if !status.success() {
        return Err(ExperimentError::Stage { stage: "bench --compare-torch".into(), why: format!("{TORCH_SETUP} failed ({status})") });
    }
    Ok(python)
}

/// Runs the PyTorch script at `threads` intra-op threads.
pub fn torch_rows(python: &Path, root: &Path, threads: usize) -> Result<TorchRun, ExperimentError> {
    let script = root.join(TORCH_SCRIPT);
    let output = Command::new(python)
        .arg(&script)
        .args(["--device", "cpu", "--json", "--threads", &threads.to_string()])
        // OpenMP (torch's intra-op pool) sized as asked before torch starts, so the process
        // never starts more threads than the count compared.
        .env("OMP_NUM_THREADS", threads.to_string())
        .output()
        .map_err(|e| ExperimentError::io(python, e))?;
    if !output.status.success() {
        return Err(ExperimentError::Stage {
            stage: "bench --compare-torch".into(),
            why: format!("{} failed ({}): {}", script.display(), output.status, String::from_utf8_lossy(&output.stderr).trim()),
        });
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let line = text.lines().rev().find(|l| l.trim_start().starts_with('{')).unwrap_or_default();
    serde_json::from_str(line).map_err(|e| ExperimentError::Stage { stage: "bench --compare-torch".into(), why: format!("{}: unreadable output ({e}): {text}", script.display()) })
}

/// The eda rows inside a rayon pool of `threads` threads.
pub fn eda_rows_on(threads: usize, device: &Device) -> Result<Vec<BenchRow>, ExperimentError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Stage { stage: "bench --compare-torch".into(), why: format!("cannot start {threads} threads: {e}") })?;
    Ok(pool.install(|| eda_rows(device)))
}

/// One thread count's measurements: eda's rows and PyTorch's.
pub struct Measured {
    /// Threads of both.
    pub threads: usize,
    /// eda's rows.
    pub eda: Vec<BenchRow>,
    /// PyTorch's run.
    pub torch: TorchRun,
}

/// The side-by-side table: per workload and thread count, PyTorch's and eda's median ms and
/// their ratio (PyTorch's time over eda's: above 1, eda is faster). The GEMM row also gives
/// eda's GFLOP/s as a fraction of the FMA peak times the threads.
pub fn comparison_table(measured: &[Measured], fma_peak: Option<f64>) -> String {
    let mut header = String::from("| workload |");
    let mut rule = String::from("|---|");
    for m in measured {
        header += &format!(" PyTorch, {0} thr, ms | eda, {0} thr, ms | ratio |", m.threads);
        rule += "---:|---:|---:|";
    }
    let mut out = format!("{header}\n{rule}\n");
    let Some(first) = measured.first() else { return out };
    for row in &first.eda {
        out += &format!("| {} |", row.name);
        for m in measured {
            let eda = m.eda.iter().find(|r| r.name == row.name);
            let torch = m.torch.rows.iter().find(|r| r.name == row.name);
            match (eda, torch) {
                (Some(e), Some(t)) => out += &format!(" {:.2} | {:.2} | {:.2}x |", t.ms, e.millis, t.ms / e.millis),
                (Some(e), None) => out += &format!(" - | {:.2} | - |", e.millis),
                _ => out += " - | - | - |",
            }
        }
        out += "\n";
    }
    if let Some(peak) = fma_peak {
        out += &format!("\nFMA peak, measured on one core (12 FMA chains, AVX-512 where the CPU has it, else AVX2): {peak:.1} GFLOP/s per core.");
        for m in measured {
            if let Some(g) = m.eda.iter().find(|r| r.name.starts_with("f32 GEMM")) {
                out += &format!(" eda's GEMM at {} thr: {:.1} GFLOP/s = {:.0} % of {} x peak.", m.threads, g.gflops(), 100.0 * g.gflops() / (peak * m.threads as f64), m.threads);
            }
        }
        out += "\n";
    }
    out
}

/// The whole comparison from the repository root `root`, at each of `threads`.
pub fn compare(root: &Path, threads: &[usize], device: &Device) -> Result<String, ExperimentError> {
    let python = torch_python(root)?;
    let mut measured = Vec::new();
    for &n in threads {
        eprintln!("bench: eda at {n} thread(s)");
        let eda = eda_rows_on(n, device)?;
        eprintln!("bench: PyTorch at {n} thread(s)");
        let torch = torch_rows(&python, root, n)?;
        measured.push(Measured { threads: n, eda, torch });
    }
    let version = measured.first().map(|m| m.torch.torch.clone()).unwrap_or_default();
    let peak = benchmark::fma_peak_gflops();
    Ok(format!("eda against PyTorch {version} on the CPU (scripts/bench/torch_bench.py), same sizes, one run:\n\n{}", comparison_table(&measured, peak)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_are_torch_time_over_eda_time() {
        let row = |name: &str, millis| BenchRow { name: name.into(), millis, gflop: 0.0, throughput: None };
        let measured = vec![Measured {
            threads: 1,
            eda: vec![row("a", 2.0), row("b", 1.0)],
            torch: TorchRun { torch: "x".into(), threads: 1, rows: vec![TorchRow { name: "a".into(), ms: 3.0 }] },
        }];
        let table = comparison_table(&measured, None);
        assert!(table.contains("| a | 3.00 | 2.00 | 1.50x |"), "{table}");
        assert!(table.contains("| b | - | 1.00 | - |"), "{table}");
    }
}
