#!/bin/sh
# `pip install --no-build-isolation .` into a fresh venv made with --system-site-packages (numpy and
# pybind11 from Debian; PyPI is not needed), then the package imported and used from that venv.
# usage: pip_install.sh SOURCE_DIR BUILD_DIR  (BUILD_DIR: configured with -DVTMOTION_PYTHON=ON, reused
# through VTMOTION_BUILD_DIR so the library is not compiled a second time)
set -eu
src=$1
build=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 -m venv --system-site-packages "$tmp/v"
cd "$src"
VTMOTION_BUILD_DIR=$build "$tmp/v/bin/python" -m pip install --no-build-isolation --no-index --no-deps -q . > "$tmp/pip.log" 2>&1 ||
  { cat "$tmp/pip.log"; exit 1; }
cd "$tmp"  # not the source folder: the installed package must be the one imported
"$tmp/v/bin/python" - "$src" <<'PY'
import pathlib, sys
import vtmotion
src = pathlib.Path(sys.argv[1])
where = pathlib.Path(vtmotion.__file__).resolve()
assert "site-packages" in str(where), where
assert (where.parent / "__init__.pyi").is_file() and (where.parent / "data" / "default-model.json").is_file()
walk = vtmotion.read_bvh(src / "examples" / "02_01.bvh")
assert walk.positions().shape == (344, 31, 3)
assert vtmotion.check(walk)["profile"] == "cmu-mb"
print("installed", vtmotion.__version__, "at", where.parent)
PY
