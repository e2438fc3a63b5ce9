#!/usr/bin/env bash
# Builds the visualiser for the browser into web/dist/, a folder any static host serves as is:
# index.html, the module (empowernav_web_bg.wasm, inference and rendering only) and its JS glue,
# with the module also precompressed (.wasm.gz, gzip -9; .wasm.br, brotli -q 11) for hosts that
# serve such files as they are (web/serve.py does: brotli where the browser accepts it). The
# shipped models are compiled into the module. Prints the module's three sizes.
#
# Needs the wasm32 target and wasm-bindgen-cli at the lock's wasm-bindgen version (web/setup.sh
# installs them, and Binaryen). `--wasm-opt` also optimises the module for size (web/wasm_opt.py:
# wasm-opt -Oz through Binaryen 116's library, cached by the input's digest). It is not the default
# because it does not bring the first frame sooner: 12 % less code, the same bytes transferred, and
# first frames of 3.81 s against 3.77 s (brotli) and 4.41 s against 4.21 s (gzip), medians of 6
# alternating loads each at 20 Mbit/s (web/test/first-frame.sh, 2026-12-23; README, "In the browser").
set -euo pipefail
cd "$(dirname "$0")/.."
want=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' Cargo.lock)
if [[ "${1:-}" == "--wasm-bindgen-version" ]]; then echo "$want"; exit 0; fi
# --compile-only: the cargo build alone (CI starts it early, in the background; a later plain run
# finds it done and packs web/dist/).
compile_only=false wasm_opt=false
case "${1:-}" in
  --compile-only) compile_only=true ;;
  --wasm-opt) wasm_opt=true ;;
  --no-wasm-opt | "") ;;
  *) echo "web/build.sh: unknown option $1: allowed --compile-only, --wasm-opt, --no-wasm-opt, --wasm-bindgen-version" >&2; exit 2 ;;
esac
tools=${EMPOWERNAV_TOOLS:-$HOME/.cache/empowernav-tools}
export PATH="$tools/bin:$PATH"
binaryen_python=$tools/binaryen-venv/bin/python
if $wasm_opt && ! $compile_only && ! [ -x "$binaryen_python" ]; then
  echo "Binaryen is needed for --wasm-opt: run web/setup.sh" >&2
  exit 2
fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [[ "$have" != "$want" ]]; then
  echo "wasm-bindgen-cli $want is needed (found: ${have:-none}): run web/setup.sh" >&2
  exit 2
fi
rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown || {
  echo "the wasm32 target is needed: run web/setup.sh (or rustup target add wasm32-unknown-unknown)" >&2
  exit 2
}

# Log lines and panics name source files: strip this machine's registry path from them, so a
# visitor's console shows crate-relative paths only. This checkout's own files are named relative to
# it already (cargo passes a workspace's paths relative), and a flag naming the checkout would
# differ with every clone and rebuild every dependency (the browser test checks no path leaks).
registry="${CARGO_HOME:-$HOME/.cargo}/registry/src"
flags=()
for index in "$registry"/*/; do
  [[ -d "$index" ]] && flags+=(--remap-path-prefix "${index%/}=crates")
done
export RUSTFLAGS="${RUSTFLAGS:-} ${flags[*]}"

target_dir=${CARGO_TARGET_DIR:-target}
cargo build --profile web-release --target wasm32-unknown-unknown --features web --bin empowernav-web
wasm=$target_dir/wasm32-unknown-unknown/web-release/empowernav-web.wasm
if $compile_only; then echo "built $wasm ($(stat -c %s "$wasm") bytes)"; exit 0; fi
command -v brotli >/dev/null || { echo "brotli is needed for the .wasm.br file: apt install brotli" >&2; exit 2; }

staging=web/.dist-staging
rm -rf "$staging"
mkdir -p "$staging"
wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
  --out-dir "$staging" --out-name empowernav_web "$wasm"
module=$staging/empowernav_web_bg.wasm
if $wasm_opt; then "$binaryen_python" web/wasm_opt.py --features-from "$wasm" "$module"; fi
size() { stat -c %s "$1"; }
sed "s/__MODULE_BYTES__/$(size "$module")/" web/index.html > "$staging/index.html"
gzip -9 -n -c "$module" > "$module.gz"
brotli -q 11 -c "$module" > "$module.br"
rm -rf web/dist
mv "$staging" web/dist
out=web/dist/empowernav_web_bg.wasm
mib() { awk -v b="$1" 'BEGIN { printf "%.2f MiB", b / 1048576 }'; }
for f in "$out" "$out.gz" "$out.br"; do echo "$f: $(size "$f") bytes ($(mib "$(size "$f")"))"; done
