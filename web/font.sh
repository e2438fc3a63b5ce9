#!/usr/bin/env bash
# Writes assets/fonts/Ubuntu-Light-derivative-EmpowerNav.ttf, the font all text is drawn in, from
# the epaint_default_fonts crate's Ubuntu-Light.ttf (the version Cargo.lock names), with
# web/unhint_font.py and fontTools pinned by version and digest (in a virtual environment under
# $EMPOWERNAV_TOOLS, default ~/.cache/empowernav-tools). `--check` writes it to a temporary file
# and says whether it equals the committed one. Neither the build nor the tests run this: they use
# the committed file, and a test checks it draws every glyph as the crate's font does.
set -euo pipefail
cd "$(dirname "$0")/.."
committed=assets/fonts/Ubuntu-Light-derivative-EmpowerNav.ttf
check=false
case "${1:-}" in
  --check) check=true ;;
  "") ;;
  *) echo "web/font.sh: unknown option $1: allowed --check" >&2; exit 2 ;;
esac
tools=${EMPOWERNAV_TOOLS:-$HOME/.cache/empowernav-tools}
wheel="fonttools==4.69.1 --hash=sha256:20e9dfac71694d9eeae48bb53c877bdf43b914794d69a769940728a1929cc835"
venv=$tools/fonttools-venv
if ! [ -f "$venv/.installed" ] || [ "$(cat "$venv/.installed")" != "$wheel" ]; then
  rm -rf "$venv"
  python3 -m venv "$venv"
  echo "$wheel" > "$venv/requirements.txt"
  # The pure-Python wheel (no compiled speedups): the same on every machine.
  "$venv/bin/pip" install -q --no-deps --only-binary=:all: --require-hashes -r "$venv/requirements.txt"
  echo "$wheel" > "$venv/.installed"
fi
source=$(cargo metadata --format-version 1 --locked | python3 -c '
import json, os, sys
pkgs = [p for p in json.load(sys.stdin)["packages"] if p["name"] == "epaint_default_fonts"]
print(os.path.join(os.path.dirname(pkgs[0]["manifest_path"]), "fonts", "Ubuntu-Light.ttf") if len(pkgs) == 1 else "")')
[[ -f "$source" ]] || { echo "web/font.sh: egui's font was not found in the epaint_default_fonts crate (${source:-no single such package})" >&2; exit 1; }
if $check; then
  out=$(mktemp)
  trap 'rm -f "$out"' EXIT
  "$venv/bin/python" web/unhint_font.py "$source" "$out"
  if cmp -s "$out" "$committed"; then echo "$committed is web/unhint_font.py's output"; else
    echo "$committed differs from web/unhint_font.py's output ($(sha256sum < "$out" | cut -c1-16)...)" >&2; exit 1; fi
else
  "$venv/bin/python" web/unhint_font.py "$source" "$committed"
  echo "wrote $committed ($(stat -c %s "$committed") bytes, SHA-256 $(sha256sum < "$committed" | cut -d' ' -f1))"
fi
