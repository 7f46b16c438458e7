#!/bin/bash
# The merge job of examples/slurm/study.sbatch: runs after every array task has ended, however
# it ended (submit with --dependency=afterany:<array job id>; afterok would wait forever after a
# failed task). When all shards are there it writes OUT/merged/{runs.csv,summary.json,summary.md},
# the unsharded study byte for byte. When some are missing it names them and their task IDs,
# summarises what is there in OUT/partial (labelled PARTIAL) and fails, so the job shows it.
#
# Settings: OUT and ARMLAB as in study.sbatch.
#
#SBATCH --job-name=armlab-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
set -uo pipefail

OUT=${OUT:-runs/study}
ARMLAB=${ARMLAB:-target/release/armlab}

if [ ! -x "$ARMLAB" ]; then
  echo "merge.sbatch: $ARMLAB not found in $PWD: build it (cargo build --release), submit from the checkout or with --chdir, or set ARMLAB" >&2
  exit 2
fi
# armlab merge exits 0 for the whole study (failed runs are results), 2 when it refuses
# (missing, foreign or conflicting shards, named in its error).
"$ARMLAB" merge "$OUT" --out "$OUT/merged"
rc=$?
if [ "$rc" -eq 0 ]; then
  exit 0
fi
echo "merge.sbatch: the merge was refused (exit $rc, see above). If shards are missing or interrupted, resubmit their tasks with" >&2
echo "  sbatch --array=<their --shard-index values, comma-separated> examples/slurm/study.sbatch" >&2
echo "merge.sbatch: summarising the shards that are there in $OUT/partial" >&2
# Exit 3 is the expected "partial" status here.
"$ARMLAB" merge "$OUT" --allow-partial --out "$OUT/partial" >/dev/null || true
exit 1
