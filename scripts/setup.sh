#!/usr/bin/env bash
# Installs everything iCutter needs on Debian 12, builds it (Release) and runs the demo.
# Usage: scripts/setup.sh [build-dir]     (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}

PACKAGES=(
  cmake ninja-build g++ ccache pkg-config   # build tools
  libeigen3-dev                            # dense and sparse matrices
  libsuitesparse-dev libopenblas-dev libmetis-dev  # CHOLMOD sparse Cholesky over OpenBLAS, METIS ordering
  libembree-dev                            # ray casting strokes onto the mesh
  libcgal-dev                              # mesh readers (OBJ, OFF, PLY, STL) as polygon soups
  libboost-dev                             # Boost.Graph's max-flow (the refined cut); Boost.Beast, the HTTP server of `icutter serve`
  libtbb-dev                               # parallel precomputation
  nlohmann-json3-dev                       # cut files and result JSON
  libcli11-dev libfmt-dev                  # command line and output formatting
  libpng-dev                               # images in the evaluation report
  nodejs chromium                          # three.js for the web UI (npm, at build time); browser tests
  libgtest-dev libgmock-dev                # tests
  clang libclang-rt-14-dev                 # fuzzing with libFuzzer (scripts/fuzz.sh)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js (embedded into the icutter binary at build time) and playwright-core for the
# browser tests, at the versions of web/package-lock.json.
npm ci --prefix web --no-audit --no-fund

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" --target icutter_cli

echo "setup: running the demo"
"$BUILD_DIR/icutter" demo --out out/demo
