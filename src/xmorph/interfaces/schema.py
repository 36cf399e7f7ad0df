"""Wire schema of streamed frames (version 1): G1 source frames in, robot reference frames out.

Fields are named as GMR's output: ``root_pos`` [3] (m, world, z up), ``root_rot`` [4] (unit quaternion,
**x, y, z, w** order as GMR writes it; xmorph converts to its internal w, x, y, z), ``dof_pos`` [n] (rad,
MJCF joint order of the robot), ``timestamp`` (s, the source's clock), plus ``seq`` (frame counter of
the source, restarting at 0 when the source restarts) and ``kind`` (``g1_frame`` | ``robot_ref``).

JSON encoding (UTF-8 object)::

    {"schema": "xmorph.stream", "version": 1, "kind": "g1_frame", "seq": 12, "timestamp": 0.4,
     "root_pos": [x, y, z], "root_rot": [x, y, z, w], "dof_pos": [...]}

Binary encoding (little endian): header ``<2sBBHId`` = magic ``b"XM"``, version u8, kind u8 (1 g1_frame,
2 robot_ref), n_dof u16, seq u32, timestamp f64 (18 bytes), then float32 root_pos[3], root_rot[4],
dof_pos[n]. A decoder tells the two apart by the first byte (``{`` or ``X``). On ZMQ each message is
two frames: the topic (``g1`` or ``ref``) and the payload.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass

import numpy as np

from xmorph.errors import XMorphError

SCHEMA = "xmorph.stream"
VERSION = 1
MAGIC = b"XM"
KINDS = {"g1_frame": 1, "robot_ref": 2}
KIND_NAMES = {v: k for k, v in KINDS.items()}
HEADER = struct.Struct("<2sBBHId")
ENCODINGS = ("json", "binary")


class MessageError(XMorphError):
    """A malformed stream message (the runtime logs it and drops the message)."""


@dataclass
class Frame:
    kind: str
    seq: int
    timestamp: float
    root_pos: np.ndarray   # [3]
    root_rot: np.ndarray   # [4] x, y, z, w
    dof_pos: np.ndarray    # [n]

    def is_finite(self) -> bool:
        return bool(math.isfinite(self.timestamp) and np.isfinite(self.root_pos).all()
                    and np.isfinite(self.root_rot).all() and np.isfinite(self.dof_pos).all())


def encode(frame: Frame, encoding: str = "binary") -> bytes:
    if encoding == "json":
        return json.dumps({"schema": SCHEMA, "version": VERSION, "kind": frame.kind, "seq": int(frame.seq),
                           "timestamp": float(frame.timestamp), "root_pos": np.asarray(frame.root_pos, float).tolist(),
                           "root_rot": np.asarray(frame.root_rot, float).tolist(),
                           "dof_pos": np.asarray(frame.dof_pos, float).tolist()}).encode()
    if encoding == "binary":
        dof = np.asarray(frame.dof_pos, np.float32)
        head = HEADER.pack(MAGIC, VERSION, KINDS[frame.kind], dof.size, int(frame.seq) & 0xFFFFFFFF, float(frame.timestamp))
        body = np.concatenate([np.asarray(frame.root_pos, np.float32), np.asarray(frame.root_rot, np.float32), dof])
        return head + body.astype("<f4").tobytes()
    raise ValueError(f"unknown encoding {encoding!r}: valid {ENCODINGS}")


def _vector(value, n: int | None, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise MessageError(f"{name} is not a list of numbers") from None
    if arr.ndim != 1 or (n is not None and arr.size != n):
        raise MessageError(f"{name} has shape {arr.shape}, expected ({n if n is not None else 'n'},)")
    return arr


def decode(data: bytes, num_dof: int | None = None) -> Frame:
    """Parse a JSON or binary message; raises :class:`MessageError` naming what is wrong."""
    if not data:
        raise MessageError("empty message")
    if data[:1] == b"{":
        try:
            obj = json.loads(data.decode())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise MessageError(f"not JSON ({exc})") from None
        if not isinstance(obj, dict) or obj.get("schema") != SCHEMA:
            raise MessageError(f"not an {SCHEMA} message")
        if obj.get("version") != VERSION:
            raise MessageError(f"schema version {obj.get('version')!r}, this runtime reads version {VERSION}")
        if obj.get("kind") not in KINDS:
            raise MessageError(f"unknown kind {obj.get('kind')!r}")
        try:
            seq, ts = int(obj["seq"]), float(obj["timestamp"])
            frame = Frame(obj["kind"], seq, ts, _vector(obj["root_pos"], 3, "root_pos"),
                          _vector(obj["root_rot"], 4, "root_rot"), _vector(obj["dof_pos"], num_dof, "dof_pos"))
        except KeyError as exc:
            raise MessageError(f"missing field {exc}") from None
        except (TypeError, ValueError, OverflowError) as exc:
            raise MessageError(f"bad field ({exc})") from None
    elif data[:2] == MAGIC:
        if len(data) < HEADER.size:
            raise MessageError(f"binary message of {len(data)} bytes is shorter than the header")
        _, version, kind, n, seq, ts = HEADER.unpack_from(data)
        if version != VERSION:
            raise MessageError(f"schema version {version}, this runtime reads version {VERSION}")
        if kind not in KIND_NAMES:
            raise MessageError(f"unknown kind code {kind}")
        if len(data) != HEADER.size + 4 * (7 + n):
            raise MessageError(f"binary message of {len(data)} bytes, expected {HEADER.size + 4 * (7 + n)} for {n} dof")
        body = np.frombuffer(data, "<f4", offset=HEADER.size).astype(np.float64)
        if num_dof is not None and n != num_dof:
            raise MessageError(f"dof_pos has {n} values, expected {num_dof}")
        # float32 values summed in float64 cannot overflow: the sum is finite iff every value is
        if not (math.isfinite(ts) and math.isfinite(body.sum())):
            raise MessageError("non-finite value (NaN/Inf)")
        rot = body[3:7]
        norm = math.sqrt(float(rot @ rot))
        if norm < 1e-6:
            raise MessageError("root_rot is a zero quaternion")
        rot /= norm
        return Frame(KIND_NAMES[kind], seq, ts, body[:3], rot, body[7:])
    else:
        raise MessageError(f"unknown encoding (first bytes {data[:4]!r})")
    if not frame.is_finite():
        raise MessageError("non-finite value (NaN/Inf)")
    norm = float(np.linalg.norm(frame.root_rot))
    if norm < 1e-6:
        raise MessageError("root_rot is a zero quaternion")
    frame.root_rot = frame.root_rot / norm
    return frame
