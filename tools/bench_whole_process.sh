#!/usr/bin/env bash
# Whole-process speed, the way a user waits for it: `vtmotion info FILE` against a whole Assimp load of
# the same file (tools/assimp_load.cpp: aiImportFile-like ReadFile with aiProcess_ValidateDataStructure,
# built here with g++ and -lassimp), run alternately A B A B ... in one run, page cache warm (one
# untimed run of each first). Prints every pair, then median, min and max wall time of each side and
# the ratio of the medians (Assimp / vtmotion).
#
#   tools/bench_whole_process.sh [FILE] [PAIRS]     (defaults: a 60 MB BVH made by make_large_bvh.sh, 7)
#
# Environment: VTMOTION (default build/vtmotion), ASSIMP_LOAD (default build/assimp_load, built when
# missing), PEER="assimp info" to time the stock `assimp info` CLI instead.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
file="${1:-}"
pairs="${2:-7}"
vt="${VTMOTION:-$repo/build/vtmotion}"
loader="${ASSIMP_LOAD:-$repo/build/assimp_load}"
if [ -z "$file" ]; then
  file="$repo/build/large60.bvh"
  [ -e "$file" ] || "$repo/tools/make_large_bvh.sh" "$file" 60 >&2
fi
[ -x "$vt" ] || { echo "bench_whole_process.sh: build vtmotion first ($vt)" >&2; exit 1; }
if [ -z "${PEER:-}" ]; then
  if [ ! -x "$loader" ]; then
    g++ -O2 -std=c++17 "$repo/tools/assimp_load.cpp" -o "$loader" -lassimp
  fi
  peer=("$loader" "$file")
  peer_name="assimp_load"
else
  read -r -a peer <<<"$PEER"
  peer+=("$file")
  peer_name="$PEER"
fi
ours=("$vt" info "$file")

# Wall seconds of one run of the command in "$@" (output discarded; a failure stops the script).
wall() {
  local t0 t1
  t0=$EPOCHREALTIME
  "$@" >/dev/null 2>&1 || { echo "bench_whole_process.sh: '$*' failed" >&2; exit 1; }
  t1=$EPOCHREALTIME
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }'
}

"${ours[@]}" >/dev/null
"${peer[@]}" >/dev/null 2>&1
echo "file: $file ($(stat -c %s "$file") bytes); $pairs pairs, alternating; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
a=() b=()
for ((i = 1; i <= pairs; i++)); do
  x=$(wall "${ours[@]}")
  y=$(wall "${peer[@]}")
  a+=("$x") b+=("$y")
  printf 'pair %d: vtmotion info %ss  %s %ss\n' "$i" "$x" "$peer_name" "$y"
done
stats() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.4f %.4f %.4f", m, v[1], v[NR] }'; }
read -r am amin amax <<<"$(stats "${a[@]}")"
read -r bm bmin bmax <<<"$(stats "${b[@]}")"
printf '%-16s median %.3f s  min %.3f  max %.3f\n' "vtmotion info" "$am" "$amin" "$amax"
printf '%-16s median %.3f s  min %.3f  max %.3f\n' "$peer_name" "$bm" "$bmin" "$bmax"
awk -v a="$am" -v b="$bm" -v amin="$amin" -v bmin="$bmin" \
  'BEGIN { printf "ratio (peer / vtmotion): %.2fx of the medians, %.2fx of the minima\n", b / a, bmin / amin }'
