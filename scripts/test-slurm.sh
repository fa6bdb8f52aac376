#!/usr/bin/env bash
# The Slurm tests of issue 27, against a real single-node Slurm (scripts/local-slurm.sh) that
# this script starts in a temporary folder and stops again, however it ends. Part of the README's
# test command (scripts/test.sh runs it last); runs alone too. Needs root (or sudo) for the
# daemons, and the eda binary of the release build (built here when missing).
#
# 1. A toy sweep (2 tasks x 2 betas, tiny budget) through `eda slurm` leaves the cache and the
#    report of a local `eda run --workers 2`, byte for byte; the wall times of both are printed.
# 2. A task that fails (a corrupted behavior checkpoint, read by the aligned level) stops the
#    levels after it, and `eda slurm status` names the failed artifacts and their logs.
# 3. One locomotion row (hopper-medium-replay, 3 seeds x every method, at a tiny budget) through
#    `eda slurm` leaves the cache of a local run byte for byte, and its report but for the wall
#    times (the table's wall-time line, summary.csv's train_seconds and eval_seconds).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
target=${CARGO_TARGET_DIR:-$repo/target}
cargo build --release --workspace --features eda-envs/mujoco --quiet
eda="$target/release/eda"

work=$(mktemp -d /tmp/eda-test-slurm.XXXXXX)
cleanup() {
    bash "$repo/scripts/local-slurm.sh" stop "$work/slurm" || true
    rm -rf "$work"
}
trap cleanup EXIT
# Assigned first: a failed start stops the script here (`eval "$(...)"` would hide it).
exports=$(bash scripts/local-slurm.sh start "$work/slurm")
eval "$exports"
export SLURM_CONF

cd "$work"
cp "$repo/crates/eda-experiments/tests/fixtures/tiny-sweep.yaml" sweep.yaml

fail() { echo "test-slurm: FAILED: $*" >&2; exit 1; }
now() { date +%s.%N; }
since() { awk -v start="$1" -v end="$(now)" 'BEGIN { print end - start }'; }
# Waits until no job of this test is queued or running (at most 5 minutes).
drain() {
    for _ in $(seq 1500); do
        [ -z "$(squeue -h)" ] && return 0
        sleep 0.2
    done
    squeue >&2
    fail "jobs still queued after 5 minutes"
}
# Every file of a folder as "name checksum", wall times, locks and temporary files aside.
listing() { (cd "$1" && find . -type f ! -name '*.seconds' ! -path './.*' ! -name '.*' | sort | xargs -r sha256sum); }

echo "test-slurm: local eda run --workers 2" >&2
start=$(now)
"$eda" run sweep.yaml --out local --results local-report --workers 2 2>local.log || { cat local.log >&2; fail "the local run"; }
local_seconds=$(since "$start")

echo "test-slurm: eda slurm --max-parallel 2" >&2
start=$(now)
"$eda" slurm sweep.yaml --out sl --results sl-report --max-parallel 2
drain
slurm_seconds=$(since "$start")
"$eda" slurm status sl | tee status.txt
grep -q "^report .* 1 done" status.txt || fail "the report job did not finish (logs in sl/slurm/logs)"
diff <(listing local/cache) <(listing sl/cache) || fail "the Slurm run's cache differs from the local run's"
diff <(listing local-report) <(listing sl-report) || fail "the Slurm run's report differs from the local run's"
tasks=$(find sl/slurm/logs -name '*.log' | wc -l)
start=$(now)
"$eda" run sweep.yaml --out sl --results sl-report --stage behavior --index 0 2>/dev/null
task_seconds=$(since "$start")
printf 'test-slurm: toy sweep: cache and report byte-identical; local --workers 2 %.1f s, Slurm (%d jobs and array tasks, 2 at once) %.1f s; an eda task with its artifact cached %.2f s\n' \
    "$local_seconds" "$tasks" "$slurm_seconds" "$task_seconds" >&2

