#!/usr/bin/env bash
# Run on the GPU machine, inside gpu-bundle/ (no network, no Rust needed): checks that the
# NVIDIA Vulkan driver is visible, then times `eda bench --device vulkan` and the PyTorch
# script on the same GPU, one after the other. Well under 10 minutes.
set -uo pipefail
cd "$(dirname "$0")"
[ -f eda ] || gunzip -k eda.gz
export LD_LIBRARY_PATH="$PWD/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || echo "run: nvidia-smi not found"
icd=$(ls /usr/share/vulkan/icd.d/nvidia*.json /etc/vulkan/icd.d/nvidia*.json 2>/dev/null | head -1)
if [ -z "$icd" ]; then
    echo "run: no NVIDIA Vulkan ICD manifest under /usr/share/vulkan/icd.d or /etc/vulkan/icd.d;" >&2
    echo "run: the driver's Vulkan part is missing, so burn's vulkan device cannot start" >&2
else
    echo "run: Vulkan ICD $icd"
    export VK_ICD_FILENAMES="$icd"
fi
# Without a usable adapter burn stops with "no adapter found on the requested graphics API".
timeout 420 ./eda bench --device vulkan
echo
timeout 150 python3 torch_bench.py --device cuda || echo "run: the PyTorch timing failed (is torch with CUDA installed?)"
