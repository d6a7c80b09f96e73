#!/usr/bin/env bash
# Installs the Debian 12 packages vtmotion needs to build (idempotent: only what is missing).
# libtinygltf-dev writes glTF; pybind11, numpy, pytest, venv, setuptools and pip build and test the Python
# package (python/); matplotlib draws examples/python/quickstart.py's heat map.
# The client programs the tests use (Assimp, node + npm, three.js) come from tools/install_clients.sh.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
pkgs=(cmake ninja-build g++ pkg-config libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libfmt-dev
      libgtest-dev libgmock-dev libbenchmark-dev libassimp-dev parallel libtinygltf-dev
      pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-venv python3-setuptools
      python3-pip python3-matplotlib)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
