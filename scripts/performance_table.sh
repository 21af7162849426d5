#!/usr/bin/env bash
# Regenerates docs/performance.md (not run in CI: it takes a few minutes and needs a quiet machine).
#
#   bash scripts/performance_table.sh
#
# 1. Release build of the `stringnet` binary and of the `profile_run` example.
# 2. Criterion medians (short measurement: 1 s warm-up, 3 s measurement, 10 samples) of
#    mission/bare_loop, mission/default_run_no_recording, mission/straight-to-goal_run_no_recording
#    and mission_large/large-200v100_first_30s_no_recording, in the same `cargo bench` run.
# 3. Whole-process wall times of `stringnet run` (default, straight-to-goal, large-100v50,
#    large-200v100), the median of PERF_REPEATS runs (default 3), with every output and with
#    `--record summary` / `--record none` / `--trajectory-format parquet` when the binary accepts
#    them (a flag it rejects is skipped, and the table says so);
#    PERF_SCENARIOS="default straight-to-goal" limits the list; PERF_NOTE="..." adds a line under
#    the header (say, the machine's load while it ran).
#    The trajectory file sizes of each scenario, CSV and Parquet (one run each).
# 4. Callgrind instructions per agent-step (if valgrind is installed) of the profile_run example.
# 5. "Before": the same whole-process timings, criterion medians and callgrind counts for the
#    binaries in $BASE_TARGET (default target_base/, main built at the start of the work, with
#    `cargo build --release -p stringnet_cli`, `cargo bench --no-run -p stringnet_sim --bench
#    mission` and `cargo build --release -p stringnet_sim --example profile_run`) when present.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
base_target=${BASE_TARGET:-$root/target_base}
# Whole-process scenarios (override to shorten a run on a busy machine).
read -r -a scenarios <<<"${PERF_SCENARIOS:-default straight-to-goal large-100v50 large-200v100}"
repeats=${PERF_REPEATS:-3}
if ! [ "$repeats" -ge 1 ] 2>/dev/null; then
  echo "PERF_REPEATS must be a whole number >= 1 (got '$repeats')" >&2
  exit 2
fi
out_md=$root/docs/performance.md
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cargo build --release -q -p stringnet_cli
cargo build --release -q -p stringnet_sim --example profile_run
bin=$CARGO_TARGET_DIR/release/stringnet
profile_run=$CARGO_TARGET_DIR/release/examples/profile_run

# --- criterion -------------------------------------------------------------------------------
crit_args=(--warm-up-time 1 --measurement-time 3 --sample-size 10 --noplot)
cargo bench -q -p stringnet_sim --bench mission -- "${crit_args[@]}" \
  'mission/(bare_loop|default_run_no_recording|straight-to-goal_run_no_recording)$|mission_large/' \
  >"$work/bench.txt" 2>&1
# "name  time: [lo median hi]" -> "name<TAB>median_seconds"
medians() {
  python3 - "$1" <<'PY'
import re, sys
unit = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}
name = None
for line in open(sys.argv[1], encoding="utf-8"):
    m = re.match(r"^(\S+/\S+)", line)
    if m and "time:" not in line:
        name = m.group(1)
    t = re.search(r"time:\s+\[(\S+) (\S+) (\S+) (\S+) (\S+) (\S+)\]", line)
    if t:
        head = re.match(r"^(\S+/\S+)\s+time:", line)
        if head:
            name = head.group(1)
        print(f"{name}\t{float(t.group(3)) * unit[t.group(4)]}")
PY
}
medians "$work/bench.txt" >"$work/medians.tsv"
median_of() { awk -F'\t' -v n="$1" '$1 == n { print $2 }' "$2"; }

