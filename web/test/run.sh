#!/usr/bin/env bash
# The browser test: build web/dist/ (web/build.sh), serve it as a static host does (web/serve.py:
# gzip, application/wasm) on a free port, and load it in headless Chromium (browser.mjs): time to
# the first frame at 20 Mbit/s, screenshots at 1280 x 800, 1024 x 768 and a 390 x 844 phone
# (into $EMPOWERNAV_SCREENSHOTS, else a folder under the target folder: docs/screenshots.sh sets it
# to docs/), touch gestures, a clean console.
set -euo pipefail
cd "$(dirname "$0")"
../build.sh
[[ -d node_modules/playwright-core && -d node_modules/pngjs ]] || npm ci --no-audit --no-fund
port=${PORT:-$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}
log=$(mktemp -t empowernav-http.XXXXXX.log)
python3 ../serve.py ../dist "$port" > "$log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true; rm -f "$log"' EXIT
for _ in $(seq 50); do
  python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/index.html')" 2>/dev/null && break
  kill -0 "$server" 2>/dev/null || { echo "the web server did not start on port $port" >&2; cat "$log" >&2; exit 1; }
  sleep 0.2
done
shots=${EMPOWERNAV_SCREENSHOTS:-${CARGO_TARGET_DIR:-../../target}/screenshots}
[[ "$shots" = /* ]] || shots="$(cd ../.. && pwd)/$shots"
mkdir -p "$shots"
node browser.mjs "http://127.0.0.1:$port/index.html" "$shots"
