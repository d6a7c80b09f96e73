#!/bin/sh
# Regenerates tests/fixtures/blender/: world joint positions computed by Blender's own BVH
# importer (shared/tools/clients/blender_probe.py) for a few frames of real files. CI does not
# install Blender; tests/test_clients.cpp compares our forward kinematics with these files.
#
# usage: tools/make_blender_fixture.sh [SHARED_DIR]   (default: ../shared next to the checkout)
# needs: blender (apt-get install -y --no-install-recommends blender; 3.4.1 on Debian bookworm)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
shared=${1:-$here/../shared}
shared=$(cd "$shared" && pwd)
out=$here/tests/fixtures/blender
probe=$shared/tools/clients/blender_probe.py
data=$shared/data
mkdir -p "$out"

# One fixture per line: CSV name, source file under shared/data, frames A:B (half-open,
# 0-based), probe options. --quaternion imports with rotate_mode='QUATERNION' (the README's
# tighter mode); without it the importer's default rotate_mode='NATIVE' is used.
list='
cmu-mb_02_01.quat.csv cmu-mb/02_01.bvh 0:40 --quaternion --end-sites
cmu-daz_02_03.quat.csv cmu-daz/02_03.bvh 0:30 --quaternion
bandai_dance-short_normal_001.quat.csv bandai-namco/dataset-1_dance-short_normal_001.bvh 0:30 --quaternion
bandai_dance-short_normal_001.native.csv bandai-namco/dataset-1_dance-short_normal_001.bvh 1125:1155
samba_dancing.quat.csv other-rigs/samba_dancing.bvh 0:30 --quaternion
'

# fixtures.txt is what the test reads: the same list, plus the Blender version as a comment.
manifest=$out/fixtures.txt
{
  echo "# csv  source-under-shared/data  frames  probe-options   (written by tools/make_blender_fixture.sh)"
  echo "# $(blender -b --factory-startup --version 2>/dev/null | head -n 1)"
} > "$manifest.tmp"
echo "$list" | while read -r csv src frames opts; do
  [ -n "$csv" ] || continue
  # shellcheck disable=SC2086
  if ! blender -b --factory-startup --python "$probe" -- "$data/$src" "$out/$csv.tmp" --frames "$frames" $opts \
      > "$out/$csv.log" 2>&1; then
    cat "$out/$csv.log"
    exit 1
  fi
  grep '^blender_probe:' "$out/$csv.log"
  rm -f "$out/$csv.log"
  mv "$out/$csv.tmp" "$out/$csv"
  echo "$csv $src $frames${opts:+ $opts}" >> "$manifest.tmp"
done
mv "$manifest.tmp" "$manifest"
du -ch "$out"/*.csv | tail -n 1
