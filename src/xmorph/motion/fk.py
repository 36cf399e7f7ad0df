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


@lru_cache(maxsize=8)
def _com(spec, feet: tuple[str, ...]):
    from xmorph.kinematics.com import CenterOfMass

    return CenterOfMass(spec, extra_frames=list(feet), dtype=torch.float64)


def clip_com(clip: MotionClip, spec, feet: list[str] | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """Centre of mass [T, 3] (m, world) along ``clip`` and the world positions [T, K, 3] of ``feet`` (default
    ``spec.feet``), from one FK pass."""
    clip.check_robot(spec)
    model = _com(spec, tuple(spec.feet if feet is None else feet))
    with torch.no_grad():
        if spec.fixed_base:
            return model(clip.joint_pos.double())
        return model(clip.joint_pos.double(), clip.root_pos.double(), clip.root_quat.double())
