#!/usr/bin/env bash
# A single-node Slurm on this machine: installs slurm-wlm and munge when missing, starts munged,
# slurmctld and slurmd on localhost with a generated minimal slurm.conf in a temp dir, submits
# examples/slurm/ (a 4-task array sweep plus the merge that depends on it), waits, and checks that
# the merged table equals a local unsharded sweep (byte for byte except the wall-time column).
# The daemons are stopped by their PIDs on exit. Usage: scripts/slurm_local_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge
fi

if [[ -n "${STRINGNET:-}" ]]; then
  bin=$STRINGNET
else
  cargo build --release -q -p stringnet_cli
  bin="${CARGO_TARGET_DIR:-$repo/target}/release/stringnet"
fi

tmp=$(mktemp -d /tmp/slurm-check.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT

# munge with its own key and socket (root needs --force).
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 600 "$tmp/munge.key"
mkdir -p "$tmp/munge"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge/socket" \
  --pid-file="$tmp/munge/pid" --log-file="$tmp/munge/log" --seed-file="$tmp/munge/seed" >"$tmp/munged.out" 2>&1 &
pids+=($!)

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<EOF
ClusterName=check
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
EOF
export SLURM_CONF="$tmp/slurm.conf"
for _ in $(seq 50); do [[ -S "$tmp/munge/socket" ]] && break; sleep 0.1; done
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
for i in $(seq 100); do
  if sinfo -h -o %t 2>/dev/null | grep -q -E '^(idle|mix|alloc)'; then break; fi
  [[ $i == 100 ]] && { echo "slurm_local_check: the node never became idle" >&2; cat "$tmp"/*.log >&2; exit 1; }
  sleep 0.2
done

# A short scenario: the default one cut to 30 s (every episode takes a few milliseconds of steps).
sed 's/^t_max_s = 600.0/t_max_s = 30.0/' scenarios/default.toml >"$tmp/short.toml"
grep -q '^t_max_s = 30.0' "$tmp/short.toml"
out="$tmp/out"
STRINGNET="$bin" examples/slurm/submit.sh "$tmp/short.toml" 12 7 4 "$out" >"$tmp/submit.log"
for i in $(seq 600); do
  [[ -z "$(squeue -h 2>/dev/null)" && -f "$out/merged/results.csv" ]] && break
  [[ $i == 600 ]] && { echo "slurm_local_check: jobs did not finish" >&2; squeue >&2; cat "$out"/*.out "$tmp"/*.log >&2; exit 1; }
  sleep 0.2
done
sleep 0.5
[[ -f "$out/merged/results.csv" ]] || { echo "slurm_local_check: no merged table" >&2; cat "$out"/*.out >&2; exit 1; }

"$bin" sweep "$tmp/short.toml" --episodes 12 --seed 7 --out "$tmp/local" >/dev/null
strip_wall() { awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i ~ /wall/) w[i]=1} {s=""; for(i=1;i<=NF;i++) if(!(i in w)) s=s $i ","; print s}' "$1"; }
if ! diff <(strip_wall "$tmp/local/results.csv") <(strip_wall "$out/merged/results.csv") >/dev/null; then
  echo "slurm_local_check: the merged table differs from the local sweep" >&2
  diff <(strip_wall "$tmp/local/results.csv") <(strip_wall "$out/merged/results.csv") | head >&2
  exit 1
fi
cmp "$tmp/local/summary.json" "$out/merged/summary.json"
echo "slurm_local_check: 4-task array + merge on local Slurm == unsharded sweep ($(($(wc -l <"$out/merged/results.csv") - 1)) episodes)"
