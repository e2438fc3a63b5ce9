#!/usr/bin/env bash
# Refreshes the README's pictures in docs/: the desktop app's screenshots (under Xvfb) and the
# browser's (headless Chromium), taken by their tests, which otherwise write them under the target
# folder. Needs what .ci/run installs (xvfb, mesa-vulkan-drivers, chromium, web/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export EMPOWERNAV_SCREENSHOTS="$PWD/docs"
cargo test --test gui_desktop
web/test/run.sh
