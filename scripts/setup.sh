#!/usr/bin/env bash
# Project setup, run by both README commands. Idempotent and quick when already done.
# Today the workspace needs only a Rust toolchain (burn's Flex backend is pure Rust); later
# stages (MuJoCo, HDF5) add their installs here, into the git-ignored .deps/ folder.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo not found; install Rust (rustup) first" >&2
    exit 1
fi
mkdir -p .deps
