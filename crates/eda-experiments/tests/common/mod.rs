//! Helpers shared by the `eda` binary's integration tests (each test file uses some of them).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh, empty scratch folder for `name`, apart from other test binaries and processes.
pub fn scratch(name: &str) -> PathBuf {
    let binary = std::env::current_exe().ok().and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned())).unwrap_or_default();
    let dir = std::env::temp_dir().join(format!("eda-{binary}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the `eda` binary with `args` to completion.
pub fn eda(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eda")).args(args).output().unwrap()
}
