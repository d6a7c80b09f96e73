#!/usr/bin/env python3
"""Regenerates the synthetic rigs of tests/data/synthetic/ from a cut of a CMU trial (standard library only).

    tools/make_test_data.py            # writes tests/data/synthetic/*.bvh from examples/02_01.bvh
    tools/make_test_data.py --check    # exits 1 when the committed files differ from what it would write

Every rig carries the same motion as its source (the first FRAMES frames of examples/02_01.bvh, CMU
subject 02, walk, in the cgspeed MotionBuilder-friendly BVH): world joint positions are those of the
source times the unit scale, up to the 10 significant digits written. What changes is how the rig
describes it:
  - joint names (Mixamo, CC_Base, Daz, Bandai Namco spellings);
  - local axes: each joint's frame is the source's turned by a constant rotation C_j, so
    OFFSET' = C_parent^T OFFSET and R'_j = C_parent^T R_j C_j (End Site offsets C_j^T e);
  - rest poses: a Z-up rig inside the root (C_j = Rx(-90) everywhere, CC_Base style: the rest pose
    lies along Z), an A-pose (the arm chains' frames turned 45 degrees down at rest, Daz), every
    OFFSET along X with position channels on every joint carrying the real translation, below a still
    joint_Root (Bandai style: the walk is in Hips' position channels);
  - units (metres, centimetres) and rotation orders (re-expressed exactly for every joint).
tests/data/README.md lists each file with its provenance.
"""
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOURCE = os.path.join(ROOT, "examples", "02_01.bvh")
OUT = os.path.join(ROOT, "tests", "data", "synthetic")
FRAMES = 120  # one second at 120 fps; frame 0 is the conversion's T-pose
CMU_UNIT_M = 0.0254 / 0.45  # cgspeed's CMU BVH unit in metres (inches / 0.45)

# ---- 3x3 matrices as tuples of rows ----