# Agent-steps and simulated time of a run (agents x steps), from a profile_run binary (the
# current one, or the base one for the "Before" rows).
agent_steps() { local p=$1; shift; "$p" "$@" | sed -n 's/.*agent_steps=\([0-9]*\).*/\1/p'; }
sim_time() { local p=$1; shift; "$p" "$@" | sed -n 's/.* t_s=\([0-9.]*\).*/\1/p'; }
as_default=$(agent_steps "$profile_run" default)
as_straight=$(agent_steps "$profile_run" straight-to-goal)
as_large30=$(agent_steps "$profile_run" large-200v100 30)
t_default=$(sim_time "$profile_run" default)
t_straight=$(sim_time "$profile_run" straight-to-goal)
t_large30=$(sim_time "$profile_run" large-200v100 30)

row_crit() { # label, median name, agent-steps, simulated seconds, medians file
  local m
  m=$(median_of "$2" "$5")
  if [ -z "$m" ]; then
    echo "| $1 | (not measured) | | |"
    return
  fi
  python3 -c "m=$m; a=$3; t=$4; print(f'| $1 | {m*1e3:.1f} ms | {a/m:.3g} | {t/m:.0f}x |')"
}

# --- whole-process timings -------------------------------------------------------------------
flag_ok() { # binary, flag...: does `run` accept it? (a 1-second run of a tiny scenario)
  local b=$1
  shift
  "$b" run straight-to-goal --quiet --out "$work/probe" "$@" >/dev/null 2>&1 && rm -rf "$work/probe"
}
wall() { # binary, scenario, extra args... -> the median of $repeats wall times [s]
  local b=$1 s=$2
  shift 2
  local t0 t1 k times=()
  for ((k = 0; k < repeats; k++)); do
    t0=$(date +%s.%N)
    "$b" run "$s" --quiet --out "$work/run_$s" "$@" >/dev/null
    t1=$(date +%s.%N)
    rm -rf "$work/run_$s"
    times+=("$(python3 -c "print($t1 - $t0)")")
  done
  python3 -c "import statistics, sys; print(f'{statistics.median(map(float, sys.argv[1:])):.3f}')" "${times[@]}"
}
whole_rows() { # binary, profile_run binary of the same commit (for the simulated times)
  local b=$1 p=$2 s full summary none parquet sim
  local have_record=no have_parquet=no
  flag_ok "$b" --record none && have_record=yes
  flag_ok "$b" --trajectory-format parquet && have_parquet=yes
  for s in "${scenarios[@]}"; do
    if [ "$p" = "$profile_run" ]; then sim=${sim_s[$s]}; else sim=$(sim_time "$p" "$s"); fi
    full=$(wall "$b" "$s")
    if [ $have_record = yes ]; then
      summary=$(wall "$b" "$s" --record summary)
      none=$(wall "$b" "$s" --record none)
    else
      summary="(no --record)" none="(no --record)"
    fi
    if [ $have_parquet = yes ]; then parquet=$(wall "$b" "$s" --trajectory-format parquet); else parquet="(no --trajectory-format)"; fi
    python3 - "$s" "$sim" "$full" "$summary" "$none" "$parquet" <<'PY'
import sys
s, sim, full, summary, none, parquet = sys.argv[1:]
def cell(x):
    try:
        v = float(x)
    except ValueError:
        return x
    return f"{v:.3f} s ({float(sim) / v:.0f}x)" if sim else f"{v:.3f} s"
print(f"| {s} | {sim or '?'} s | {cell(full)} | {cell(summary)} | {cell(none)} | {cell(parquet)} |")
PY
  done
  [ $have_record = yes ] || echo "skipped --record summary|none: the binary rejects it" >&2
  [ $have_parquet = yes ] || echo "skipped --trajectory-format parquet: the binary rejects it" >&2
}
# Trajectory file sizes [MB] of each whole run, CSV and Parquet (deterministic: one run each).
size_rows() { # binary
  local b=$1 s csv pq
  for s in "${scenarios[@]}"; do
    "$b" run "$s" --quiet --out "$work/size_csv" >/dev/null
    "$b" run "$s" --quiet --out "$work/size_pq" --trajectory-format parquet >/dev/null
    csv=$(stat -c %s "$work/size_csv/trajectory.csv")
    pq=$(stat -c %s "$work/size_pq/trajectory.parquet")
    rm -rf "$work/size_csv" "$work/size_pq"
    python3 -c "c=$csv; p=$pq; print(f'| $s | {c/1e6:.2f} MB | {p/1e6:.2f} MB | {c/p:.1f}x |')"
  done
}
# Simulated time of each whole run (the outputs do not change it).
declare -A sim_s
for s in "${scenarios[@]}"; do
  sim_s[$s]=$(sim_time "$profile_run" "$s")
