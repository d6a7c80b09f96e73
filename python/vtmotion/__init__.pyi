"""vtmotion: human motion capture in Python (type stubs with the calls' documentation).

Frames are numbered from 0; a frame range is None (all), (begin, end), (begin, end, step) or the
command line's text "A:B[:STEP]", half-open. Positions are in the file's units, angles in degrees.
Bad file content raises ParseError (a ValueError) with the message "file:line:column: message", as the
command line prints it; bad arguments raise Error (a RuntimeError). Long work releases the GIL.
"""
from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Frames = Union[None, str, Tuple[int, int], Tuple[int, int, int], Sequence[int]]
PathT = Union[str, PathLike]

class Error(RuntimeError):
    """An invalid argument or state (not file content): bad frame range, unknown method or joint."""

class ParseError(ValueError):
    """Bad file content. str(e) is "file:line:column: message"; the parts are attributes."""

    file: str
    line: int  # 1-based, 0 = unknown
    column: int  # 1-based, 0 = unknown
    message: str

class Skeleton:
    """A flat skeleton: joints in depth-first order, parents[i] < i (-1 for a root)."""

    @property
    def joint_names(self) -> list[str]:
        """The joints' names (UTF-8; bytes that are not UTF-8 read as Windows-1252)."""
    @property
    def channel_names(self) -> list[str]:
        """One name per motion channel, "Joint.Xrotation", in the order of Motion.channels' columns."""
    @property
    def parents(self) -> npt.NDArray[np.int32]:
        """(joints,) parent index of each joint, -1 for a root."""
    @property
    def offsets(self) -> npt.NDArray[np.float64]:
        """(joints, 3) rest translation of each joint from its parent (BVH OFFSET), file units."""
    @property
    def joint_count(self) -> int: ...
    @property
    def channel_count(self) -> int: ...
    @property
    def rest_height(self) -> float:
        """The rest pose's extent along its longest axis (H), file units."""
    def find(self, name: str) -> Optional[int]:
        """The index of a joint by its name, or None."""

class Motion:
    """A skeleton with its frames of channel values (BVH units: positions in file units, rotations in degrees)."""

    @property
    def skeleton(self) -> Skeleton: ...
    @property
    def channels(self) -> npt.NDArray[np.float64]:
        """(frames, channels) channel values: a writable view of the motion's own memory (no copy).

        Assigning an array of shape (F, channel_count) replaces the frames (values must be finite)."""
    @channels.setter
    def channels(self, values: npt.ArrayLike) -> None: ...
    frame_time: float
    """Seconds per frame (> 0)."""
    @property
    def frame_count(self) -> int: ...
    @property
    def source(self) -> str:
        """The file the motion was read from (or how it was made)."""
    @property
    def root_offset(self) -> str:
        """The BVH root reading used: "replace" or "add" (see read_bvh)."""
    @property
    def warnings(self) -> list[str]:
        """Located warnings of the reader ("file:line:column: message")."""
    def positions(self, frames: Frames = None, threads: int = 0) -> npt.NDArray[np.float64]:
        """World positions of every joint, (frames, joints, 3), file units (threads: 0 = all cores)."""
    def local_rotations(self, frames: Frames = None, kind: str = "quaternion") -> npt.NDArray[np.float64]:
        """Each joint's local rotation from its channels: kind "quaternion" gives (frames, joints, 4) as
        (x, y, z, w) (scipy's and glTF's order), "matrix" gives (frames, joints, 3, 3). The world rotation
        of a joint is its parent's times its own; its world position its parent's plus the parent's world
        rotation times its translation (OFFSET, or the position channels where it has them)."""
    def write(self, path: PathT, order: Optional[str] = None, frames: Frames = None, sanitize_names: bool = False,
              keep_position_channels: bool = False) -> None:
        """Writes BVH, or glTF 2.0 when the name ends in .glb or .gltf, atomically (a temporary file renamed).
        order ("ZXY", ...) rewrites every joint's rotation channels, sanitize_names replaces ':' and '.' in
        names (three.js), keep_position_channels keeps every joint's position channels (what `retarget`
        writes, so the result drops into the target rig): all concern BVH only. The same files as
        `vtmotion convert IN -o path`."""
    def bvh_text(self, order: Optional[str] = None, frames: Frames = None, sanitize_names: bool = False,
                 keep_position_channels: bool = False) -> str:
        """The BVH text write() would write."""
    def gltf_bytes(self, frames: Frames = None, binary: bool = True) -> bytes:
        """The glTF 2.0 asset (GLB when binary, else JSON text) write() would write for .glb/.gltf."""
    def copy(self) -> Motion:
        """An independent copy."""

def read_bvh(path: PathT, root_offset: str = "auto") -> Motion:
    """Reads a BVH file. root_offset: "replace" (the root's position channels replace its OFFSET),
    "add" (OFFSET + channels, three.js's reading) or "auto" (the command line's default). Raises ParseError."""

