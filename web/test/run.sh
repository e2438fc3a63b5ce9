#!/usr/bin/env bash
# The browser test: build web/pkg, serve it on 127.0.0.1, load it in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")"
../build.sh
[[ -d node_modules/playwright-core && -d node_modules/pngjs ]] || npm install --no-audit --no-fund
port=${PORT:-8765}
python3 -m http.server "$port" --bind 127.0.0.1 --directory .. > /tmp/empowernav-http.log 2>&1 &
server=$!
trap 'kill $server' EXIT
sleep 1
mkdir -p ../../docs
node browser.mjs "http://127.0.0.1:$port/index.html" "${SCREENSHOT:-../../docs/screenshot-browser.png}"
