#!/usr/bin/env bash
# Builds the visualiser for the browser into web/dist/, a folder any static host serves as is:
# index.html, the module (empowernav_web_bg.wasm, inference and rendering only) and its JS glue,
# with the module also precompressed (.wasm.gz, gzip -9; .wasm.br, brotli -q 11) for hosts that
# serve such files as they are (web/serve.py does: brotli where the browser accepts it). The
# shipped models and the font lie beside the module under data/ (index.html fetches them in
# parallel with it; `store::page` checks each against a digest compiled in), precompressed too.
# Prints the module's three sizes, the data's, and the page's totals.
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
# WebAssembly SIMD (128-bit), which every current browser runs (Chrome and Edge 91, Firefox 89,
# Safari 16.4): the estimator's and the policies' matrix products, egui's glyph rasteriser and
# memchr use it (Cargo.toml, the wasm32 `burn` line).
flags+=(-C target-feature=+simd128)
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
# The data beside the module: every shipped model the code names (`shipped_model!("DIR",
# "WEIGHTS")` in src/ is the one list: its config.toml and weights) and the font (egui's Ubuntu
# Light without its hinting: assets/fonts/, made by web/font.sh), where store::page looks for them.
data=$staging/data
mkdir -p "$data/fonts"
install -m 644 assets/fonts/Ubuntu-Light-derivative-EmpowerNav.ttf "$data/fonts/"
models=$(grep -rhoE 'shipped_model!\("[a-z0-9_-]+", "[A-Za-z0-9_.-]+"\)' src/ | sort -u | sed -E 's/.*\("([^"]+)", "([^"]+)"\)/\1 \2/')
[[ -n "$models" ]] || { echo "web/build.sh: no shipped_model! found in src/" >&2; exit 1; }
while read -r dir weights; do
  mkdir -p "$data/models/$dir"
  cp "assets/models/$dir/config.toml" "assets/models/$dir/$weights" "$data/models/$dir/"
done <<< "$models"
# [[path, bytes, on demand], ...] for the page's fetches and its progress bar. The policies'
# models (those named by `shipped_model!` under src/policy/) are fetched only when a view needs
# them; the estimator's and the font are fetched at start.
files=$(cd "$data" && find . -type f | sed 's|^\./||' | sort)
policy_dirs=" $(grep -rhoE 'shipped_model!\("[a-z0-9_-]+"' src/policy/ | sed -E 's/.*\("//; s/"$//' | sort -u | tr '\n' ' ')"
on_demand() { local dir=${1#models/}; dir=${dir%%/*}; [[ "$1" == models/* && "$policy_dirs" == *" $dir "* ]] && echo true || echo false; }
listing=$(cd "$data" && for f in $files; do printf '["%s",%s,%s],' "$f" "$(stat -c %s "$f")" "$(on_demand "$f")"; done)
listing="[${listing%,}]"
sed -e "s/__MODULE_BYTES__/$(size "$module")/" -e "s|__DATA_FILES__|$listing|" web/index.html > "$staging/index.html"
for f in "$module" $(for f in $files; do echo "$data/$f"; done); do
  gzip -9 -n -c "$f" > "$f.gz"
  brotli -q 11 -c "$f" > "$f.br"
done
rm -rf web/dist
mv "$staging" web/dist
# The font's licence goes wherever the font does (it is not one of the page's fetches).
install -m 644 assets/fonts/Ubuntu-Light-derivative-EmpowerNav.LICENSE web/dist/data/fonts/
out=web/dist/empowernav_web_bg.wasm
mib() { awk -v b="$1" 'BEGIN { printf "%.2f MiB", b / 1048576 }'; }
for f in "$out" "$out.gz" "$out.br"; do echo "$f: $(size "$f") bytes ($(mib "$(size "$f")"))"; done
# The data fetched at start, and with the module what a first visit downloads before its first
# frame (index.html and the JS glue are a few KB more); then the policies' models, fetched when a
# view needs them.
total() { local sum=0 f; for f in "$@"; do sum=$((sum + $(size "$f"))); done; echo "$sum"; }
start=() later=()
for f in $files; do
  if [[ $(on_demand "$f") == true ]]; then later+=("web/dist/data/$f"); else start+=("web/dist/data/$f"); fi
done
for kind in "" .gz .br; do
  d=$(total $(for f in "${start[@]}"; do echo "$f$kind"; done))
  l=$(total $(for f in "${later[@]}"; do echo "$f$kind"; done))
  echo "web/dist/data/ at start (${#start[@]} files${kind:+, $kind}): $d bytes ($(mib "$d")); with the module: $((d + $(size "$out$kind"))) bytes ($(mib $((d + $(size "$out$kind"))))); on demand (${#later[@]} files): $l bytes ($(mib "$l"))"
done
