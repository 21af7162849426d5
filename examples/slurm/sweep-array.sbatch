#!/usr/bin/env bash
# One shard of a sweep per array task: submit with
#   sbatch --array=0-$((M-1)) examples/slurm/sweep-array.sbatch
# Environment: SCENARIO (a bundled name or TOML path), EPISODES, SEED, OUT (a shared directory),
# optionally SWEEP_FILE and STRINGNET (the binary). Each task writes $OUT/shard-K and can be
# resubmitted after a failure: --resume finishes it without repeating an episode.
#SBATCH --job-name=stringnet-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=stringnet-sweep-%A_%a.out
set -euo pipefail
STRINGNET=${STRINGNET:-stringnet}
K=$((SLURM_ARRAY_TASK_ID + 1))
M=$SLURM_ARRAY_TASK_COUNT
extra=()
if [[ -n "${SWEEP_FILE:-}" ]]; then extra+=(--sweep "$SWEEP_FILE"); fi
exec "$STRINGNET" sweep "$SCENARIO" --episodes "$EPISODES" --seed "$SEED" \
  --shard "$K/$M" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume "${extra[@]}" --out "$OUT/shard-$K"
