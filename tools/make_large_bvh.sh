#!/usr/bin/env bash
# Writes a large BVH for benchmarks and manual tests: the hierarchy of the first CMU file
# (shared/data/cmu-mb, 31 joints, 96 channels) and the MOTION rows of all of them, repeated
# until the file holds at least MB megabytes (default 60). Never commit the output.
#
#   tools/make_large_bvh.sh OUT.bvh [MB]
#
# bench_io builds the same kind of file in memory by itself (VTMOTION_LARGE_BVH_OUT=path writes its copy).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:?usage: tools/make_large_bvh.sh OUT.bvh [MB]}"
mb="${2:-60}"
shared="${VTMOTION_SHARED_DIR:-$repo/../shared}"
files=("$shared"/data/cmu-mb/*.bvh)
[ -e "${files[0]}" ] || { echo "make_large_bvh.sh: no BVH files in $shared/data/cmu-mb" >&2; exit 1; }
target=$((mb * 1000000))
rows="$(mktemp "${out}.rows.XXXXXX")"
trap 'rm -f "$rows"' EXIT
# MOTION rows only (after the "Frame Time:" line), blank lines dropped, until the target size.
while [ "$(stat -c %s "$rows")" -lt "$target" ]; do
  for f in "${files[@]}"; do
    awk 'm && NF { print } /^[ \t]*Frame Time:/ { m = 1 }' "$f" >>"$rows"
    [ "$(stat -c %s "$rows")" -lt "$target" ] || break
  done
done
frames=$(wc -l <"$rows")
{
  awk '/^[ \t]*MOTION/ { exit } { print }' "${files[0]}"
  printf 'MOTION\nFrames: %d\nFrame Time: 0.0083333\n' "$frames"
  cat "$rows"
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "$out: $frames frames, $(stat -c %s "$out") bytes"
