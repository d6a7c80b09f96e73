"""vtmotion: human motion capture in Python.

Read and write BVH (and read ASF/AMC), world positions and local rotations as numpy arrays, the
vector-torsion angles (zeta, omega) of every joint, check a motion against the feasible regions,
retarget it onto another body, sample natural postures, score a retarget. The calls are the C++
library's (python/src/module.cpp); their documentation is in __init__.pyi.

    import vtmotion
    walk = vtmotion.read_bvh("examples/02_01.bvh")
    p = walk.positions()                      # (frames, joints, 3)
    report = vtmotion.check(walk)             # per joint: frames outside its region
    body, summary = vtmotion.retarget(walk, scale="legs=1.2", frames=(0, 60))
    postures, counts = vtmotion.sample(walk, count=100)
"""
from pathlib import Path as _Path

from . import _vtmotion
from ._vtmotion import (  # noqa: F401
    Error,
    Motion,
    ParseError,
    Skeleton,
    __version__,
    check,
    parse_bvh,
    read_asf_amc,
    read_bvh,
    region,
    retarget,
    sample,
    score,
    vector_torsion,
)

# The shipped region models travel with the package; $VTMOTION_MODEL, when set, still wins.
_models = _Path(__file__).with_name("data")
if (_models / "default-model.json").is_file():
    _vtmotion._set_packaged_models(str(_models))

__all__ = ["Error", "Motion", "ParseError", "Skeleton", "__version__", "check", "parse_bvh", "read_asf_amc",
           "read_bvh", "region", "retarget", "sample", "score", "vector_torsion"]
