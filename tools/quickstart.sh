#!/usr/bin/env bash
# Installs what vtmotion needs, builds it in Release and runs the main job on the shipped examples:
# retarget a walk onto two shipped bodies, describe a motion, check every example against the shipped feasible-region model, draw its heat maps
# with the walk's trajectory on top, and render a filmstrip. Results go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVTMOTION_BUILD_TESTS=OFF -DVTMOTION_BUILD_BENCH=OFF >/dev/null
cmake --build build
mkdir -p out
V=build/vtmotion
$V info examples/02_01.bvh
$V positions examples/02_01.bvh --frames 0:10 -o out/02_01_positions.csv
if $V --help | grep -q "check"; then
  for f in examples/*.bvh; do echo "== $f"; $V check "$f"; done
fi
if $V --help | grep -q " plot"; then $V plot constraints/default-model.json -o out/heatmaps --overlay examples/02_01.bvh; fi
if $V --help | grep -q " render"; then $V render examples/02_01.bvh -o out/02_01_filmstrip.svg; fi
# The main job: retarget a walk onto two other bodies (a child's proportions, another person's skeleton).
for body in child cmu-subject-05; do
  $V retarget examples/02_01.bvh --target examples/bodies/$body.bvh -o out/02_01_on_$body.bvh \
    --summary out/02_01_on_$body.json --filmstrip out/02_01_on_$body.svg
done
echo "retargeted: out/02_01_on_child.bvh, out/02_01_on_cmu-subject-05.bvh (summaries .json, filmstrips .svg: source above, result below)"
echo "outputs in out/ (open out/heatmaps/index.html in a browser)"
