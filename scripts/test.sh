#!/usr/bin/env bash
# The test command of the README: setup, then every test of the workspace in the one release
# profile that training and benchmarks use too (so nothing is built twice).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --release --workspace --features eda-envs/mujoco "$@"
