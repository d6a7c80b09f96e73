"""vtmotion from Python: load a walk, check it, retarget it onto a child's body, sample 100 natural
postures, and draw one joint's heat map with the walk and the postures on it.

    python3 examples/python/quickstart.py [OUT_DIR]      (default out/python; run from the checkout)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import vtmotion

here = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)

# 1. Load a walk: channels, world positions and local rotations are numpy arrays.
walk = vtmotion.read_bvh(here / "examples" / "02_01.bvh")
positions = walk.positions()                      # (frames, joints, 3)
rotations = walk.local_rotations()                # (frames, joints, 4) quaternions (x, y, z, w)
print(f"{walk.source}: {walk.frame_count} frames, {walk.skeleton.joint_count} joints, "
      f"positions {positions.shape}, rotations {rotations.shape}")

# 2. Check it against the shipped feasible regions.
report = vtmotion.check(walk, trajectories=True)
print(f"check: {report['frames_outside']} of {report['frames']} frames have a joint outside its region")

# 3. Retarget it onto a child's proportions (the first 120 frames), written as BVH and glTF.
child = vtmotion.read_bvh(here / "examples" / "bodies" / "child.bvh")
moved, summary = vtmotion.retarget(walk, target=child, frames=(0, 120))
moved.write(out / "walk_on_child.bvh")
moved.write(out / "walk_on_child.glb")
print(f"retarget: {summary['frames']} frames in {summary['seconds_total']:.1f} s, leg ratio {summary['leg_ratio']:.3f}")

# 4. Sample 100 natural postures on the walk's skeleton.
postures, counts = vtmotion.sample(walk, count=100, seed=1)
postures.write(out / "postures.bvh")
angles = vtmotion.vector_torsion(postures)  # raw (zeta, omega) of every joint: (100, joints) arrays
print(f"sample: {postures.frame_count} postures, {counts['redrawn']} draws redrawn, zeta {angles['zeta'].shape}")

# 5. One heat map: the left forearm's learned (zeta, omega) histogram, its region, the walk and the postures.
joint = "LeftForeArm"
region = vtmotion.region(joint)
b = region["bin_deg"]
fig, ax = plt.subplots(figsize=(8, 4.5))
ax.imshow(np.log1p(region["counts"]), origin="lower", extent=(0, 360, 0, 180), cmap="magma", aspect="auto")
ax.contour(np.arange(region["inside"].shape[1]) * b + b / 2, np.arange(region["inside"].shape[0]) * b + b / 2,
           region["inside"].astype(float), levels=[0.5], colors="cyan", linewidths=1)
def track(result):  # a joint's (zeta, omega) per frame as check() measured it (the regions' calibration)
    return next(j for j in result["joints"] if j["joint"] == joint)["trajectory"]


walk_track, posture_track = track(report), track(vtmotion.check(postures, trajectories=True))
ax.plot(walk_track[:, 1], walk_track[:, 0], ".", ms=2, color="white", label="the walk")
ax.plot(posture_track[:, 1], posture_track[:, 0], "x", ms=4, color="lime", label="100 sampled postures")
ax.set_xlabel("omega (degrees)")
ax.set_ylabel("zeta (degrees)")
ax.set_title(f"{joint}: learned density, region (cyan)")
ax.legend(loc="upper right", fontsize=8)
fig.savefig(out / f"heatmap_{joint}.png", dpi=120, bbox_inches="tight")
print(f"wrote {out}/walk_on_child.bvh, walk_on_child.glb, postures.bvh, heatmap_{joint}.png")
