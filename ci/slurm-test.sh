#!/usr/bin/env bash
# ci/slurm-test.sh: the Slurm integration test. Starts the single-node cluster (ci/slurm-up.sh),
# submits the shipped examples/slurm/study.sbatch scaled down by its environment settings
# (4 shards, 2 plants, 2 controllers, 3 seeds, 2 s runs) with its merge job (afterany), waits,
# and checks: every task completed; the networks were trained once per plant across the shards;
# the merged runs.csv, summary.json and summary.md are byte-identical to the unsharded sweep's
# (run with the plants in the other order under another locale); a resubmitted task keeps its
# complete shard and a second merge succeeds; a missing shard makes the merge job fail naming it,
# with a PARTIAL summary of the rest; and docs/sweeps.md's Slurm commands as written (step 6).
# Fails with the reason, never skips. Needs root.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
t0=$(date +%s)
say() { echo "slurm-test: [${SECONDS}s] $*"; }
fail() { echo "slurm-test: FAILED: $*" >&2; exit 1; }

ci/slurm-up.sh || fail "the Slurm cluster did not start (see above)"
say "cluster up"
# The binary of `cargo test --release` (built as the integration tests build it: after the test
# step of .ci/run this is a no-op, where `cargo build --release` would rebuild with other features).
cargo test --release --no-run -q 2>/dev/null || fail "cargo test --release --no-run"
say "armlab built"

W=$ROOT/runs/ci-slurm
rm -rf "$W"; mkdir -p "$W"
# The binary cargo built (CARGO_TARGET_DIR, if set, is relative to the checkout like cargo's).
TARGET=${CARGO_TARGET_DIR:-target}
case $TARGET in /*) ;; *) TARGET=$ROOT/$TARGET ;; esac
export SHARDS=4 SEEDS=3 OUT=$W/study ARMLAB=$TARGET/release/armlab
[ -x "$ARMLAB" ] || fail "$ARMLAB: not built"
export URDFS="urdf/two_link.urdf urdf/two_link_high_friction.urdf"
export SWEEP_ARGS="--controllers smc annsmc --duration 2"

# wait_gone JOB...: until squeue no longer lists the jobs (WAIT_S seconds at most, default 150).
wait_gone() {
  local cap=${WAIT_S:-150}
  for _ in $(seq $((2 * cap))); do
    [ -z "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  squeue; fail "jobs $* still queued or running after $cap s"
}
# state JOB: the JobState of every task of JOB, one a line (scontrol keeps ended jobs 300 s).
state() { scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }

# 1. The array and its merge job, as a user submits them.
t1=$(date +%s)
jid=$(sbatch --parsable --array=0-$((SHARDS - 1)) --output="$W/slurm-%x-%A_%a.out" examples/slurm/study.sbatch) || fail "sbatch study.sbatch"
mid=$(sbatch --parsable --dependency=afterany:"$jid" --output="$W/slurm-%x-%j.out" examples/slurm/merge.sbatch) || fail "sbatch merge.sbatch"
say "submitted array job $jid (tasks 0-$((SHARDS - 1))) and merge job $mid"
wait_gone "$jid" "$mid"
t2=$(date +%s)
for f in "$W"/slurm-armlab-study-*.out "$W"/slurm-armlab-merge-"$mid".out; do
  echo "--- $(basename "$f")"; head -n 4 "$f"
done
tasks=$(state "$jid" | sort | uniq -c | tr -s ' ')
[ "$(state "$jid" | grep -c '^COMPLETED$')" = "$SHARDS" ] || fail "not every task completed: $tasks"
[ "$(state "$mid")" = COMPLETED ] || fail "the merge job did not complete: $(state "$mid")"
say "array: $SHARDS tasks COMPLETED, merge COMPLETED, in $((t2 - t1)) s from submission"

# 2. Trained once per plant across the shards (the weights-cache lock).
trained=$(sed -n 's/.*networks: \([0-9]*\) trained.*/\1/p' "$W"/slurm-armlab-study-*.out | awk '{ s += $1 } END { print s + 0 }')
[ "$trained" = 2 ] || fail "the shards trained $trained networks in all, expected 2 (one per plant)"
say "networks trained across the $SHARDS shards: $trained (2 plants)"

# 3. Byte-identical to the unsharded sweep, run with the plants in the other order, locale C.
# shellcheck disable=SC2086
LC_ALL=C "$ARMLAB" sweep --urdfs urdf/two_link_high_friction.urdf urdf/two_link.urdf --seeds "$SEEDS" $SWEEP_ARGS --jobs 2 --out "$W/whole" >/dev/null \
  || fail "the unsharded sweep"
for f in runs.csv runs.study.json summary.json summary.md; do
  cmp "$W/whole/$f" "$OUT/merged/$f" || fail "merged $f differs from the unsharded one"
done
say "merged runs.csv, runs.study.json, summary.json, summary.md byte-identical to the unsharded sweep ($(($(wc -l <"$OUT/merged/runs.csv") - 1)) runs)"