def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def mat_t(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


def mat_vec(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def axis_rotation(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    if axis == 0:
        return ((1, 0, 0), (0, c, -s), (0, s, c))
    if axis == 1:
        return ((c, 0, s), (0, 1, 0), (-s, 0, c))
    return ((c, -s, 0), (s, c, 0), (0, 0, 1))


def euler_to_matrix(order, degs):
    r = IDENTITY
    for axis, d in zip(order, degs):
        r = mat_mul(r, axis_rotation(axis, d))
    return r


def matrix_to_euler(order, r):
    """R = R_i(a) R_j(b) R_k(c) for order (i, j, k); angles in degrees."""
    i, j, k = order
    s = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    b = math.asin(max(-1.0, min(1.0, s * r[i][k])))
    a = math.atan2(-s * r[j][k], r[k][k])
    c = math.atan2(-s * r[i][j], r[i][i])
    return [math.degrees(a), math.degrees(b), math.degrees(c)]


def rotation_between(u, v):
    """The rotation taking unit direction u to v (Rodrigues)."""
    nu, nv = math.sqrt(sum(x * x for x in u)), math.sqrt(sum(x * x for x in v))
    u, v = [x / nu for x in u], [x / nv for x in v]
    axis = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    sin_a, cos_a = math.sqrt(sum(x * x for x in axis)), sum(a * b for a, b in zip(u, v))
    if sin_a < 1e-12:
        if cos_a > 0:
            return IDENTITY
        # half turn about any axis perpendicular to u
        p = (0.0, 1.0, 0.0) if abs(u[1]) < 0.9 else (1.0, 0.0, 0.0)
        axis = (u[1] * p[2] - u[2] * p[1], u[2] * p[0] - u[0] * p[2], u[0] * p[1] - u[1] * p[0])
        sin_a, cos_a = math.sqrt(sum(x * x for x in axis)), -1.0
        n = [x / sin_a for x in axis]
        sin_a = 0.0
    else:
        n = [x / sin_a for x in axis]
    k = ((0, -n[2], n[1]), (n[2], 0, -n[0]), (-n[1], n[0], 0))
    kk = mat_mul(k, k)
    return tuple(tuple(IDENTITY[r][c] + sin_a * k[r][c] + (1 - cos_a) * kk[r][c] for c in range(3)) for r in range(3))


# ---- BVH ----

AXIS = {"X": 0, "Y": 1, "Z": 2}


class Joint:
    def __init__(self, name, parent):
        self.name, self.parent = name, parent
        self.offset = (0.0, 0.0, 0.0)
        self.channels = []
        self.end_sites = []
        self.children = []


def read_bvh(path):
    tokens = open(path).read().split()
    pos = 0
    joints = []

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def parse_joint(parent):
        name = take()
        j = Joint(name, parent)
        joints.append(j)
        index = len(joints) - 1
        if parent >= 0:
            joints[parent].children.append(index)
        assert take() == "{"
        while True:
            t = take()
            if t == "OFFSET":
                j.offset = tuple(float(take()) for _ in range(3))
            elif t == "CHANNELS":
                j.channels = [take() for _ in range(int(take()))]
            elif t == "JOINT":
                parse_joint(index)
            elif t == "End":
                assert take() == "Site" and take() == "{" and take() == "OFFSET"
                j.end_sites.append(tuple(float(take()) for _ in range(3)))
                assert take() == "}"
            elif t == "}":
                return

    assert take() == "HIERARCHY" and take() == "ROOT"
    parse_joint(-1)
    assert take() == "MOTION" and take() == "Frames:"
    count = int(take())
    assert take() == "Frame" and take() == "Time:"
    frame_time = float(take())
    width = sum(len(j.channels) for j in joints)
    values = [float(x) for x in tokens[pos:pos + count * width]]
    frames = [values[f * width:(f + 1) * width] for f in range(count)]
    return joints, frame_time, frames


def local_transforms(joints, row):
    """Per joint (rotation matrix, translation) of one frame; position channels replace OFFSET."""
    out, k = [], 0
    for j in joints:
        t, rot_axes, rot_vals = list(j.offset), [], []
        for c in j.channels:
            if c.endswith("position"):
                t[AXIS[c[0]]] = row[k]
            else:
                rot_axes.append(AXIS[c[0]])
                rot_vals.append(row[k])
            k += 1
        out.append((euler_to_matrix(rot_axes, rot_vals), tuple(t)))
    return out


def fmt(x):
    s = "%.10g" % x
    return "0" if s in ("-0", "0") else s


def write_bvh(path, joints, names, frames_local, frame_time, order, scale, frames_c, offsets_along_x):
    """frames_c[j]: constant rotation C_j of joint j's new frame (world_from_old = world_from_new C_j^T)."""
    order_axes = [AXIS[a] for a in order]
    rot_names = [a + "rotation" for a in order]
    lines = ["HIERARCHY"]

    def parent_c(i):
        return IDENTITY if joints[i].parent < 0 else frames_c[joints[i].parent]

    def new_offset(i):
        return tuple(scale * x for x in mat_vec(mat_t(parent_c(i)), joints[i].offset))

    def write_joint(i, depth):
        ind = "\t" * depth
        j = joints[i]
        lines.append(ind + ("ROOT " if j.parent < 0 else "JOINT ") + names[i])
        lines.append(ind + "{")
        off = new_offset(i)
        if offsets_along_x and j.parent >= 0:
            off = (math.sqrt(sum(x * x for x in off)), 0.0, 0.0)
        lines.append(ind + "\tOFFSET " + " ".join(fmt(x) for x in off))
        positions = j.parent < 0 or offsets_along_x
        chans = (["Xposition", "Yposition", "Zposition"] if positions else []) + rot_names
        lines.append(ind + "\tCHANNELS %d %s" % (len(chans), " ".join(chans)))
        for c in j.children:
            write_joint(c, depth + 1)
        for e in j.end_sites:
            ee = tuple(scale * x for x in mat_vec(mat_t(frames_c[i]), e))
            lines.extend([ind + "\tEnd Site", ind + "\t{", ind + "\t\tOFFSET " + " ".join(fmt(x) for x in ee), ind + "\t}"])
        lines.append(ind + "}")

    write_joint(0, 0)
    lines += ["MOTION", "Frames: %d" % len(frames_local), "Frame Time: %s" % fmt(frame_time)]
    for local in frames_local:
        row = []
        for i, j in enumerate(joints):
            r, t = local[i]
            cp = parent_c(i)
            if j.parent < 0 or offsets_along_x:
                row += [fmt(x) for x in mat_vec(mat_t(cp), tuple(scale * x for x in t))]
            rn = mat_mul(mat_mul(mat_t(cp), r), frames_c[i])
            row += [fmt(x) for x in matrix_to_euler(order_axes, rn)]
        lines.append(" ".join(row))
    text = "\n".join(lines) + "\n"
    return text


# ---- the rigs ----

CMU = ["Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RHipJoint", "RightUpLeg", "RightLeg",
       "RightFoot", "RightToeBase", "LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head", "LeftShoulder", "LeftArm",
       "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandIndex1", "LThumb", "RightShoulder", "RightArm",
       "RightForeArm", "RightHand", "RightFingerBase", "RightHandIndex1", "RThumb"]


def sided(left_names, right_names):
    return dict(zip(["LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftShoulder", "LeftArm",
                     "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandIndex1", "LThumb"], left_names)) | dict(
        zip(["RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "RightShoulder", "RightArm",
             "RightForeArm", "RightHand", "RightFingerBase", "RightHandIndex1", "RThumb"], right_names))


def mixamo_names():
    m = {n: n for n in CMU}
    m.update({"LowerBack": "Spine", "Spine": "Spine1", "Spine1": "Spine2", "LThumb": "LeftHandThumb1",
              "RThumb": "RightHandThumb1", "LeftFingerBase": "LeftHandMiddle1", "RightFingerBase": "RightHandMiddle1",
              "LHipJoint": "LeftHipJoint", "RHipJoint": "RightHipJoint"})
    return {k: "mixamorig:" + v for k, v in m.items()}


def ccbase_names():
    parts = ["HipJoint", "Thigh", "Calf", "Foot", "ToeBase", "Clavicle", "Upperarm", "Forearm", "Hand", "Mid1",
             "Index1", "Thumb1"]
    m = sided(["L_" + p for p in parts], ["R_" + p for p in parts])
    m.update({"Hips": "Hip", "LowerBack": "Waist", "Spine": "Spine01", "Spine1": "Spine02", "Neck": "NeckTwist01",
              "Neck1": "NeckTwist02", "Head": "Head"})
    return {k: "CC_Base_" + v for k, v in m.items()}


def daz_names():
    parts = ["Buttock", "Thigh", "Shin", "Foot", "Toe", "Collar", "Shldr", "ForeArm", "Hand", "Carpal", "Index1",
             "Thumb1"]
    m = sided(["l" + p for p in parts], ["r" + p for p in parts])
    m.update({"Hips": "hip", "LowerBack": "lowerAbdomen", "Spine": "abdomen", "Spine1": "chest", "Neck": "lowerNeck",
              "Neck1": "neck", "Head": "head"})
    return m


def bandai_names():
    parts = ["HipJoint", "UpperLeg", "LowerLeg", "Foot", "Toes", "Shoulder", "UpperArm", "LowerArm", "Hand",
             "FingerBase", "Index", "Thumb"]
    m = sided([p + "_L" for p in parts], [p + "_R" for p in parts])
    m.update({"Hips": "Hips", "LowerBack": "LowerBack", "Spine": "Spine", "Spine1": "Chest", "Neck": "NeckBase",
              "Neck1": "Neck", "Head": "Head"})
    return m


def descendants(joints, i):
    out = [i]
    for c in joints[i].children:
        out += descendants(joints, c)
    return out


def make_rigs(joints):
    n = len(joints)
    index = {j.name: i for i, j in enumerate(joints)}
    rigs = []
    # Mixamo names, metres, XYZ everywhere; local axes as the source's.
    rigs.append(("mixamo_02_01.bvh", mixamo_names(), "XYZ", CMU_UNIT_M, [IDENTITY] * n, False))
    # CC_Base names, centimetres, Z up inside the root: every frame turned by Rx(-90); ZXY.
    q = axis_rotation(0, -90.0)
    rigs.append(("ccbase_02_01.bvh", ccbase_names(), "ZXY", 100 * CMU_UNIT_M, [q] * n, False))
    # Daz names, centimetres, A-pose at rest (arm chains turned 45 degrees down), YXZ.
    c = [IDENTITY] * n
    for side, deg in (("LeftArm", 45.0), ("RightArm", -45.0)):
        for d in descendants(joints, index[side]):
            c[d] = axis_rotation(2, deg)
    rigs.append(("daz_02_01.bvh", daz_names(), "YXZ", 100 * CMU_UNIT_M, c, False))
    # Bandai Namco names, centimetres, every bone along its own X axis: C_j takes X to the joint's first
    # non-zero child offset (leaves keep the parent's); OFFSETs along X, 6 channels on every joint; XZY.
    c = [IDENTITY] * n
    for i, j in enumerate(joints):
        target = None
        for ch in j.children:
            if math.sqrt(sum(x * x for x in joints[ch].offset)) > 1e-9:
                target = joints[ch].offset
                break
        if target is None and j.end_sites:
            target = j.end_sites[0]
        c[i] = rotation_between((1.0, 0.0, 0.0), target) if target else (c[j.parent] if j.parent >= 0 else IDENTITY)
    rigs.append(("bandai_02_01.bvh", bandai_names(), "XZY", 100 * CMU_UNIT_M, c, True))
    return rigs


def with_root_joint(joints, local):
    """Bandai Namco's layout: a still joint_Root at the origin above Hips, whose position channels then
    carry the walk (animated position channels below the root)."""
    root = Joint("joint_Root", -1)
    root.children = [1]
    moved = [root]
    for j in joints:
        k = Joint(j.name, j.parent + 1 if j.parent >= 0 else 0)
        k.offset, k.channels, k.end_sites = j.offset, j.channels, j.end_sites
        k.children = [c + 1 for c in j.children]
        moved.append(k)
    still = (IDENTITY, (0.0, 0.0, 0.0))
    return moved, [[still] + frame for frame in local]


def main():
    check = "--check" in sys.argv[1:]
    joints, frame_time, frames = read_bvh(SOURCE)
    assert [j.name for j in joints] == CMU, "unexpected source skeleton"
    frames = frames[:FRAMES]
    local = [local_transforms(joints, row) for row in frames]
    os.makedirs(OUT, exist_ok=True)
    stale = []
    for file, names, order, scale, c, along_x in make_rigs(joints):
        rig_joints, rig_local, rig_names = joints, local, [names[j.name] for j in joints]
        if file.startswith("bandai"):
            rig_joints, rig_local = with_root_joint(joints, local)
            rig_names, c = ["joint_Root"] + rig_names, [IDENTITY] + c
        text = write_bvh(os.path.join(OUT, file), rig_joints, rig_names, rig_local, frame_time, order, scale, c,
                         along_x)
        path = os.path.join(OUT, file)
        if check:
            if not os.path.exists(path) or open(path).read() != text:
                stale.append(file)
        else:
            with open(path, "w") as f:
                f.write(text)
            print("wrote", os.path.relpath(path, ROOT), len(text), "bytes")
    if stale:
        print("out of date:", ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
