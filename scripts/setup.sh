#!/usr/bin/env bash
# Project setup, run by both README commands. Idempotent and quick when already done.
# Needs: a Rust toolchain (burn's Flex backend is pure Rust), a TrueType font for the figures'
# text and libhdf5 for the importers (both Debian packages, installed here when missing).
# MuJoCo: the PyPI wheels mujoco==3.17.0 (libmujoco + headers) and gymnasium[mujoco] (model XML
# and the Python reference environments for the equivalence tests) go into a virtual
# environment in the git-ignored .deps/ folder; .cargo/config.toml points the build at it.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo not found; install Rust (rustup) first" >&2
    exit 1
fi
mkdir -p .deps
# Debian packages: a font for the figures' text, libhdf5 (+ pkg-config to find it) for the
# D4RL/Minari importers. Installed only when missing; apt-get update runs once.
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
missing=()
[ -f "$font" ] || missing+=(fonts-dejavu-core)
command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
{ command -v pkg-config >/dev/null 2>&1 && pkg-config --exists hdf5; } || missing+=(libhdf5-dev)
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}" >&2
    sudo_cmd=""
    [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
    if ! { $sudo_cmd apt-get update -qq && $sudo_cmd apt-get install -y -qq "${missing[@]}" >/dev/null; }; then
        echo "setup: could not install ${missing[*]}; install them by hand (Debian names)" >&2
        exit 1
    fi
fi

# MuJoCo and Gymnasium, pinned, in .deps/python; libmujoco and the three model files where the
# build (.cargo/config.toml) and eda-envs look for them. Redone only when the versions change.
mujoco_version=3.17.0
gymnasium_version=1.4.0
stamp=.deps/mujoco/installed-$mujoco_version-gymnasium-$gymnasium_version
if [ ! -f "$stamp" ]; then
    python=$(command -v python3 || true)
    if [ -z "$python" ]; then
        echo "setup: python3 not found; it is needed for the MuJoCo wheel and Gymnasium" >&2
        exit 1
    fi
    echo "setup: installing mujoco==$mujoco_version and gymnasium[mujoco]==$gymnasium_version into .deps/python" >&2
    rm -rf .deps/python .deps/mujoco
    "$python" -m venv .deps/python
    .deps/python/bin/pip install -q --disable-pip-version-check "mujoco==$mujoco_version" "gymnasium[mujoco]==$gymnasium_version"
    site=$(.deps/python/bin/python -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))")
    gym=$(.deps/python/bin/python -c "import gymnasium, os; print(os.path.dirname(gymnasium.__file__))")
    mkdir -p .deps/mujoco/lib .deps/mujoco/assets
    ln -sfr "$site/libmujoco.so.$mujoco_version" .deps/mujoco/lib/libmujoco.so.$mujoco_version
    ln -sf "libmujoco.so.$mujoco_version" .deps/mujoco/lib/libmujoco.so
    for xml in hopper.xml half_cheetah.xml walker2d_v5.xml; do
        cp "$gym/envs/mujoco/assets/$xml" .deps/mujoco/assets/
    done
    touch "$stamp"
fi
