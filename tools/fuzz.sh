#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a bounded time, one
# fuzzing process at a time, seeded with real files from the shared data folder.
#
#   tools/fuzz.sh [SECONDS] [TARGET...]     default: 60 s each for fuzz_bvh and fuzz_asf_amc
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), VTMOTION_SHARED_DIR (default ../shared),
# FUZZ_MAX_LEN (default 200000), FUZZ_RSS_MB (default 2048), FUZZ_NO_BUILD=1 to skip building.
# The growing corpus stays in $FUZZ_BUILD_DIR/corpus/TARGET (never committed), crashes go to
# $FUZZ_BUILD_DIR/artifacts/TARGET/, logs to $FUZZ_BUILD_DIR/logs/. Exit status 1 if a run
# found a crash, leak or timeout.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_bvh fuzz_asf_amc)
build="${FUZZ_BUILD_DIR:-$repo/build-fuzz}"
shared="${VTMOTION_SHARED_DIR:-$repo/../shared}"
max_len="${FUZZ_MAX_LEN:-200000}"
rss_mb="${FUZZ_RSS_MB:-2048}"

if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  flags='-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-unknown-warning-option'
  CC=clang CXX=clang++ cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DVTMOTION_BUILD_FUZZ=ON -DVTMOTION_BUILD_TESTS=OFF -DVTMOTION_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS='-fsanitize=address,undefined' >/dev/null
  ninja -C "$build" -j2 "${targets[@]}"
fi

seeds="$(mktemp -d /tmp/vtmotion-fuzz-seeds.XXXXXX)"
trap 'rm -rf "$seeds"' EXIT

# Keeps the hierarchy and the first N frames of a BVH, with Frames: rewritten to match.
truncate_bvh() {
  awk -v n="$2" '
    /^[ \t]*Frames:/ { print "Frames: " n; next }
    m == 0 && /^[ \t]*Frame Time:/ { print; m = 1; c = 0; next }
    m == 1 { if (c < n) print; c++; next }
    { print }' "$1"
}
# Keeps the AMC header and the first N frames (a frame starts with a line holding only its number).
truncate_amc() {
  awk -v n="$2" '/^[ \t]*[0-9]+[ \t\r]*$/ { if (++c > n) exit } { print }' "$1"
}

seed_bvh() {
  local dir="$1" i=0
  [ -d "$shared/data" ] || { echo "fuzz.sh: no $shared/data, starting from an empty corpus" >&2; return; }
  while IFS= read -r f; do
    i=$((i + 1))
    local size; size=$(stat -c %s "$f")
    if [ "$size" -le "$max_len" ]; then cp "$f" "$dir/whole-$i.bvh"; fi
    truncate_bvh "$f" 3 >"$dir/head3-$i.bvh"
    truncate_bvh "$f" 0 >"$dir/head0-$i.bvh"
  done < <(find "$shared/data" -name '*.bvh' | sort)
}

seed_asf_amc() {
  local dir="$1" i=0
  [ -d "$shared/data/cmu-asfamc" ] || { echo "fuzz.sh: no ASF/AMC data, starting from an empty corpus" >&2; return; }
  for asf in "$shared/data/cmu-asfamc"/*.asf; do
    i=$((i + 1))
    cp "$asf" "$dir/asf-only-$i"
    local subject; subject="$(basename "$asf" .asf)"
    for amc in "$shared/data/cmu-asfamc/${subject}"_*.amc; do
      [ -e "$amc" ] || continue
      i=$((i + 1))
      { cat "$asf"; printf '\0'; truncate_amc "$amc" 3; } >"$dir/pair3-$i"
      { cat "$asf"; printf '\0'; truncate_amc "$amc" 40; } >"$dir/pair40-$i"
    done
  done
}

status=0
mkdir -p "$build/logs"
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  artifacts="$build/artifacts/$t"
  mkdir -p "$corpus" "$artifacts" "$seeds/$t"
  case "$t" in
    fuzz_bvh) seed_bvh "$seeds/$t"; dict="$repo/fuzz/bvh.dict" ;;
    fuzz_asf_amc) seed_asf_amc "$seeds/$t"; dict="$repo/fuzz/asf_amc.dict" ;;
    *) dict="" ;;
  esac
  log="$build/logs/$t-$(date +%Y%m%d-%H%M%S).log"
  echo "fuzz.sh: $t for ${seconds}s, log $log"
  set +e
  "$build/$t" "$corpus" "$seeds/$t" ${dict:+-dict="$dict"} -max_len="$max_len" -rss_limit_mb="$rss_mb" \
    -timeout=10 -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$artifacts/" >"$log" 2>&1
  rc=$?
  set -e
  grep -E '^(Done|stat::number_of_executed_units|stat::peak_rss_mb)' "$log" || true
  if [ $rc -ne 0 ]; then
    echo "fuzz.sh: $t stopped with status $rc; artifacts:" >&2
    ls -1 "$artifacts" >&2
    status=1
  fi
done
exit $status
