#!/usr/bin/env bash
# Submits a sharded sweep and its merge: submit.sh SCENARIO EPISODES SEED SHARDS OUT [SWEEP_FILE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export SCENARIO=$1 EPISODES=$2 SEED=$3 SHARDS=$4 OUT=$5 SWEEP_FILE=${6:-}
mkdir -p "$OUT"
array=$(sbatch --parsable --export=ALL --array=0-$((SHARDS - 1)) --chdir="$OUT" "$here/sweep-array.sbatch")
merge=$(sbatch --parsable --export=ALL --dependency=afterok:"$array" --chdir="$OUT" "$here/merge.sbatch")
echo "array job $array, merge job $merge"
