#!/usr/bin/env bash
# Installs the build and test dependencies, builds everything and runs the whole test suite.
# The client tests load our written files in Assimp and three.js (npm, installed into build/threejs).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
tools/install_deps.sh
tools/install_clients.sh "$PWD/$BUILD/threejs" >/dev/null
export VTMOTION_THREE_DIR="$PWD/$BUILD/threejs"
export VTMOTION_REQUIRE_CLIENTS=1   # a missing client is a failure here, not a skip
# Tests, benchmarks and the Python module (python/: pytest against the CLI) ON explicitly: tools/quickstart.sh configures the same folder with them OFF.
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVTMOTION_BUILD_TESTS=ON -DVTMOTION_BUILD_BENCH=ON -DVTMOTION_PYTHON=ON ${CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD" -j "${JOBS:-2}"
ctest --test-dir "$BUILD" -j "${JOBS:-2}" --output-on-failure --timeout 900 --no-tests=error
