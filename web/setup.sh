#!/usr/bin/env bash
# Installs what web/build.sh needs, once per machine: the wasm32 target, wasm-bindgen-cli at the
# lock's wasm-bindgen version (built with --locked into a cache folder that build.sh puts on its
# PATH: $EMPOWERNAV_TOOLS, default ~/.cache/empowernav-tools). CI (.ci/run) and the GitHub Pages
# workflow both run it.
set -euo pipefail
cd "$(dirname "$0")/.."
tools=${EMPOWERNAV_TOOLS:-$HOME/.cache/empowernav-tools}
export PATH="$tools/bin:$PATH"
rustup target add wasm32-unknown-unknown >/dev/null
want=$(web/build.sh --wasm-bindgen-version)
if [[ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$want" ]]; then
  # Its own target folder: the tool's dependencies never invalidate the project's builds.
  # --locked first (the tool's own tested lock); a registry without one of its pinned versions
  # (seen here: webpki-roots 1.0.11) gets the newest compatible ones instead.
  install() { CARGO_TARGET_DIR="$tools/target" cargo install --root "$tools" wasm-bindgen-cli --version "$want" "$@"; }
  install --locked || { echo "web/setup.sh: retrying without --locked" >&2; install; }
  rm -rf "$tools/target"
fi
echo "wasm-bindgen $(wasm-bindgen --version | awk '{print $2}') in $(dirname "$(command -v wasm-bindgen)")"
