"""World positions of a clip's bodies and points (feet, end-effectors) through the robot's FK."""

from __future__ import annotations

from functools import lru_cache

import torch

from xmorph.kinematics import ForwardKinematics
from xmorph.motion.clip import MotionClip


@lru_cache(maxsize=32)
def _fk(spec, frames: tuple[str, ...] | None, dtype: torch.dtype) -> ForwardKinematics:
    return ForwardKinematics(spec, frames=list(frames) if frames is not None else None, dtype=dtype)


def clip_points(clip: MotionClip, spec, names: list[str] | None = None, dtype: torch.dtype = torch.float64) -> torch.Tensor:
    """World positions [T, K, 3] (m) of bodies/sites ``names`` (default ``spec.points``) along ``clip``."""
    clip.check_robot(spec)
    names = list(spec.points if names is None else names)
    fk = _fk(spec, tuple(names), dtype)
    with torch.no_grad():
        if spec.fixed_base:
            return fk(clip.joint_pos.to(dtype)).pos
        return fk(clip.joint_pos.to(dtype), clip.root_pos.to(dtype), clip.root_quat.to(dtype)).pos
