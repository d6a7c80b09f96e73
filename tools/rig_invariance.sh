#!/usr/bin/env bash
# Rig invariance of the feasible-region verdict: direction-exact copies (retarget --method copy) of real
# motions onto other rigs and bodies, each checked against the model like its source.
# Usage: tools/rig_invariance.sh [--model M | --table paper] OUTDIR SOURCE... -- TARGET...
# Prints, per source and target: the whole-body outside share of the source and of the copy, and the
# largest per-joint difference (percentage points). Needs build/vtmotion and python3.
set -euo pipefail
cd "$(dirname "$0")/.."
VT=${VT:-build/vtmotion}
model_args=()
while [[ $# -gt 0 && $1 == --* ]]; do model_args+=("$1" "$2"); shift 2; done
out=$1; shift
sources=(); while [[ $1 != -- ]]; do sources+=("$1"); shift; done; shift
targets=("$@")
mkdir -p "$out"
printf "%-28s %-36s %8s %8s %8s %s\n" source target src% copy% maxjoint worst-joint
for s in "${sources[@]}"; do
  sn=$(basename "${s%.*}")
  "$VT" check "$s" "${model_args[@]}" --json > "$out/$sn.src.json"
  for t in "${targets[@]}"; do
    tn=$(basename "$(dirname "$t")")_$(basename "${t%.*}")
    o="$out/${sn}_on_$tn.bvh"
    "$VT" retarget "$s" --target "$t" --method copy -o "$o" > /dev/null 2>&1 || { echo "retarget failed: $s -> $t"; continue; }
    "$VT" check "$o" "${model_args[@]}" --json > "$out/${sn}_on_$tn.json" 2>/dev/null || { echo "check failed: $o"; continue; }
    python3 - "$out/$sn.src.json" "$out/${sn}_on_$tn.json" "$sn" "$tn" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
ja = {j["joint"]: j["outside_share"] for j in a["joints"]}
jb = {j["joint"]: j["outside_share"] for j in b["joints"]}
worst, wj = 0.0, "-"
for k in ja:
    if k in jb and abs(ja[k] - jb[k]) > worst: worst, wj = abs(ja[k] - jb[k]), k
missing = [k for k in ja if k not in jb]
print(f"{sys.argv[3]:<28} {sys.argv[4]:<36} {100*a['whole_body_outside_share']:8.2f} {100*b['whole_body_outside_share']:8.2f} {100*worst:8.2f} {wj}" + (f" (not checked: {','.join(missing)})" if missing else ""))
PY
  done
done
