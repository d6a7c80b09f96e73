"""The Python module against the command line on the same files: the same numbers (bit for bit where the
command writes round-trip numbers), the same files, the same located errors.

Run from the build folder's ctest (python.pytest) or by hand:
    PYTHONPATH=build/python VTMOTION_CLI=build/vtmotion /usr/bin/python3 -m pytest python/tests
"""
import csv
import io
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import vtmotion

ROOT = pathlib.Path(os.environ.get("VTMOTION_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
WALK = ROOT / "examples" / "02_01.bvh"
MIXAMO = ROOT / "tests" / "data" / "synthetic" / "mixamo_02_01.bvh"
ASF = ROOT / "tests" / "data" / "cmu-asfamc" / "02.asf"
AMC = ROOT / "tests" / "data" / "cmu-asfamc" / "02_01.amc"


def cli_path():
    path = os.environ.get("VTMOTION_CLI") or str(ROOT / "build" / "vtmotion")
    if not os.access(path, os.X_OK):
        pytest.skip(f"the vtmotion command is not built ({path}); set VTMOTION_CLI")
    return path


def cli(*args, check=True):
    r = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"vtmotion {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
    return r


def csv_rows(text):
    return list(csv.DictReader(io.StringIO(text)))


@pytest.fixture(scope="module")
def walk():
    return vtmotion.read_bvh(WALK)


def test_positions_equal_the_commands_csv(walk):
    rows = csv_rows(cli("positions", WALK, "--frames", "100:103").stdout)
    p = walk.positions(frames=(100, 103))
    names = walk.skeleton.joint_names
    assert p.shape == (3, walk.skeleton.joint_count, 3)
    assert len(rows) == p.shape[0] * p.shape[1]
    for row in rows:
        f, j = int(row["frame"]) - 100, names.index(row["joint"])
        assert [float(row["x"]), float(row["y"]), float(row["z"])] == p[f, j].tolist()


def test_vector_torsion_equals_the_commands_angles(walk):
    rows = csv_rows(cli("angles", WALK, "--frames", "0:4").stdout)
    a = vtmotion.vector_torsion(walk, frames=(0, 4))
    assert a["zeta"].shape == (4, len(a["joints"]))
    compared = 0
    for row in rows:
        k = a["joints"].index(row["joint"])
        for key in ("zeta", "omega"):
            want = float(row[key]) if row[key] not in ("", "nan", "NaN") else np.nan
            got = a[key][int(row["frame"]), k]
            assert (np.isnan(want) and np.isnan(got)) or want == got, (row, key, got)
        compared += 1
    assert compared == 4 * len(a["joints"])


def test_local_rotations_rebuild_the_world_positions(walk):
    # Independent forward kinematics in numpy from the local matrices, the offsets and the root's channels.
    sk = walk.skeleton
    rot = walk.local_rotations(frames=(50, 52), kind="matrix")
    quat = walk.local_rotations(frames=(50, 52))
    assert rot.shape == (2, sk.joint_count, 3, 3) and quat.shape == (2, sk.joint_count, 4)
    np.testing.assert_allclose(np.linalg.norm(quat, axis=-1), 1.0, atol=1e-12)
    x, y, z, w = np.moveaxis(quat, -1, 0)
    from_quat = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    np.testing.assert_allclose(from_quat, rot, atol=1e-12)
    want = walk.positions(frames=(50, 52))
    names = sk.channel_names
    root_pos = [names.index("Hips.Xposition"), names.index("Hips.Yposition"), names.index("Hips.Zposition")]
    for f in range(2):
        world_r = np.zeros((sk.joint_count, 3, 3))
        world_p = np.zeros((sk.joint_count, 3))
        for j, parent in enumerate(sk.parents):
            if parent < 0:
                world_p[j], world_r[j] = walk.channels[50 + f, root_pos], rot[f, j]
            else:
                world_p[j] = world_p[parent] + world_r[parent] @ sk.offsets[j]
                world_r[j] = world_r[parent] @ rot[f, j]
        np.testing.assert_allclose(world_p, want[f], atol=1e-9 * sk.rest_height)


def test_channels_are_a_view_without_a_copy():
    m = vtmotion.read_bvh(WALK)
    a, b = m.channels, m.channels
    assert np.shares_memory(a, b) and not a.flags["OWNDATA"]
    before = m.positions(frames=(0, 1))[0, 0].copy()
    a[0, 0] += 5.0  # Hips.Xposition
    assert m.positions(frames=(0, 1))[0, 0][0] == before[0] + 5.0
    p = m.positions()
    assert p.flags["OWNDATA"] is False and p.base is not None  # the C++ result, handed over without a copy
    m.channels = np.zeros((2, m.skeleton.channel_count))
    assert m.frame_count == 2


def test_writing_gives_the_commands_files(tmp_path, walk):
    for name, extra in (("a.bvh", []), ("b.glb", []), ("c.bvh", ["--order", "XYZ", "--frames", "10:40:3"]),
                        ("d.gltf", ["--frames", "10:40:3"])):
        cli("convert", WALK, "-o", tmp_path / ("cli_" + name), *extra)
        order = extra[extra.index("--order") + 1] if "--order" in extra else None
        frames = extra[extra.index("--frames") + 1] if "--frames" in extra else None
        walk.write(tmp_path / name, order=order, frames=frames)
        assert (tmp_path / name).read_bytes() == (tmp_path / ("cli_" + name)).read_bytes(), name
    assert walk.bvh_text() == (tmp_path / "a.bvh").read_text()
    assert walk.gltf_bytes() == (tmp_path / "b.glb").read_bytes()
    assert (tmp_path / "b.glb").read_bytes()[:4] == b"glTF"


def test_asf_amc_reads_as_the_command_converts(tmp_path):
    cli("convert", ASF, AMC, "-o", tmp_path / "cli.bvh")
    m = vtmotion.read_asf_amc(ASF, AMC)
    m.write(tmp_path / "py.bvh")
    assert (tmp_path / "py.bvh").read_bytes() == (tmp_path / "cli.bvh").read_bytes()
    # And the written BVH reads back to the same positions.
    back = vtmotion.read_bvh(tmp_path / "py.bvh")
    np.testing.assert_allclose(back.positions(frames=(0, 5)), m.positions(frames=(0, 5)), atol=1e-9)


def test_check_equals_the_commands_json(walk):
    want = json.loads(cli("check", WALK, "--json").stdout)
    got = vtmotion.check(walk)
    for key in ("profile", "calibration", "frames", "frames_outside", "whole_body_outside_share", "not_checked"):
        assert got[key] == want[key], key
    assert len(got["joints"]) == len(want["joints"])
    for g, w in zip(got["joints"], want["joints"]):
        assert {k: g[k] for k in w} == w
    with_traj = vtmotion.check(walk, trajectories=True)
    assert with_traj["joints"][0]["trajectory"].shape == (walk.frame_count, 2)


def test_retarget_writes_the_commands_motion(tmp_path, walk):
    for method, frames in (("copy", "0:20"), ("vt", "0:6")):
        out = tmp_path / f"cli_{method}.bvh"
        cli("retarget", WALK, "--scale", "legs=1.2", "--method", method, "--frames", frames, "-o", out,
            "--summary", tmp_path / f"{method}.json")
        motion, summary = vtmotion.retarget(walk, scale="legs=1.2", method=method, frames=frames)
        motion.write(tmp_path / f"py_{method}.bvh", keep_position_channels=True)
        assert (tmp_path / f"py_{method}.bvh").read_bytes() == out.read_bytes(), method
        want = json.loads((tmp_path / f"{method}.json").read_text())
        for key in ("method", "frames", "leg_ratio", "source_height", "target_height", "mapped", "contacts",
                    "term_cost", "solver_iterations", "target_unmapped", "target_bridges", "unconverged_frames"):
            assert summary[key] == want[key], (method, key)


def test_retarget_onto_another_rig_and_bad_arguments(walk):
    body = vtmotion.read_bvh(MIXAMO)
    motion, summary = vtmotion.retarget(walk, target=body, method="copy", frames=(0, 5))
    assert motion.skeleton.joint_names == body.skeleton.joint_names and motion.frame_count == 5
    assert summary["target_profile"] == "mixamo"
    with pytest.raises(vtmotion.Error, match="method must be vt, ik or copy"):
        vtmotion.retarget(walk, scale="legs=1.2", method="fast")
    with pytest.raises(vtmotion.Error, match="either target"):
        vtmotion.retarget(walk)


def test_sample_gives_the_commands_postures(tmp_path, walk):
    cli("sample", "--skeleton", WALK, "--count", "5", "--seed", "3", "-o", tmp_path / "cli.bvh")
    postures, counts = vtmotion.sample(walk, count=5, seed=3)
    postures.write(tmp_path / "py.bvh")
    assert (tmp_path / "py.bvh").read_bytes() == (tmp_path / "cli.bvh").read_bytes()
    assert counts["postures"] == 5 and counts["attempts"] >= 5


def test_score_equals_the_commands_json(tmp_path, walk):
    out = tmp_path / "out.bvh"
    cli("retarget", WALK, "--scale", "legs=1.2", "--method", "copy", "--frames", "0:60", "-o", out)
    want = json.loads(cli("score", WALK, out, "--json").stdout)
    got = vtmotion.score(walk, vtmotion.read_bvh(out))
    for side in ("source", "output"):
        want[side].pop("file"), got[side].pop("file")
    assert got == want


def test_region_is_the_models_histogram():
    r = vtmotion.region("LeftForeArm")
    model = json.loads((ROOT / "constraints" / "default-model.json").read_text())
    assert r["counts"].shape == (model["zeta_bins"], model["omega_bins"]) and r["bin_deg"] == model["bin_deg"]
    joint = next(j for j in model["joints"] if j["name"] == "LeftForeArm")
    dense = np.zeros(r["counts"].shape)
    for z, w, count in joint["counts"]:  # counts_layout "sparse [zeta_bin, omega_bin, count]"
        dense[z, w] = count
    assert np.array_equal(dense, r["counts"]) and dense.sum() == joint["total"]
    assert r["references"] == joint["refs"]
    assert r["inside"].dtype == bool and 0 < r["inside"].mean() < 1
    assert r["counts"][r["inside"]].sum() > 0.9 * r["counts"].sum()
    with pytest.raises(vtmotion.Error, match="has no joint 'Tail'"):
        vtmotion.region("Tail")


def test_errors_carry_the_commands_located_messages(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 x\n}\n")
    r = cli("info", bad, check=False)
    assert r.returncode == 1
    with pytest.raises(vtmotion.ParseError) as e:
        vtmotion.read_bvh(bad)
    assert str(e.value) in r.stderr
    assert (e.value.file, e.value.line, e.value.column) == (str(bad), 4, 14)
    assert isinstance(e.value, ValueError)
    with pytest.raises(vtmotion.ParseError, match="cannot"):
        vtmotion.read_bvh(tmp_path / "missing.bvh")
    with pytest.raises(vtmotion.Error, match="frame range ends at 9999"):
        vtmotion.read_bvh(WALK).positions(frames=(0, 9999))


def test_long_calls_let_other_threads_run(walk):
    # While sample() works in another thread, this thread keeps running Python: the call released the GIL.
    # Holding it, this thread could only run after the call returned, for about one switch interval (set
    # to 0.1 ms here) while the worker ends: a few thousand loops at most, against millions.
    import sys
    import threading

    done, started = [], threading.Event()

    def work():
        started.set()
        done.append(vtmotion.sample(walk, count=400, seed=2))

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        started.wait()
        spins = 0
        while worker.is_alive():
            spins += 1
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert done and done[0][0].frame_count == 400
    assert spins > 100000, spins
