#!/usr/bin/env bash
# Does wasm-opt make the first frame sooner? Builds web/dist/ both ways (web/build.sh with and
# without wasm-opt), serves each (web/serve.py: brotli, and gzip-only as GitHub Pages) and times
# the first frame of the four alternately in one run (first-frame.mjs, ROUNDS loads each, default 3).
#
#   web/test/first-frame.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")"
rounds=${1:-3}
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "web/test/first-frame.sh: ROUNDS must be a whole number >= 1, not '$rounds'" >&2; exit 2; }
[[ -d node_modules/playwright-core ]] || npm ci --no-audit --no-fund
work=$(mktemp -d -t empowernav-first-frame.XXXXXX)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; rm -rf "$work"' EXIT
../build.sh --no-wasm-opt && cp -r ../dist "$work/plain"
../build.sh --wasm-opt && cp -r ../dist "$work/wasm-opt"
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
sides=()
for build in plain wasm-opt; do
  for host in br gzip-only; do
    port=$(free_port)
    if [[ $host == br ]]; then python3 ../serve.py "$work/$build" "$port" > /dev/null 2>&1 &
    else python3 ../serve.py "$work/$build" "$port" --gzip-only > /dev/null 2>&1 & fi
    pids+=($!)
    for _ in $(seq 50); do
      python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/index.html')" 2>/dev/null && break
      sleep 0.2
    done
    sides+=("$build ($host, $(stat -c %s "$work/$build/empowernav_web_bg.wasm") bytes raw)=http://127.0.0.1:$port/index.html")
  done
done
node first-frame.mjs "$rounds" "${sides[@]}"
