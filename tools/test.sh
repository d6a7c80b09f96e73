#!/usr/bin/env bash
# Installs the build and test dependencies, builds everything and runs the whole test suite.
# The client tests load our written files in Assimp and three.js (npm, installed into build/threejs).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
tools/install_deps.sh --test
if [ ! -f "$BUILD/threejs/node_modules/three/build/three.module.js" ]; then
  mkdir -p "$BUILD/threejs"
  npm install --prefix "$BUILD/threejs" --no-audit --no-fund --loglevel=error three@0.187.0 >/dev/null
fi
export VTMOTION_THREE_DIR="$PWD/$BUILD/threejs/node_modules/three"
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD" -j "${JOBS:-2}"
ctest --test-dir "$BUILD" -j "${JOBS:-2}" --output-on-failure --timeout 900
