#!/usr/bin/env bash
# The browser test: build web/pkg, serve it on 127.0.0.1 (a free port), load it in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")"
../build.sh
[[ -d node_modules/playwright-core && -d node_modules/pngjs ]] || npm ci --no-audit --no-fund
port=${PORT:-$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}
python3 -m http.server "$port" --bind 127.0.0.1 --directory .. > /tmp/empowernav-http.log 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/index.html')" 2>/dev/null && break
  kill -0 "$server" 2>/dev/null || { echo "the web server did not start on port $port" >&2; exit 1; }
  sleep 0.2
done
mkdir -p ../../docs
node browser.mjs "http://127.0.0.1:$port/index.html" "${SCREENSHOT:-../../docs/screenshot-browser.png}"
