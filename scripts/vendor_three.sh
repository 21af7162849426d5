#!/usr/bin/env bash
# Vendors three.js for the offline replay page (crates/stringnet_cli/src/replay/): packs the pinned
# npm `three` release, bundles its WebGL build with the OrbitControls addon into one minified
# script that defines the global `THREE` (three ships ES modules only, and a page opened from
# file:// with every script inline cannot import), and copies the licence and version beside it.
# Run once per three upgrade; the output is committed and embedded at build time.
set -euo pipefail
THREE_VERSION=0.187.0
ESBUILD_VERSION=0.28.2
cd "$(dirname "$0")/.."
out=crates/stringnet_cli/assets/three
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(
  cd "$tmp"
  npm init -y >/dev/null
  npm install --no-audit --no-fund --silent "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
  cat > entry.js <<'JS'
export * from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
JS
  npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
    --legal-comments=inline --target=es2020 --outfile=three.min.js --log-level=warning
)
mkdir -p "$out"
cp "$tmp/three.min.js" "$out/three.min.js"
cp "$tmp/node_modules/three/LICENSE" "$out/LICENSE"
printf 'three %s (npm), WebGL build + examples/jsm/controls/OrbitControls.js, bundled by esbuild %s as an IIFE defining THREE\n' \
  "$THREE_VERSION" "$ESBUILD_VERSION" > "$out/VERSION"
echo "wrote $out/three.min.js ($(wc -c < "$out/three.min.js") bytes)"
