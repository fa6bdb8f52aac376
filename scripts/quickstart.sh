#!/usr/bin/env bash
# The main job of the README: setup, build `eda` (release), run the toy quickstart. A second
# run reuses every cached stage and only rewrites the report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release -p eda-experiments --bin eda
target_dir="$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
exec "$target_dir/release/eda" run configs/toy/quickstart.yaml "$@"
