#!/bin/sh
# Installs the independent BVH clients that tests/test_clients.cpp runs live: Assimp (CLI, headers
# and library for shared/tools/clients/assimp_probe.cpp), Node + npm and three.js (BVHLoader), and
# numpy for shared/tools/clients/ref_fk.py, and headless Chromium for the viewer page tests
# (tests/test_view.cpp through tools/view_page_probe.py). Idempotent: installs only what is missing.
# Blender is not installed unless --blender is given (636 MB; its agreement is checked against the
# stored fixture tests/fixtures/blender/, see tools/make_blender_fixture.sh).
#
# usage: tools/install_clients.sh [--blender] [THREE_PREFIX]
#   THREE_PREFIX: npm prefix for three (default: build/threejs in the checkout); three ends up in
#   THREE_PREFIX/node_modules/three. Run the tests with VTMOTION_THREE_DIR=THREE_PREFIX (the script
#   prints the line) and VTMOTION_REQUIRE_CLIENTS=1 to make a missing client a failure.
# Debian bookworm (apt); needs root or sudo for apt-get.
set -eu
THREE_VERSION=0.187.0
here=$(cd "$(dirname "$0")/.." && pwd)
blender=no
prefix=
for a in "$@"; do
  case $a in
    --blender) blender=yes ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    -*) echo "install_clients.sh: unknown option $a" >&2; exit 2 ;;
    *) prefix=$a ;;
  esac
done
[ -n "$prefix" ] || prefix=$here/build/threejs

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo > /dev/null; then sudo "$@"; else
    echo "install_clients.sh: need root (or sudo) for: $*" >&2; exit 1
  fi
}

# Debian packages still missing (a package counts as present when dpkg says "install ok installed").
missing=
need() {
  if ! dpkg-query -W -f='${Status}' "$1" 2> /dev/null | grep -q 'install ok installed'; then missing="$missing $1"; fi
}
need assimp-utils
need libassimp-dev
need python3-numpy
# The viewer page tests open pages in a real browser (Debian's chromium; VTMOTION_CHROMIUM names another).
if [ -z "${VTMOTION_CHROMIUM:-}" ] && ! command -v chromium > /dev/null; then need chromium; fi
command -v g++ > /dev/null || need g++
# Node may come from elsewhere (e.g. NodeSource, which bundles npm and conflicts with Debian's npm):
# install Debian's only when the commands are absent.
command -v node > /dev/null || need nodejs
command -v npm > /dev/null || need npm
[ "$blender" = no ] || need blender

if [ -n "$missing" ]; then
  echo "install_clients.sh: apt-get install$missing"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -q
  # shellcheck disable=SC2086
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing
fi

three=$prefix/node_modules/three
have=$(node -p "require('$three/package.json').version" 2> /dev/null || true)
if [ "$have" != "$THREE_VERSION" ]; then
  mkdir -p "$prefix"
  npm install --prefix "$prefix" --no-audit --no-fund --no-save "three@$THREE_VERSION"
fi
node -p "'three ' + require('$three/package.json').version + ' in $three'"
assimp version 2> /dev/null | grep -i -m 1 'version' || true
node --version
command -v chromium > /dev/null && chromium --version 2> /dev/null || true
echo "export VTMOTION_THREE_DIR=$prefix"
