"""MotionClip: one motion of one robot, a TensorDict with batch size [T] plus its metadata.

Keys (world frame, z up, SI units, MJCF joint order):
    ``joint_pos`` [T, n] rad, ``root_pos`` [T, 3] m, ``root_quat`` [T, 4] unit quaternion w,x,y,z.
Metadata: ``robot`` (spec name), ``joint_names`` [n], ``fps`` (frames/s), ``name``, ``meta`` (free-form
dict, e.g. the text label or the importer's repairs). Saved as xmorph's own ``.npz``.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict

from xmorph.errors import XMorphError

FORMAT_VERSION = 1
MAX_FPS = 1000.0
QUAT_TOLERANCE = 1e-3  # |‖q‖ − 1| above this is an error unless the caller asks for a renormalisation


class MotionError(XMorphError):
    """A motion file or clip that is malformed; the message names the file, the field and the fix."""


@dataclass
class MotionClip:
    """A robot motion: ``data`` is a TensorDict [T] with ``joint_pos``, ``root_pos``, ``root_quat``."""

    data: TensorDict
    robot: str
    joint_names: list[str]
    fps: float
    name: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_arrays(cls, joint_pos, root_pos, root_quat, *, robot: str, joint_names: list[str], fps: float,
                    name: str = "", meta: dict | None = None, source: str = "", renormalise: bool = False) -> "MotionClip":
        """Build and validate a clip from arrays ([T, n], [T, 3], [T, 4] w,x,y,z; float64 kept as float64).

        ``source`` names the file the arrays came from (for error messages). With ``renormalise``,
        non-unit quaternions are normalised and the repair is recorded in ``meta['repairs']``.
        """
        where = source or name or robot
        arrays = {"joint_pos": joint_pos, "root_pos": root_pos, "root_quat": root_quat}
        tensors = {}
        for key, value in arrays.items():
            t = torch.as_tensor(np.asarray(value))
            if not torch.is_floating_point(t):
                t = t.to(torch.float64)
            tensors[key] = t
        n = len(joint_names)
        frames = tensors["joint_pos"].shape[0] if tensors["joint_pos"].ndim else 0
        expected = {"joint_pos": (frames, n), "root_pos": (frames, 3), "root_quat": (frames, 4)}
        for key, shape in expected.items():
            if tuple(tensors[key].shape) != shape:
                raise MotionError(f"{where}: {key} has shape {tuple(tensors[key].shape)}, expected {shape} "
                                  f"(T frames × {shape[1]}) for robot {robot!r} with {n} joints")
        if frames < 2:
            raise MotionError(f"{where}: a clip needs at least 2 frames, got {frames}")
        for key, t in tensors.items():
            bad = ~torch.isfinite(t)
            if bad.any():
                frame = int(bad.any(-1).nonzero()[0])
                raise MotionError(f"{where}: {key} has NaN/Inf at frame {frame} — fix or cut the clip there")
        if not isinstance(fps, (int, float)) or not np.isfinite(fps) or not 0 < fps <= MAX_FPS:
            raise MotionError(f"{where}: fps={fps!r} is not a frame rate — give 0 < fps ≤ {MAX_FPS:g} (e.g. --fps 30)")
        meta = dict(meta or {})
        norm = tensors["root_quat"].norm(dim=-1)
        off = (norm - 1).abs().max().item()
        if off > QUAT_TOLERANCE:
            if not renormalise or norm.min() < 1e-6:
                raise MotionError(f"{where}: root_quat is not unit (‖q‖ off by {off:.3g} at frame "
                                  f"{int((norm - 1).abs().argmax())}) — pass --renormalise to normalise it")
            meta.setdefault("repairs", []).append(f"root_quat renormalised (max |‖q‖−1| = {off:.3g})")
        tensors["root_quat"] = tensors["root_quat"] / norm.unsqueeze(-1)
        data = TensorDict(tensors, batch_size=[frames])
        return cls(data=data, robot=robot, joint_names=list(joint_names), fps=float(fps), name=name, meta=meta)

    # ------------------------------------------------------------------ accessors
    @property
    def joint_pos(self) -> torch.Tensor:
        return self.data["joint_pos"]

    @property
    def root_pos(self) -> torch.Tensor:
        return self.data["root_pos"]

    @property
    def root_quat(self) -> torch.Tensor:
        return self.data["root_quat"]

    @property
    def num_frames(self) -> int:
        return int(self.data.batch_size[0])

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return (self.num_frames - 1) / self.fps

    @property
    def dt(self) -> float:
        return 1.0 / self.fps

    def __len__(self) -> int:
        return self.num_frames

    def slice(self, start: int, stop: int) -> "MotionClip":
        """Frames ``start:stop`` as a new clip (same metadata)."""
        return MotionClip(self.data[start:stop].clone(), self.robot, list(self.joint_names), self.fps,
                          self.name, dict(self.meta))

    def to(self, dtype: torch.dtype) -> "MotionClip":
        return MotionClip(self.data.to(dtype), self.robot, list(self.joint_names), self.fps, self.name, dict(self.meta))

    def check_robot(self, spec, source: str = "") -> None:
        """Raise if this clip's joints are not ``spec``'s (names and order)."""
        if self.joint_names != spec.joint_names:
            missing = [j for j in spec.joint_names if j not in self.joint_names]
            extra = [j for j in self.joint_names if j not in spec.joint_names]
            detail = f"missing {missing}, unknown {extra}" if (missing or extra) else "same joints, other order"
            raise MotionError(f"{source or self.name}: joints do not match robot {spec.name!r} ({detail}) — "
                              "import the clip for that robot")

    def limit_violations(self, spec) -> dict[str, float]:
        """Joint name → largest excursion outside its range (rad), for joints that leave it."""
        self.check_robot(spec)
        q = self.joint_pos.double().numpy()
        lo, hi = spec.joint_limits.T
        excess = np.maximum(lo - q, q - hi).max(axis=0)
        return {j: float(e) for j, e in zip(self.joint_names, excess) if e > 1e-9}

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write xmorph's ``.npz`` atomically (temporary file + rename)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, format="xmorph", version=FORMAT_VERSION, robot=self.robot,
                         joint_names=np.array(self.joint_names), fps=self.fps, name=self.name,
                         meta=json.dumps(self.meta), **{k: v.numpy() for k, v in self.data.items()})
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the clip the permissions open() would
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    @classmethod
    def load(cls, path: str | Path) -> "MotionClip":
        """Read xmorph's ``.npz`` (see :meth:`save`)."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                if "format" not in f.files or str(f["format"]) != "xmorph":
                    raise MotionError(f"{path}: not an xmorph clip (no format=xmorph key) — "
                                      "use `xmorph motion import` for other formats")
                return cls.from_arrays(f["joint_pos"], f["root_pos"], f["root_quat"], robot=str(f["robot"]),
                                       joint_names=[str(j) for j in f["joint_names"]], fps=float(f["fps"]),
                                       name=str(f["name"]), meta=json.loads(str(f["meta"])), source=str(path))
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise MotionError(f"{path}: cannot read the clip ({exc}) — is the file truncated?") from None
