#!/usr/bin/env bash
# Run here (where Rust and the build live): builds `eda` with the Vulkan backend (no MuJoCo,
# no HDF5: the GPU machine has neither; 20 minutes on two cores from a warm dependency cache)
# and puts it, the Vulkan loader library and the two scripts into gpu-bundle/ (git-ignored),
# ready to be carried to a GPU machine.
set -euo pipefail
cd "$(dirname "$0")/../.."
target="${CARGO_TARGET_DIR:-$PWD/target-vulkan}"
CARGO_TARGET_DIR="$target" cargo build --release -p eda-experiments --no-default-features --features vulkan
if ! ldconfig -p | grep -q libvulkan.so.1; then
    echo "bundle: installing Debian's libvulkan1 (the Vulkan loader)" >&2
    apt-get update -qq && apt-get install -y -qq libvulkan1 >/dev/null
fi
rm -rf gpu-bundle && mkdir -p gpu-bundle/lib
# Stripped and gzipped (about 22 MB instead of 122): small enough to carry to a lent machine.
strip -o gpu-bundle/eda "$target/release/eda"
gzip -9 gpu-bundle/eda
cp -L "$(ldconfig -p | awk '/libvulkan.so.1 / {print $NF; exit}')" gpu-bundle/lib/libvulkan.so.1
cp scripts/gpu/run.sh scripts/bench/torch_bench.py gpu-bundle/
echo "bundle: gpu-bundle/ ready ($(du -sh gpu-bundle | cut -f1))"
