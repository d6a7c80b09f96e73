#!/usr/bin/env python3
"""Anatomy of postures, from written files (DOMAIN.md section 6, "Anatomy"): pelvis width and shoulder width
over the skeleton's own (rest or frame-0 reference), trunk twist (angle about the hips-to-neck axis between the
hip line and the shoulder line). Independent of the library: reads `vtmotion positions` CSV.
Usage: tools/anatomy.py [--range REAL.json] FILE.bvh [MAP] ; MAP: hips,lhip,rhip,lsh,rsh,neck joint names.
Prints JSON: per-frame figures summarised, and with --range the share of frames inside the real range."""
import csv, json, math, subprocess, sys, collections

VT = "build/vtmotion"

def positions(path):
    out = subprocess.run([VT, "positions", path], capture_output=True, text=True, check=True).stdout.splitlines()
    P = collections.defaultdict(dict)
    for r in csv.DictReader(out):
        P[int(r["frame"])][r["joint"]] = (float(r["x"]), float(r["y"]), float(r["z"]))
    return P

def sub(a, b): return [a[i] - b[i] for i in range(3)]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def norm(a): return math.sqrt(dot(a, a))
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def perp(v, axis):
    k = dot(v, axis) / dot(axis, axis)
    return [v[i] - k * axis[i] for i in range(3)]

def figures(p, m):
    hips, lh, rh, ls, rs, neck = (p[m[k]] for k in ("hips", "lhip", "rhip", "lsh", "rsh", "neck"))
    axis = sub(neck, [(lh[i] + rh[i]) / 2 for i in range(3)])
    a, b = perp(sub(lh, rh), axis), perp(sub(ls, rs), axis)
    twist = math.degrees(math.atan2(dot(cross(a, b), axis) / norm(axis), dot(a, b)))
    return norm(sub(lh, rh)), norm(sub(ls, rs)), twist

def main():
    args = sys.argv[1:]
    rng = None
    if args[0] == "--range":
        rng = json.load(open(args[1])); args = args[2:]
    path = args[0]
    m = dict(zip(("hips", "lhip", "rhip", "lsh", "rsh", "neck"), (args[1] if len(args) > 1 else "Hips,LeftUpLeg,RightUpLeg,LeftArm,RightArm,Neck1").split(",")))
    P = positions(path)
    frames = sorted(P)
    ref = figures(P[frames[0]], m)
    rows = [figures(P[f], m) for f in frames[1:]] if len(frames) > 1 else []
    pelvis = [r[0] / ref[0] for r in rows]; shoulder = [r[1] / ref[1] for r in rows]; twist = [r[2] for r in rows]
    out = {"file": path, "frames": len(rows),
           "pelvis_off_3pct": sum(abs(x - 1) > 0.03 for x in pelvis),
           "pelvis": [min(pelvis), max(pelvis)], "shoulder": [min(shoulder), max(shoulder)], "twist": [min(twist), max(twist)]}
    if rng:
        inside = sum(rng["shoulder"][0] <= s <= rng["shoulder"][1] and rng["twist"][0] <= t <= rng["twist"][1] for s, t in zip(shoulder, twist))
        out["twist_and_shoulder_inside_real"] = inside / max(1, len(rows))
    print(json.dumps(out))

main()
