#!/usr/bin/env bash
# The test command of the README: setup, then every test of the workspace in the one release
# profile that training and benchmarks use too (so nothing is built twice), then the API docs
# (warnings are errors). The downstream crate (examples/downstream, a workspace member that
# uses the library crates from outside) runs its tests with the rest. The docs are built in the
# release profile as well: its build scripts and proc macros are already compiled, so only the
# dependencies' metadata is checked (about 1 minute on two cores, against 3.5 in the dev profile).
# Last, scripts/test-slurm.sh runs `eda slurm` through a real single-node Slurm (it needs root or
# sudo for the daemons, and installs slurm-wlm and munge when they are missing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --release --workspace --features eda-envs/mujoco "$@"
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --features eda-envs/mujoco
# `eda slurm` through a real single-node Slurm that the script starts and stops (about a minute).
bash scripts/test-slurm.sh