done

# --- callgrind -------------------------------------------------------------------------------
# callgrind_rows PROFILE_RUN_BINARY
callgrind_rows() {
  if ! command -v valgrind >/dev/null; then
    echo "| (valgrind not installed) | | |"
    return
  fi
  local args label ir as
  for args in "--bare 26 18065" "default" "straight-to-goal" "large-200v100 10"; do
    label=$args
    # shellcheck disable=SC2086
    ir=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$1" $args 2>&1 >/dev/null |
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
    if [ -z "$ir" ]; then
      echo "| profile_run $label | (not measured) | |"
      continue
    fi
    # shellcheck disable=SC2086
    as=$(agent_steps "$1" $args)
    python3 -c "print(f'| profile_run $label | {$ir/1e9:.3f} G | {$ir/$as:.0f} |')"
  done
}

commit=$(git rev-parse --short HEAD)
dirty=$(git status --porcelain --untracked-files=no | grep -q . && echo " (with uncommitted changes)" || true)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
{
  echo "# Performance"
  echo
  echo "Generated by \`bash scripts/performance_table.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit"
  echo "\`$commit\`$dirty; machine: $(nproc) cores (shared), $cpu. Not run in CI."
  [ -z "${PERF_NOTE:-}" ] || echo "$PERF_NOTE"
  echo
  echo "## Method"
  echo
  echo "- **Criterion** medians, short measurement (1 s warm-up, 3 s, 10 samples), all in one"
  echo "  \`cargo bench -p stringnet_sim --bench mission\` run, so the bare loop and the mission share"
  echo "  the machine's load. Agent-steps = agents × steps (the default run: 26 × 18 065)."
  echo "  \`bare_loop\` is \`stringnet_sim::agent::bare_pd_loop\`: the damped double integrator under a"
  echo "  saturated PD law, RK4 — the physical anchor, same agents and steps as the default run."
  echo "  \`large-200v100\` is timed over its first 30 s simulated (gathering and the start of seeking)."
  echo "- **Whole process**: wall time of \`stringnet run <scenario> --quiet\` (setup, simulation,"
  echo "  every output: summary, trajectory, nets, events, snapshots, replay), the median of"
  echo "  $repeats runs each; speed-up = simulated time / wall time. Columns without the flag in this"
  echo "  binary say so."
  echo "- **Callgrind**: instructions of \`crates/stringnet_sim/examples/profile_run.rs\` (no"
  echo "  recording), repeatable on a shared machine, per agent-step."
  echo "- Machine load from the other developers makes wall times noisy (up to 2-3x); callgrind is not."
  echo
  echo "## After (this commit)"
  echo
  echo "| criterion bench | median | agent-steps/s | real time |"
  echo "|---|---|---|---|"
  row_crit "bare loop (26 agents, 18 065 steps)" mission/bare_loop "$as_default" "$t_default" "$work/medians.tsv"
  row_crit "default, no recording" mission/default_run_no_recording "$as_default" "$t_default" "$work/medians.tsv"
  row_crit "straight-to-goal, no recording" mission/straight-to-goal_run_no_recording "$as_straight" "$t_straight" "$work/medians.tsv"
  row_crit "large-200v100, first 30 s, no recording" mission_large/large-200v100_first_30s_no_recording "$as_large30" "$t_large30" "$work/medians.tsv"
  echo
  echo "| whole process | simulated | every output | --record summary | --record none | --trajectory-format parquet |"
  echo "|---|---|---|---|---|---|"
  whole_rows "$bin" "$profile_run"
  echo
  echo "| trajectory file | trajectory.csv | trajectory.parquet | CSV / Parquet |"
  echo "|---|---|---|---|"
  size_rows "$bin"
  echo
  echo "| callgrind | instructions | per agent-step |"
  echo "|---|---|---|"
  callgrind_rows "$profile_run"
  if [ -x "$base_target/release/stringnet" ]; then
    echo
    echo "## Before (main at the start of the work, built into a separate target directory, \$BASE_TARGET)"
    echo
    base_bench=$(ls -t "$base_target"/release/deps/mission-* 2>/dev/null | grep -v '\.d$' | head -1 || true)
    if [ -n "$base_bench" ]; then
      "$base_bench" --bench "${crit_args[@]}" \
        'mission/(default_run_no_recording|straight-to-goal_run_no_recording)$' >"$work/base_bench.txt" 2>&1 || true
      medians "$work/base_bench.txt" >"$work/base_medians.tsv"
      echo "| criterion bench | median | agent-steps/s | real time |"
      echo "|---|---|---|---|"
      row_crit "default, no recording" mission/default_run_no_recording "$as_default" "$t_default" "$work/base_medians.tsv"
      row_crit "straight-to-goal, no recording" mission/straight-to-goal_run_no_recording "$as_straight" "$t_straight" "$work/base_medians.tsv"
      echo
    fi
    echo "| whole process | simulated | every output | --record summary | --record none | --trajectory-format parquet |"
    echo "|---|---|---|---|---|---|"
    base_profile_run=$base_target/release/examples/profile_run
    [ -x "$base_profile_run" ] || base_profile_run=$profile_run
    whole_rows "$base_target/release/stringnet" "$base_profile_run"
    echo
    if [ -x "$base_target/release/examples/profile_run" ]; then
      echo "| callgrind | instructions | per agent-step |"
      echo "|---|---|---|"
      callgrind_rows "$base_target/release/examples/profile_run"
    fi
  fi
  echo
  echo "## What changed (rounds one to three, the fourth's exact part and the fifth: outputs byte-identical but the PNGs' bytes)"
  echo
  cat <<'NOTES'
Every bundled scenario's `summary.json` (but `wall_time_s`), `trajectory.csv`, `events.json`
and `net.json` are byte-identical before and after (checked on default, straight-to-goal,
from-above, head-on, twelve-vs-four, close-start, large-100v50). Each change is an exact rewrite:

- **Defender–defender avoidance** (`stringnet_math::avoidance::avoidance_accels_pairwise`):
  each pair once (`u_p(j, i) = −u_p(i, j)` exactly), summed per defender in ascending id (the
  brute-force order), with the range cull inlined; above 150 defenders the pairs come from the
  spatial grid (`stringnet_math::spatial_grid`, cells of the blending range, neighbour ids
  sorted). Property test: bit-equal to the per-defender sum, loop and grid.
- **Closest-pair metric** (`update_metrics`): `closest_pair_sq`, through the grid with the
  current minimum as radius above 150 defenders (replaced in the second round by a sweep along x).
- **Net contacts**: when no face's box over the step meets any attacker path's box (grown by
  the skin and a round-off margin), there is no first-pass crossing, so the step has no contact:
  the face cache is not built. The swarm inside a closed net away from its faces takes this path.
- **Attackers' nearest-face term**: an upper bound of the k-th nearest distance from the faces
  with the nearest planes (exact for an attacker inside a closed convex net), then the scan in
  the original order tests the plane bound first; faces beyond the bound cannot be among the k
  nearest, so the term is unchanged (the existing culled-vs-brute-force property test).
- **Spatial grid** switch-over above 150 defenders (`stringnet_sim::pairwise::BRUTE_FORCE_MAX_AGENTS`),
  measured with callgrind over the first seconds of the large runs (defenders still clustered,
  many neighbours each): at 100 defenders the grid's rebuild and 27-cell queries cost more than
  the double loop's ~10 instructions per pair; at 200 they cost 5 % less (387 M against 406 M
  instructions for the pairwise terms over the first 5 s of large-200v100).
