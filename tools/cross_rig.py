#!/usr/bin/env python3
"""Cross-rig check: the share of frames outside each joint's region for the same CMU trials on the
CMU MotionBuilder rig and retargeted onto other rigs (CC_Base by iClone, Daz), checked through the
canonical names against a calibrated and a raw (--raw) model. Prints a Markdown table.

usage: tools/cross_rig.py VTMOTION SHARED_DATA CALIBRATED_MODEL RAW_MODEL
"""
import json, os, subprocess, sys

exe, data, cal, raw = sys.argv[1:5]
pairs = [(f"cmu-ccbase/00{n}.bvh", f"cmu-mb/0{n}.bvh") for n in
         ["2_01", "2_02", "2_03", "2_04", "5_01", "5_02", "5_03", "5_05", "5_11", "5_15", "6_01", "7_01", "7_02", "7_03", "7_04", "7_12"]]

def check(path, model):
    out = subprocess.run([exe, "check", os.path.join(data, path), "--model", model, "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)

def pooled(paths, model):
    frames, outside, body_frames, body_out = {}, {}, 0, 0
    for p in paths:
        r = check(p, model)
        body_frames += r["frames"]
        body_out += r["frames_outside"]
        for j in r["joints"]:
            frames[j["joint"]] = frames.get(j["joint"], 0) + j["frames"]
            outside[j["joint"]] = outside.get(j["joint"], 0) + j["outside_frames"]
    return {k: outside[k] / frames[k] for k in frames}, body_out / body_frames

cols = [("cmu-mb twins", [b for _, b in pairs], cal),
        ("CC_Base raw", [a for a, _ in pairs], raw),
        ("CC_Base calibrated", [a for a, _ in pairs], cal),
        ("Daz 02_03 raw", ["cmu-daz/02_03.bvh"], raw),
        ("Daz 02_03 calibrated", ["cmu-daz/02_03.bvh"], cal)]
results = [pooled(paths, model) for _, paths, model in cols]
joints = list(results[0][0].keys())
print("| joint | " + " | ".join(c[0] for c in cols) + " |")
print("|---|" + "---:|" * len(cols))
for j in joints:
    print(f"| {j} | " + " | ".join(f"{r[0][j] * 100:.1f}%" if j in r[0] else "-" for r in results) + " |")
print("| whole body (any joint outside) | " + " | ".join(f"{r[1] * 100:.1f}%" for r in results) + " |")
