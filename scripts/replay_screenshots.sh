#!/usr/bin/env bash
# Screenshots of the default run's replay page at three moments (gathering, closed net, end) into
# docs/img/, taken with headless Chromium the way the browser test loads the page
# (crates/stringnet_cli/tests/replay.rs). Also prints the page's size and load time for the
# default run and for every bundled scenario. Usage: scripts/replay_screenshots.sh [stringnet binary]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/stringnet}
browser=${CHROMIUM:-chromium}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
headless() { # url mode...
  local url=$1; shift
  "$browser" --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run \
    --hide-scrollbars --window-size=900,560 --user-data-dir="$tmp/profile" \
    --virtual-time-budget=3000 "$@" "$url" 2>/dev/null
}
"$bin" run default --out "$tmp/default" >/dev/null
closed=$(python3 -c "import json,sys; n=[x for x in json.load(open(sys.argv[1])) if x['state']=='closed'][0]; print(round(n['t_from']+0.25*(n['t_to']-n['t_from']),1))" "$tmp/default/net.json")
mkdir -p docs/img
for moment in "gathering:t=25" "closed:t=$closed" "end:t=end"; do
  name=${moment%%:*}
  headless "file://$tmp/default/replay.html#${moment#*:}" --screenshot="$tmp/$name.png" >/dev/null
  cp "$tmp/$name.png" "docs/img/replay_$name.png"
  echo "docs/img/replay_$name.png (${moment#*:})"
done
for scenario in $(basename -s .toml scenarios/*.toml); do
  [ -d "$tmp/$scenario" ] || "$bin" run "$scenario" --out "$tmp/$scenario" >/dev/null
  start=$(date +%s.%N)
  dom=$(headless "file://$tmp/$scenario/replay.html#t=end" --dump-dom)
  end=$(date +%s.%N)
  load_ms=$(grep -o 'data-load-ms="[0-9]*"' <<<"$dom" | grep -o '[0-9]*')
  errors=$(grep -o 'data-errors="[0-9]*"' <<<"$dom" | grep -o '[0-9]*')
  printf '%s: replay.html %.2f MB, page ready after %s ms (script errors: %s), headless chromium wall %.1f s\n' \
    "$scenario" "$(echo "$(stat -c %s "$tmp/$scenario/replay.html") / 1000000" | bc -l)" "$load_ms" "$errors" \
    "$(echo "$end - $start" | bc -l)"
done
