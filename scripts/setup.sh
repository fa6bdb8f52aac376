#!/usr/bin/env bash
# Project setup, run by both README commands. Idempotent and quick when already done.
# Needs: a Rust toolchain (burn's Flex backend is pure Rust) and a TrueType font for the
# figures' text (Debian's fonts-dejavu-core, installed here when missing). Later stages
# (MuJoCo, HDF5) add their installs here, into the git-ignored .deps/ folder.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo not found; install Rust (rustup) first" >&2
    exit 1
fi
mkdir -p .deps
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
if [ ! -f "$font" ]; then
    echo "setup: installing fonts-dejavu-core (figure labels need $font)" >&2
    if command -v apt-get >/dev/null 2>&1; then
        sudo_cmd=""
        [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
        $sudo_cmd apt-get update -qq && $sudo_cmd apt-get install -y -qq fonts-dejavu-core >/dev/null
    fi
    [ -f "$font" ] || { echo "setup: could not install $font; install fonts-dejavu-core by hand" >&2; exit 1; }
fi
