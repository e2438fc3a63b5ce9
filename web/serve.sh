#!/usr/bin/env bash
# Builds the browser app into web/dist/ (web/build.sh) and serves it on http://127.0.0.1:${PORT:-8080}/
# the way a static host does (gzip, application/wasm). Any static host serves web/dist/ as is.
set -euo pipefail
cd "$(dirname "$0")"
./build.sh
echo "open http://127.0.0.1:${PORT:-8080}/"
exec python3 serve.py dist "${PORT:-8080}"