- Not changed: the tracker's fractional powers were already `exp`/`ln` forms (`sig`, the
  tracker's `|ṽ|^(1−α2)`), and perception is 6 distance tests per step.

Second round (2026-12-20), also exact, outputs byte-identical on every bundled scenario:

- **Attackers' nearest-face term**: each attacker's candidate faces and plane distances are
  collected once and read by both passes; the upper bound's closest points are reused by the scan.
- **Attackers' formation term**: each attacker pair once (`u_p(j, i) = −u_p(i, j)` exactly),
  summed in the per-attacker order (bit-equal property test).
- **Potential shape factors** (`stringnet_math::avoidance::PotentialShape`) cached once.
- **Closest-pair metric**: a sweep along x, the order kept between steps (bit-equal property test
  against the double loop, NaN and infinities included).
- **Net contacts**: the union of the attacker paths' boxes is tested before each path box (a face
  box missing the union misses every path).
- **Outputs**: `snapshots.png` drawn into a white RGB buffer and encoded with one fixed filter
  (`Sub`) and fast compression (same pixels; 482 → 507 kB on the default run); the replay page
  streamed to its file; a sample's time rounded once; the page's JSON escaping skips 16-byte blocks
  with nothing to escape (same page, byte for byte).

Third round (2026-12-21, issue 14: the simulation itself), exact, outputs byte-identical
(summary but `wall_time_s`, trajectory, events, net) on default, straight-to-goal, head-on,
large-100v50 and the adversarial split-3 and press (large-200v100 too for the defender term):