# 4. A resubmitted task keeps its complete shard; the merge again succeeds without --force.
rid=$(sbatch --parsable --array=2 --output="$W/slurm-resubmit-%A_%a.out" examples/slurm/study.sbatch) || fail "resubmit"
wait_gone "$rid"
[ "$(state "$rid")" = COMPLETED ] || fail "the resubmitted task did not complete"
grep -q "already complete" "$W"/slurm-resubmit-*.out || fail "the resubmitted task did not keep its shard: $(cat "$W"/slurm-resubmit-*.out)"
m2=$(sbatch --parsable --output="$W/slurm-merge2-%j.out" examples/slurm/merge.sbatch) || fail "second merge"
wait_gone "$m2"
[ "$(state "$m2")" = COMPLETED ] || fail "the second merge failed: $(cat "$W"/slurm-merge2-*.out)"
cmp "$W/whole/runs.csv" "$OUT/merged/runs.csv" || fail "runs.csv differs after the second merge"
say "resubmitted task 2: $(grep -o 'already complete.*' "$W"/slurm-resubmit-*.out); second merge COMPLETED, runs.csv unchanged"

# 5. A missing shard: the merge job fails, names it, and summarises the rest as PARTIAL.
mv "$OUT/runs-shard-3-of-4.csv" "$W/"
m3=$(sbatch --parsable --output="$W/slurm-merge3-%j.out" examples/slurm/merge.sbatch) || fail "third merge"
wait_gone "$m3"
[ "$(state "$m3")" = FAILED ] || fail "the merge with a shard missing did not fail: $(state "$m3")"
grep -q "missing 1 of 4 shards: 3/4" "$W"/slurm-merge3-*.out || fail "the merge did not name the missing shard: $(cat "$W"/slurm-merge3-*.out)"
grep -q "PARTIAL" "$OUT/partial/summary.md" || fail "no PARTIAL summary"
say "shard 3/4 removed: merge job FAILED with: $(grep -o 'missing 1 of 4 shards[^(]*' "$W"/slurm-merge3-*.out); $OUT/partial/summary.md says: $(grep -o 'PARTIAL.*' "$OUT/partial/summary.md" | head -n 1)"
mv "$W/runs-shard-3-of-4.csv" "$OUT/"

# 6. The Slurm commands of docs/sweeps.md, as a user types them (tests/docs_commands.rs skips
# them and checks that each is a line here): from the checkout, with the scripts' defaults (8
# shards, SEEDS 100, every urdf/*.urdf, runs/study) except the runs' length, 2 s instead of 20 s
# through the scripts' own SWEEP_ARGS (the test's "shorter --duration"). Nothing of steps 1-5 is
# in the environment. The study goes to runs/study of the checkout, which must not exist yet
# (it is removed afterwards, with the jobs' output files in the checkout).
[ ! -e "$ROOT/runs/study" ] || fail "$ROOT/runs/study exists: step 6 runs the documented Slurm commands, which write there; move it away"
t6=$(date +%s)
(
  unset SHARDS SEEDS URDFS OUT ARMLAB
  export SWEEP_ARGS="--duration 2"
  cargo build --release
  jid=$(sbatch --parsable examples/slurm/study.sbatch)             # 8 tasks: --array=0-7
  sbatch --dependency=afterany:$jid examples/slurm/merge.sbatch    # -> runs/study/merged/
  echo "$jid" >"$W/docs-jid"
) || fail "the documented Slurm commands (docs/sweeps.md)"
djid=$(cat "$W/docs-jid")
dmid=$(squeue -h -o '%i %j' | awk '$2 == "armlab-merge" { print $1 }' | head -n 1)
[ -n "$dmid" ] || fail "the documented merge job is not queued"
WAIT_S=900 wait_gone "$djid" "$dmid"   # 2400 runs of 2 s and 6 trainings, 2 tasks at a time
[ "$(state "$djid" | grep -c '^COMPLETED$')" = 8 ] || fail "documented array: not every task completed: $(state "$djid" | sort | uniq -c | tr -s ' ')"
[ "$(state "$dmid")" = COMPLETED ] || fail "the documented merge job did not complete: $(cat "$ROOT"/slurm-armlab-merge-"$dmid".out)"
for f in runs.csv runs.study.json summary.json summary.md; do
  [ -s "$ROOT/runs/study/merged/$f" ] || fail "the documented merge wrote no runs/study/merged/$f"
done
say "docs/sweeps.md's Slurm commands as written: 8 tasks and the merge COMPLETED, runs/study/merged/ has $(($(wc -l <"$ROOT/runs/study/merged/runs.csv") - 1)) runs, in $(($(date +%s) - t6)) s (the build included)"
rm -rf "$ROOT/runs/study" "$ROOT"/slurm-armlab-study-"$djid"_*.out "$ROOT"/slurm-armlab-merge-"$dmid".out

say "ok in $(($(date +%s) - t0)) s"
