#!/usr/bin/env bash
# Installs the Debian 12 packages vtmotion needs (idempotent). With --test, also what the tests use
# to check our files in real client programs (Assimp, node + npm for three.js, numpy).
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
pkgs=(cmake ninja-build g++ pkg-config libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libfmt-dev
      libgtest-dev libgmock-dev libbenchmark-dev libassimp-dev)
if [ "${1:-}" = "--test" ]; then
  pkgs+=(assimp-utils nodejs npm python3 python3-numpy clang libclang-rt-dev)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
