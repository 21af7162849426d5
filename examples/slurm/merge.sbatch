#!/usr/bin/env bash
# Merges the shards of examples/slurm/sweep-array.sbatch once every task succeeded:
#   sbatch --dependency=afterok:$ARRAY_JOB_ID examples/slurm/merge.sbatch
# Environment: OUT (the array's directory), SHARDS (M), optionally STRINGNET. Writes $OUT/merged.
#SBATCH --job-name=stringnet-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=stringnet-merge-%j.out
set -euo pipefail
STRINGNET=${STRINGNET:-stringnet}
dirs=()
for k in $(seq 1 "$SHARDS"); do dirs+=("$OUT/shard-$k"); done
exec "$STRINGNET" merge "${dirs[@]}" --report --out "$OUT/merged"
