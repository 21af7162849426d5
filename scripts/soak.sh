#!/usr/bin/env bash
# Soak: `stringnet sweep default --episodes N --sweep examples/sweeps/soak.toml` (every attacker
# model with variants, noise, faults) under `/usr/bin/time -v`, sampling the sweep's resident
# memory while it runs. Prints the episodes, the outcome counts (overall and per model of the sweep
# file), panics, non-finite states, rejected draws, and the peak RSS when N/10, N/2 and N episodes
# were done, so flat memory shows. Not run in CI (docs/sweeps.md, "Soak").
# Usage: scripts/soak.sh N [SEED] [JOBS]   (STRINGNET=path/to/stringnet skips the release build;
#        SOAK_OUT=DIR keeps the sweep directory, default a temp dir removed at the end)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
n=${1:?usage: scripts/soak.sh N [SEED] [JOBS]}
seed=${2:-11}
jobs=${3:-$(nproc)}
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "soak.sh: N = $n: must be a positive whole number" >&2; exit 2; }

source "$repo/scripts/timed_binary.sh"

tmp=$(mktemp -d /tmp/soak.XXXXXX)
out=${SOAK_OUT:-$tmp/sweep}
timer=
cleanup() {
  if [[ -n "$timer" ]]; then kill "$timer" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

/usr/bin/time -v -o "$tmp/time.txt" "$bin" --quiet sweep default --episodes "$n" --seed "$seed" \
  --jobs "$jobs" --sweep examples/sweeps/soak.toml --out "$out" &
timer=$!
# The sweep is the only child of `time`; its pid appears once it has been exec'd.
sweep_pid=
while [[ -z "$sweep_pid" ]] && kill -0 "$timer" 2>/dev/null; do
  sweep_pid=$(pgrep -P "$timer" || true)
  sleep 0.1
done
marks=($((n / 10)) $((n / 2)))
labels=("N/10" "N/2")
next=0
while kill -0 "$timer" 2>/dev/null && [[ $next -lt ${#marks[@]} ]]; do
  done_episodes=$(wc -l <"$out/journal.tsv" 2>/dev/null || echo 0)
  while [[ $next -lt ${#marks[@]} && $done_episodes -ge ${marks[$next]} ]]; do
    hwm=$(awk '/^VmHWM:/ {print $2}' "/proc/$sweep_pid/status" 2>/dev/null || echo "?")
    echo "peak RSS at ${labels[$next]} ($done_episodes episodes done): ${hwm} kB"
    next=$((next + 1))
  done
  sleep 0.5
done
status=0
wait "$timer" || status=$?
timer=
if [[ $status -ne 0 ]]; then
  echo "soak.sh: the sweep exited $status" >&2
  cat "$tmp/time.txt" >&2
  exit 1
fi
echo "peak RSS at N ($n episodes done): $(awk -F': ' '/Maximum resident set size/ {print $2}' "$tmp/time.txt") kB"
awk -F': ' '/Elapsed \(wall clock\)|User time|System time/ {print $1 ": " $2}' "$tmp/time.txt" | sed 's/^\t//'

python3 - "$out/results.csv" <<'EOF'
import collections, csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
outcomes = collections.Counter(r["outcome"] for r in rows)
print(f"episodes: {len(rows)}")
print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items())))
for name in ("panicked", "non_finite", "rejected"):
    print(f"{name}: {outcomes.get(name, 0)}")
numeric = [k for k in rows[0] if k not in ("outcome", "attacker_model", "error", "fault_defenders", "fault_times_s")]
bad = sum(1 for r in rows for k in numeric if r[k] and not math.isfinite(float(r[k])))
print(f"non-finite numbers in results.csv: {bad}")
print(f"episodes with faults: {sum(1 for r in rows if r['faults'] not in ('', '0'))}")
by_model = collections.defaultdict(collections.Counter)
for r in rows:
    by_model[(int(r["attacker_model_index"]), r["attacker_model"])][r["outcome"]] += 1
print("per model (index kind: outcomes):")
for (i, kind), c in sorted(by_model.items()):
    print(f"  {i:2} {kind}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
EOF
