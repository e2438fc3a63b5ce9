#!/usr/bin/env bash
# Builds the visualiser for the browser into web/pkg/ (release, sized for download: opt-level s,
# LTO). Needs the wasm32 target and wasm-bindgen-cli at the lock's wasm-bindgen version:
#   rustup target add wasm32-unknown-unknown
#   cargo install wasm-bindgen-cli --version "$(web/build.sh --wasm-bindgen-version)"
set -euo pipefail
cd "$(dirname "$0")/.."
want=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' Cargo.lock)
if [[ "${1:-}" == "--wasm-bindgen-version" ]]; then echo "$want"; exit 0; fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [[ "$have" != "$want" ]]; then
  echo "wasm-bindgen-cli $want is needed (found: ${have:-none}): cargo install wasm-bindgen-cli --version $want" >&2
  exit 2
fi
target_dir=${CARGO_TARGET_DIR:-target}
cargo build --profile web-release --target wasm32-unknown-unknown --features web --bin empowernav-web
wasm=$target_dir/wasm32-unknown-unknown/web-release/empowernav-web.wasm
rm -rf web/pkg
wasm-bindgen --target web --no-typescript --out-dir web/pkg --out-name empowernav_web "$wasm"
bytes=$(stat -c %s web/pkg/empowernav_web_bg.wasm)
echo "web/pkg/empowernav_web_bg.wasm: $bytes bytes ($((bytes / 1048576)) MiB)"
