# Blender client probe for glTF: import a .glb/.gltf with Blender's bundled glTF importer
# (io_scene_gltf2, default options) and write the world position of every bone at every key of the
# armature's animation.
#
# usage: blender -b --factory-startup --python tools/gltf_probe_blender.py -- IN.glb OUT.csv
#
# Output CSV `frame,joint,x,y,z` (as shared/tools/clients' probes): frame k is the k-th key of the
# action (the importer puts glTF time t at scene frame t * fps; the probe evaluates the scene at those
# same, possibly fractional, frames), joint = the bone's name (the glTF node's name), x,y,z =
# armature.matrix_world @ pose_bone.head converted back to glTF's axes: the importer maps glTF
# (x, y, z) to Blender (x, -z, y), so the probe writes (bx, bz, -by).
import math
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(argv) != 2:
    print("usage: blender -b --factory-startup --python gltf_probe_blender.py -- IN.glb OUT.csv", file=sys.stderr)
    sys.exit(2)
src, out = argv

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=src)
scene = bpy.context.scene
armatures = [o for o in scene.objects if o.type == "ARMATURE"]
if len(armatures) != 1:
    print(f"expected one armature, got {len(armatures)}", file=sys.stderr)
    sys.exit(1)
arma = armatures[0]
action = arma.animation_data.action if arma.animation_data else None
keys = sorted({kp.co[0] for fc in action.fcurves for kp in fc.keyframe_points}) if action else [0.0]

rows = ["frame,joint,x,y,z"]
for k, x in enumerate(keys):
    whole = math.floor(x)
    scene.frame_set(int(whole), subframe=x - whole)
    for pb in arma.pose.bones:
        p = arma.matrix_world @ pb.head
        name = pb.name
        if any(c in name for c in ',"\n\r'):
            name = '"' + name.replace('"', '""') + '"'
        rows.append(f"{k},{name},{p.x:.6f},{p.z:.6f},{-p.y:.6f}")
with open(out, "w", encoding="utf-8") as f:
    f.write("\n".join(rows) + "\n")
print(f"blender {bpy.app.version_string}: {len(arma.pose.bones)} bones, {len(keys)} frames")
