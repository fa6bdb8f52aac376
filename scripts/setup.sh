#!/usr/bin/env bash
# Project setup, run by both README commands. Idempotent and quick when already done.
# Needs: a Rust toolchain (burn's Flex backend is pure Rust), a TrueType font for the figures'
# text and libhdf5 for the importers (both Debian packages, installed here when missing).
# MuJoCo will add its install here, into the git-ignored .deps/ folder.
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
