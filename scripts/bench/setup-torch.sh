#!/usr/bin/env bash
# PyTorch for `eda bench --compare-torch`, pinned, in the git-ignored .deps/torch virtual
# environment. Idempotent: quick once done, redone only when the version changes. Not part of the
# README's two commands or of CI (the download is a few GB: PyPI's Linux wheel of torch pulls
# CUDA's libraries and loads them at import even on a CPU-only machine).
set -euo pipefail
cd "$(dirname "$0")/../.."
torch_version=2.15.0
venv=.deps/torch
stamp=$venv/installed-torch-$torch_version
[ -f "$stamp" ] && exit 0
python=$(command -v python3 || true)
if [ -z "$python" ]; then
    echo "setup-torch: python3 not found" >&2
    exit 1
fi
rm -rf "$venv"
"$python" -m venv "$venv"
echo "setup-torch: installing torch==$torch_version into $venv (a few GB from PyPI)" >&2
"$venv/bin/pip" install --quiet --disable-pip-version-check "torch==$torch_version" "numpy<3"
"$venv/bin/python3" -c "import torch; torch.randn(2, 2) @ torch.randn(2, 2)"
touch "$stamp"
