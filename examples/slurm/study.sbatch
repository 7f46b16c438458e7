#!/bin/bash
# An armlab Monte Carlo study as a Slurm job array: array task I runs shard I (0-based) of
# SHARDS. From the armlab checkout, on a file system every node sees, after
# `cargo build --release`:
#
#   jid=$(sbatch --parsable examples/slurm/study.sbatch)
#   sbatch --dependency=afterany:$jid examples/slurm/merge.sbatch
#
# (or `sbatch --chdir=/path/to/armlab ...` from elsewhere: relative paths resolve against it).
# A task that failed is resubmitted alone, e.g. task 3: `sbatch --array=3 examples/slurm/study.sbatch`,
# then the merge again; a shard whose file is complete is kept and not rerun.
#
# Settings (environment variables; sbatch passes the submitting shell's environment on):
#   SHARDS      number of shards; must match --array=0-(SHARDS-1)        (default 8)
#   SEEDS       evaluation seeds per plant x controller                  (default 100)
#   URDFS       the plants; order and locale do not matter               (default urdf/*.urdf)
#   OUT         the study directory, shared by every task and the merge  (default runs/study)
#   ARMLAB      the armlab binary                                        (default target/release/armlab)
#   SWEEP_ARGS  more `armlab sweep` options, e.g. "--controllers smc annsmc --duration 10"
#
#SBATCH --job-name=armlab-study
#SBATCH --array=0-7
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

SHARDS=${SHARDS:-8}
SEEDS=${SEEDS:-100}
URDFS=${URDFS:-urdf/*.urdf}
OUT=${OUT:-runs/study}
ARMLAB=${ARMLAB:-target/release/armlab}
SWEEP_ARGS=${SWEEP_ARGS:-}

: "${SLURM_ARRAY_TASK_ID:?is not set: this is a job array task; submit it with sbatch (see the top of this file)}"
if [ ! -x "$ARMLAB" ]; then
  echo "study.sbatch: $ARMLAB not found in $PWD: build it (cargo build --release), submit from the checkout or with --chdir, or set ARMLAB" >&2
  exit 2
fi
echo "study.sbatch: task $SLURM_ARRAY_TASK_ID of $SHARDS shards on $(hostname), ${SLURM_CPUS_PER_TASK:-1} CPU(s), in $PWD"
# --jobs matches the CPUs Slurm gave the task (by default armlab would use every core it sees).
# shellcheck disable=SC2086 # URDFS and SWEEP_ARGS are lists of words
exec "$ARMLAB" sweep --urdfs $URDFS --seeds "$SEEDS" $SWEEP_ARGS \
  --shard-index "$SLURM_ARRAY_TASK_ID" --shard-count "$SHARDS" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT"