# A task refuses another plan than the one submitted (the file changed since).
if "$eda" run sweep.yaml --out sl --results sl-report --plan 0000000000000000 --stage behavior --index 0 2>plan.log; then
    fail "a task ran under another plan"
fi
grep -q "not the 0000000000000000 it was submitted with" plan.log || fail "the plan error does not say what changed: $(cat plan.log)"
# `eda report` works on the cache the report job completed.
"$eda" report sl 2>/dev/null
diff <(listing local-report) <(listing sl-report) || fail "eda report after the Slurm run changed the report"

echo "test-slurm: a failing task stops the levels after it" >&2
"$eda" run sweep.yaml --out broken --results broken-report --stage behavior 2>/dev/null
victim=$(ls broken/cache/behavior-*.ckpt | head -1)
head -c 100 "$victim" > "$victim.cut" && mv "$victim.cut" "$victim"
"$eda" slurm sweep.yaml --out broken --results broken-report --max-parallel 2
drain
"$eda" slurm status broken | tee status.txt
grep -q "^aligned .* 2 failed" status.txt || fail "status does not count the two aligned tasks on the corrupted model as failed"
grep -q "failed: aligned-.*log .*broken/slurm/logs/aligned-[0-9].log: error:" status.txt || fail "status does not name a failed artifact with its log and error"
grep -q "^samples .* 0 done" status.txt || fail "a level after the failure ran"
[ ! -e broken-report/table.md ] || fail "the report was written after a failed level"
echo "test-slurm: one locomotion row" >&2
cat > row.yaml <<EOF
name: slurm-hopper-medium-replay
datasets: [hopper-medium-replay]
seeds: [0, 1, 2]
locomotion:
  snapshot_root: $repo/snapshots/sac
  dataset_size: 20000
  net: {action_width: 16, state_width: 16, hidden: 64, blocks: 2, expansion: 2}
  pretrain: {steps: 300, batch_size: 128}
  hidden: [64, 64]
  critic: {steps: 500, batch_size: 128}
  awr: {steps: 200, batch_size: 128}
  qgpo: {steps: 40, batch_states: 16}
  diffusion_ql: {steps: 200, batch_size: 128}
  alignment_fraction: 0.02
  align: {steps: 40, batch_states: 16, beta: 0.2}
  sampler: {steps: 8}
  episodes: 3
EOF
start=$(now)
"$eda" run row.yaml --out row-local --results row-local-report --cache row-local-cache --workers 2 2>row-local.log || { cat row-local.log >&2; fail "the local locomotion run"; }
row_local_seconds=$(since "$start")
start=$(now)
"$eda" slurm row.yaml --out row-sl --results row-sl-report --cache row-sl-cache --max-parallel 2
drain
row_slurm_seconds=$(since "$start")
"$eda" slurm status row-sl | tee status.txt
grep -q "^report .* 1 done" status.txt || fail "the locomotion report job did not finish (logs in row-sl/slurm/logs)"
diff <(listing row-local-cache) <(listing row-sl-cache) || fail "the Slurm locomotion cache differs from the local run's"
# The report without its wall times, which differ between any two runs.
timeless() {
    grep -v '^Wall time' "$1/table.md"
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /_seconds$/) drop[i] = 1 }
             { line = ""; for (i = 1; i <= NF; i++) if (!drop[i]) line = line $i ","; print line }' "$1/summary.csv"
}
diff <(timeless row-local-report) <(timeless row-sl-report) || fail "the Slurm locomotion report differs from the local run's"
tasks=$(find row-sl/slurm/logs -name '*.log' | wc -l)
printf 'test-slurm: locomotion row: cache byte-identical, report identical but for wall times; local --workers 2 %.1f s, Slurm (%d jobs and array tasks, 2 at once) %.1f s\n' \
    "$row_local_seconds" "$tasks" "$row_slurm_seconds" >&2
echo "test-slurm: passed" >&2