- **Attackers' nearest-face term**: the k nearest planes are picked while the candidates are
  collected (one pass fewer; `insert_k_smallest`, property test against a stable sort), most
  candidates rejected by one comparison with the k-th; the face planes and bounding spheres are
  written once per step into two arrays shared by every attacker (the grid reads the spheres
  without a copy). Callgrind `profile_run default` 1.306 → 1.288 G.
- **Attackers' per-attacker scratch**: the k nearest planes, the upper bound's closest points and
  the k nearest faces live in the policy between attackers and only their first k entries are
  reset (k = 1 by default, where 8 were initialised per attacker); the candidates and the
  per-step face arrays are written by index into room made once (no growth check, and none of
  the register spills it forced, per face); the face normal's finiteness test as two
  comparisons (`unit_or_zero`, bit-equal property test against glam's `normalize_or_zero`).
  Callgrind `profile_run default` 1.288 → 1.260 G.
- **Net contacts' face-box cull**: each corner's box over the step is taken once and a face's box
  is the box of its three corners' boxes (the six-position box bit for bit for finite corners,
  property test `grown_face_box_is_the_six_positions_box`); with a non-finite corner the full
  path decides, as it already did for a non-finite attacker (the cull only ever skips it).
  Callgrind `profile_run default` 1.260 → 1.251 G.
