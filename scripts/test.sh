#!/usr/bin/env bash
# The test command of the README: setup, then every test of the workspace in the one release
# profile that training and benchmarks use too (so nothing is built twice), then the API docs
# (warnings are errors) and the downstream crate that uses eda-models and eda-align from
# outside the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --release --workspace --features eda-envs/mujoco "$@"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --features eda-envs/mujoco
# The downstream crate shares the target folder (and so the built dependencies).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
cargo run --release --manifest-path examples/downstream/Cargo.toml
