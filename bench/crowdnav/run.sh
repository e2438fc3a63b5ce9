#!/usr/bin/env bash
# CrowdNav's own simulator against the empowernav Gymnasium envs, measured side by side on this
# machine: the ratio python/bench.py does not print, because it needs the other side measured in the
# same run (README, "Python package").
#
#   CROWDNAV_DIR=... RVO2_DIR=... bench/crowdnav/run.sh [--seconds S] [--rounds R]
#
# CROWDNAV_DIR: a checkout of https://github.com/vita-epfl/CrowdNav; RVO2_DIR: a checkout of
# https://github.com/sybrenstuvel/Python-RVO2 (neither is on a package registry). Both are copied,
# never written to. In one virtual environment ($BENCH_VENV, default ~/.cache/empowernav-crowdnav-venv)
# it builds RVO2 twice: as its setup.py builds it (cmake with no build type: no -O flag) and at -O3;
# installs CrowdNav's simulator (crowd_sim) and this checkout's Python package (a release build);
# then bench/crowdnav/compare.py runs the sides alternately and prints the table with the commits.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
: "${CROWDNAV_DIR:?set CROWDNAV_DIR to a checkout of https://github.com/vita-epfl/CrowdNav}"
: "${RVO2_DIR:?set RVO2_DIR to a checkout of https://github.com/sybrenstuvel/Python-RVO2}"
[ -f "$CROWDNAV_DIR/crowd_sim/envs/crowd_sim.py" ] || { echo "CROWDNAV_DIR=$CROWDNAV_DIR holds no crowd_sim/envs/crowd_sim.py" >&2; exit 2; }
[ -f "$RVO2_DIR/src/rvo2.pyx" ] || { echo "RVO2_DIR=$RVO2_DIR holds no src/rvo2.pyx" >&2; exit 2; }
venv=${BENCH_VENV:-$HOME/.cache/empowernav-crowdnav-venv}
work=$venv/builds
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
py=$venv/bin/python
# Python-RVO2 pins Cython 0.21 (2014, no Python 3.11 wheel); 0.29 is the last series its .pyx
# compiles with unchanged. CMake 4 refuses its cmake_minimum_required(2.8). gym: crowd_sim
# subclasses gym.Env.
"$py" -m pip install -q "Cython<3" "cmake<4" numpy "gym==0.26.2" matplotlib
mkdir -p "$work"

# RVO2 in a copy of the checkout, with extra C++ flags ("" = as its setup.py builds it).
build_rvo2() {
  local name=$1 flags=$2 dir=$work/rvo2-$1
  rm -rf "$dir" && cp -r "$RVO2_DIR" "$dir" && rm -rf "$dir/build" "$dir/.git"
  mkdir -p "$dir/build/RVO2"
  (cd "$dir/build/RVO2" && "$venv/bin/cmake" ../.. "-DCMAKE_CXX_FLAGS=-fPIC $flags" >/dev/null && "$venv/bin/cmake" --build . >/dev/null)
  (cd "$dir" && PATH="$venv/bin:$PATH" CFLAGS="$flags" "$py" setup.py -q build_ext --build-lib "$work/lib-$name" >/dev/null)
  echo "built RVO2 ($name: C++ flags '-fPIC $flags') into $work/lib-$name"
}
build_rvo2 setup-py ""
build_rvo2 O3 "-O3"

# CrowdNav's simulator only (crowd_sim; crowd_nav's training code needs torch and is not timed).
rm -rf "$work/crowdnav" && mkdir -p "$work/crowdnav" && cp -r "$CROWDNAV_DIR/crowd_sim" "$work/crowdnav/"
cp "$CROWDNAV_DIR/crowd_nav/configs/env.config" "$work/crowdnav/env.config"

# This checkout's Python package, built as users get it (release).
"$py" -m pip install -q "$root/python"

commit() { git -C "$1" rev-parse HEAD 2>/dev/null || echo "not a git checkout"; }
exec "$py" "$here/compare.py" --crowdnav "$work/crowdnav" \
  --rvo2 "setup.py build (no -O)=$work/lib-setup-py" --rvo2 "RVO2 at -O3=$work/lib-O3" \
  --commits "CrowdNav $(commit "$CROWDNAV_DIR"), Python-RVO2 $(commit "$RVO2_DIR"), empowernav $(commit "$root")" "$@"