- **Attackers' defender term**: once per step the defenders farther along some axis than the
  reach (plus a round-off margin) from the attackers' box are left out (they are at least the
  reach from every attacker in floating point too), so each attacker tests the rest, in id order
  (bit-equal property test against the sum over every defender, defenders a few ulps either side
  of the box's edge and NaN included). The box leaves out attackers at non-finite positions (they
  sense nothing; glam's `min`/`max` would keep a NaN operand). Callgrind `profile_run
  large-200v100 10` 2.956 → 2.612 G (defenders far from the swarm while gathering);
  `profile_run default` 1.251 → 1.257 G (most defenders are within the box there, so the
  selection costs a little more than it saves).
- Tried and not kept (callgrind said no): the sphere scan of `SphereGrid` as parallel arrays
  (its distance tests ran two at a time, but the copy into five arrays cost more than they
  saved); skipping formation pairs beyond the separation range before `avoidance_accel` (the
  extra test cost more than the zero additions it saved). Left as they are: the tracker's
  `exp`/`ln` (already the cheapest exact form), RK4 (≈ 180 instructions per agent-step), and in
  large-200v100 the gathering plan at setup (bottleneck assignment, ≈ 0.9 G of the first 10 s).

Fourth round (2026-12-24, issue 14: the simulation itself), **output-changing** (recorded in
`docs/paper_map.md`, "Simulation speed"):

- **Attackers decide at 10 Hz**: the leader–follower policy is evaluated on every 10th step
  (`[attackers.model] decision_period_s`, default 0.1 s) and its commands are held in between.
  Callgrind `profile_run default` 1.261 → 0.759 G instructions (2683 → 1607 per agent-step; the
  run is 86 steps longer). Outputs of the leader–follower scenarios change (one-line results
  before → after): default herded at 180.65 → 181.51 s, closest approach to P 128.7 → 128.4 m;
  head-on 146.78 → 146.58 s, 243.7 → 244.1 m; from-above 157.78 → 158.13 s, 234.7 → 235.2 m;
  close-start 158.02 → 157.76 s, 120.2 → 120.4 m; all still herded with 0 edge violations,
  0 warnings and 0 net contacts. The other leader–follower scenarios: from-below 196.2 → 196.7 s
  (125.2 → 125.1 m), twelve-vs-four 172.7 → 173.3 s (137.9 → 137.7 m), s-behind-p 216.6 → 217.1 s
  (72.5 → 74.3 m), minimum-team 171.9 → 172.7 s (145.0 → 144.8 m), beyond-sensing 181.6 →
  182.6 s (123.0 → 122.5 m), two-defenders-lost 235.6 → 236.9 s (85.9 → 84.7 m), large-100v50
  262.9 → 243.2 s (197.2 → 192.2 m), large-200v100 318.6 → 309.3 s (246.4 → 246.3 m); all still
  herded, 0 edge violations, 0 warnings, 0 net contacts. `straight-to-goal` and the adversarial
  scenarios (other models, still deciding every step) are byte-identical.

Fourth round, exact (outputs byte-identical to the 10 Hz attackers' on 19 bundled scenarios:
summary but `wall_time_s`, trajectory, events, net; default, straight-to-goal, head-on,
from-above, close-start, from-below, twelve-vs-four, s-behind-p, minimum-team, beyond-sensing,
two-defenders-lost, large-100v50 and the seven adversarial):

- **Defender–defender avoidance**: a sweep along x (the order kept between steps, as the
  closest-pair metric's) finds the pairs within the blending range, applied in ascending
  `(i, j)`: each defender's terms in ascending partner id as in the double loop (the existing
  bit-equal property test). Callgrind `profile_run default` 0.759 → 0.723 G.
- **Net contacts' face-box cull**: outcodes of each corner's box against the paths' union box
  grown by twice the largest face margin; a face whose three corners lie beyond one side is
  rejected by a bit test before its box is built (the existing fast-vs-per-pair property test).
  Callgrind `profile_run default` 0.723 → 0.705 G.
- **Net contacts' culls in the other order**: the face-box cull before the corners' bounding
  sphere, which is built only when a face box meets a path (a swarm inside a closed net is near
  the sphere at every step, so the sphere culled nothing there). Callgrind `profile_run default`
  0.705 → 0.687 G (1456 per agent-step, the bare loop 135); `profile_run straight-to-goal` (no
  model change) 1.336 → 1.293 G over the three exact changes (1.336 G measured at `9e20642`).

Criterion over the fourth round (short measurement, base and after alternated twice in one
session, the bare loop in each run, the machine shared with other work): default, no recording
115 → 69–77 ms (181.51 s simulated: 2370–2640× real time; bare loop 14.3–15.2 ms, so 4.8–5.1×
the bare loop per agent-step); straight-to-goal 155–156 → 151–154 ms. The tables above (one
`performance_table.sh` run on an idle machine, 2026-12-24): default 112.2 → 81.1 ms (1618× →
2239×; bare loop 14.9 ms, 5.4× per agent-step); large-200v100 with every output 10.3 → 3.8 s
(31× → 81×). The 3000× target (≤ 60 ms) is not met.

Fifth round (2026-12-24, issue 14: the simulation itself), exact, outputs byte-identical
(summary but `wall_time_s`, trajectory, events, net) on the 19 bundled scenarios and on 60
episodes of the adversarial battery (`results.csv` but `wall_time_s`):

- **Pair list** (`stringnet_math::pair_list::PairList`): a Verlet neighbour list with a skin of
  5 m (`stringnet_sim::pairwise::PAIR_LIST_SKIN_M`) shared by the defender–defender avoidance
  and the closest-pair metric: the pairs within the blending range plus the skin when built,
  kept until a defender has moved half the skin (less a round-off slack), so it holds every pair
  within range; the avoidance culls and applies them in ascending `(i, j)`, the double loop's
  order (property tests: the culled pairs equal the double loop's along random motions, through
  the sweep and the grid; the avoidance bit-equal to the per-defender sums after moves; the
  closest pair bit-equal to the sweep's). It replaces an insertion sort and a sweep along x,
  twice per step; the list is rebuilt every 25 steps or more. The grid's switch-over (150
  defenders) moved with it to `pair_list::GRID_ABOVE_POINTS`. Callgrind `profile_run default`
  0.686 → 0.627 G.
- **Net clearance** (`stringnet_sim::net_clearance::NetClearance`): after a contact-free step,
  the exact distance from the attackers to the attached faces; while every attacker and every
  face corner has moved less than half of it since (less a margin ten times the face-box
  cull's), no path can reach a face and the step skips every contact test. Tried every 4 steps,
  the wait doubling up to 64 while certificates do not last; with none the full test runs, so
  it is scratch, not state. Callgrind `profile_run default` 0.627 → 0.599 G.
- **Enclosing before the morph** reads the stored hemisphere (the morph at s = ½, computed by
  the same function; the test now asserts it bit for bit) instead of 20 sines and cosines per
  step. Callgrind `profile_run default` 0.599 → 0.596 G.
- **Condition 1 and the run's extremes**: each team's longest attached edge first, and the edges
  one by one only when one is at the limit or was flagged; the largest speeds and inputs and the
  closest approach to `P` as one square root of the extreme squared norm (square roots and
  subtracting `ρ_P` are monotone, so the extreme of the roots is the same bits). Callgrind
  `profile_run default` 0.596 → 0.588 G.
- Over the round: `profile_run default` 0.686 → 0.588 G (1456 → 1245 instructions per
  agent-step; the bare loop 135), `straight-to-goal` 1.291 → 1.220 G, `large-200v100` first 10 s
  1.798 → 1.430 G (the last two before the Condition 1 change).
- Tried and not kept: the tracker's two powers without libm (`ln` by the atanh series and `exp`
  by Taylor, Estrin's scheme, no tables, within 2e-15 of libm): 0.599 → 0.626 G, more, since the
  build targets baseline x86-64 (no FMA instructions, and `f64::round` is a call), where glibc
  picks its FMA code at run time; fat LTO with one codegen unit: 0.599 → 0.588 G and 3–6 %
  faster on the whole process, but a much longer release build (the CLI's Arrow and Parquet
  dependencies) for every user and CI; one codegen unit alone: more instructions (0.610 G) and
  slower; thin LTO: no change; `#[inline(always)]` on the agent step: 0.627 → 0.629 G.
NOTES
} >"$work/performance.md"
mv "$work/performance.md" "$out_md"
echo "wrote $out_md"
