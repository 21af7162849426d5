# Sourced by soak.sh, sweep_reports.sh and sweep_speed.sh (with `repo` set to the repository root):
# installs GNU `time` if missing and sets `bin` to the stringnet binary ($STRINGNET, or a release
# build of stringnet_cli).
if [[ ! -x /usr/bin/time ]]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y time
fi
if [[ -n "${STRINGNET:-}" ]]; then
  bin=$STRINGNET
else
  cargo build --release -q -p stringnet_cli
  bin="${CARGO_TARGET_DIR:-$repo/target}/release/stringnet"
fi
