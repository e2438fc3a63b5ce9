#!/usr/bin/env bash
# The browser test: build web/dist/ (web/build.sh), serve it as static hosts do (web/serve.py:
# brotli or gzip, application/wasm) on free ports, and load it in headless Chromium (browser.mjs): time to
# the first frame at 20 Mbit/s, screenshots at 1280 x 800, 1024 x 768 and a 390 x 844 phone
# (into $EMPOWERNAV_SCREENSHOTS, else a folder under the target folder: docs/screenshots.sh sets it
# to docs/), touch gestures, a clean console.
#
#   web/test/run.sh [--wasm-opt]   (the option goes to web/build.sh: the module optimised by
#                                   wasm-opt, tested the same way)
set -euo pipefail
cd "$(dirname "$0")"
case "${1:-}" in
  "" | --wasm-opt | --no-wasm-opt) ;;
  *) echo "web/test/run.sh: unknown option $1: allowed --wasm-opt, --no-wasm-opt" >&2; exit 2 ;;
esac
../build.sh "$@"
[[ -d node_modules/playwright-core && -d node_modules/pngjs ]] || npm ci --no-audit --no-fund
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# Two hosts of the same folder: one as Cloudflare Pages or Netlify (brotli where accepted), one as
# GitHub Pages (gzip only); the test times the first frame from each.
port=${PORT:-$(free_port)}
gzip_port=$(free_port)
log=$(mktemp -t empowernav-http.XXXXXX.log)
python3 ../serve.py ../dist "$port" > "$log" 2>&1 &
server=$!
python3 ../serve.py ../dist "$gzip_port" --gzip-only >> "$log" 2>&1 &
gzip_server=$!
trap 'kill "$server" "$gzip_server" 2>/dev/null || true; rm -f "$log"' EXIT
for p in "$port" "$gzip_port"; do
  for _ in $(seq 50); do
    python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$p/index.html')" 2>/dev/null && break
    kill -0 "$server" 2>/dev/null && kill -0 "$gzip_server" 2>/dev/null || {
      echo "the web servers did not start on ports $port and $gzip_port" >&2; cat "$log" >&2; exit 1; }
    sleep 0.2
  done
done
shots=${EMPOWERNAV_SCREENSHOTS:-${CARGO_TARGET_DIR:-../../target}/screenshots}
[[ "$shots" = /* ]] || shots="$(cd ../.. && pwd)/$shots"
mkdir -p "$shots"
GZIP_URL="http://127.0.0.1:$gzip_port/index.html" node browser.mjs "http://127.0.0.1:$port/index.html" "$shots"
