#!/usr/bin/env bash
# Sweep speed (docs/sweeps.md, "Performance"): episodes per second of `stringnet sweep default`
# (recording off) with --jobs 1 and --jobs 2, and the cost of an episode against a plain
# `stringnet run default` (release builds). Wall time depends on what else runs on the machine, so
# CPU time (user + sys) per episode is printed too, with the load average.
# Usage: scripts/sweep_speed.sh [EPISODES]   (default 16; STRINGNET=path skips the release build)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
episodes=${1:-16}
[[ "$episodes" =~ ^[1-9][0-9]*$ ]] || { echo "sweep_speed.sh: EPISODES = $episodes: must be a positive whole number" >&2; exit 2; }

source "$repo/scripts/timed_binary.sh"
tmp=$(mktemp -d /tmp/sweep-speed.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# `timed NAME CMD…`: runs CMD, leaves "wall_s cpu_s max_rss_kB" in $tmp/NAME.
timed() {
  local name=$1
  shift
  /usr/bin/time -f "%e %U %S %M" -o "$tmp/$name.time" "$@" >/dev/null
  awk '{printf "%.2f %.2f %d\n", $1, $2 + $3, $4}' "$tmp/$name.time" >"$tmp/$name"
}

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
timed run "$bin" --quiet run default --out "$tmp/out-run"
read -r run_wall run_cpu _ <"$tmp/run"
printf '%-28s %8s %8s %12s %14s\n' "measurement" "wall_s" "cpu_s" "episodes/s" "cpu_s/episode"
printf '%-28s %8.2f %8.2f %12s %14.3f\n' "run default (full outputs)" "$run_wall" "$run_cpu" "-" "$run_cpu"
for jobs in 1 2; do
  timed "jobs$jobs" "$bin" --quiet sweep default --episodes "$episodes" --jobs "$jobs" --out "$tmp/out-sweep$jobs"
  read -r wall cpu _ <"$tmp/jobs$jobs"
  awk -v n="$episodes" -v w="$wall" -v c="$cpu" -v j="$jobs" 'BEGIN {
    printf "%-28s %8.2f %8.2f %12.2f %14.3f\n", "sweep --jobs " j " (" n " ep.)", w, c, n / w, c / n }'
done
read -r wall1 cpu1 _ <"$tmp/jobs1"
read -r wall2 _ _ <"$tmp/jobs2"
awk -v w1="$wall1" -v w2="$wall2" -v c1="$cpu1" -v n="$episodes" -v r="$run_cpu" 'BEGIN {
  printf "scaling 1 -> 2 jobs: %.2fx wall; an episode costs %.2f x a plain run (CPU)\n", w1 / w2, (c1 / n) / r }'
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