def parse_bvh(text: str, name: str = "<string>", root_offset: str = "auto") -> Motion:
    """Parses BVH text; `name` is used in error locations."""

def read_asf_amc(asf: PathT, amc: PathT, frame_time: float = 1.0 / 120.0) -> Motion:
    """Reads an ASF skeleton and its AMC motion as a BVH-style skeleton and motion (what
    `vtmotion convert SKELETON.asf MOTION.amc -o OUT.bvh` writes). Raises ParseError."""

def vector_torsion(motion: Motion, table: str = "rule", frames: Frames = None, profile: Optional[str] = None,
                   threads: int = 0) -> dict[str, Any]:
    """The vector-torsion angles of every joint and frame (as `vtmotion angles`).

    Returns {"joints": names (K), "references": [[r1, r2, r3] names] (K), "zeta": (F, K) degrees in [0, 180],
    "omega": (F, K) degrees in [0, 360), NaN where undefined, "first_frame", "step", "profile"}.
    table: "rule" (the paper's rule, paper joints first), "canonical" (the well-conditioned table), "paper"
    (the paper's Table I) or "analysed", as `vtmotion angles --table`."""

def check(motion: Motion, model: Optional[PathT] = None, worst: int = 5, profile: Optional[str] = None,
          mass: float = 0.995, smoothing: float = 2.0, trajectories: bool = False,
          table: str = "conditioned") -> dict[str, Any]:
    """Checks a motion against a region model (default: the shipped model of `table`, "conditioned" or
    "paper"; $VTMOTION_MODEL wins): the same figures as `vtmotion check MOTION --json`. Each entry of
    "joints" has joint, rig_joint, frames, outside_frames, undefined_frames, zeta_only_frames, outside_share,
    max_distance_deg, worst (frame, zeta, omega, distance_deg) and, with trajectories=True, "trajectory":
    (F, 2) calibrated (zeta, omega) per frame; "whole_body_partial" says whether paper joints were left out."""

def region(joint: str, model: Optional[PathT] = None, mass: float = 0.995, smoothing: float = 2.0,
           table: str = "conditioned") -> dict[str, Any]:
    """A joint's feasible region in a model (canonical name, e.g. "LeftForeArm"): {"counts": (Z, W) learned
    histogram, "smoothed": (Z, W), "inside": (Z, W) bool, "bin_deg", "references", "share_of_sphere"}; row z
    covers zeta [z, z+1) * bin_deg, column w omega [w, w+1) * bin_deg."""

def retarget(source: Motion, target: Optional[Motion] = None, scale: Optional[str] = None, method: str = "vt",
             frames: Frames = None, weights: Optional[str] = None, hands: str = "relative", contacts: bool = True,
             model: Optional[PathT] = None, map: Optional[str] = None,
             source_map: Optional[str] = None) -> Tuple[Motion, dict[str, Any]]:
    """Retargets a motion onto another body: target= a Motion whose skeleton is the body, or scale= the
    source scaled by segment ("thigh=1.4,shin=0.8", "legs=1.2"). method "vt" (feasible regions), "ik" or
    "copy"; weights "contact=3000,feasibility=10"; hands "relative" or "absolute"; contacts=False plants no
    feet; map/source_map a built-in profile name or a profile JSON file. Returns (motion, summary): the
    summary has the keys of `vtmotion retarget --summary` except source/output file names and the outside
    shares (check() the source and result for those). The motion is the one the command writes:
    motion.write(path, keep_position_channels=True) gives its file."""

def sample(skeleton: Motion, count: int = 100, seed: int = 1, method: str = "vt", model: Optional[PathT] = None,
           threads: int = 1, reject: bool = True, feet_on_floor: bool = True, random_heading: bool = False,
           max_attempts: int = 1000, density_power: float = 1.0,
           profile: Optional[str] = None) -> Tuple[Motion, dict[str, Any]]:
    """Random natural postures on `skeleton`'s rig (as `vtmotion sample --skeleton FILE --count N --seed S`,
    the same postures for the same seed and thread count): method "vt" draws every joint from its region (reject:
    redraw postures outside or intersecting themselves) or "uniform" (uniform Euler angles). Returns (postures as
    a Motion of `count` frames, counts of draws and redraws)."""

def score(source: Motion, output: Motion, target: Optional[Motion] = None, model: Optional[PathT] = None,
          use_model: bool = True, time_offset: Optional[float] = None) -> dict[str, Any]:
    """The retargeting quality of `output` against `source` from the two motions only (as
    `vtmotion score SOURCE OUTPUT --json`): contacts, plant drift, foot sliding, floor, end effectors, bone
    lengths, pose fidelity, outside share (use_model), jerk. time_offset None searches it."""
