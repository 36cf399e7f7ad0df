"""Resampling a clip to another frame rate: linear for joints and positions, slerp for the root rotation."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from xmorph.motion.clip import MotionClip


def resample(clip: MotionClip, fps: float) -> MotionClip:
    """``clip`` at ``fps`` frames/s over the same time span (the last frame at or before the clip's end)."""
    if not 0 < fps <= 1000:
        raise ValueError(f"fps must be in (0, 1000], got {fps}")
    t_old = np.arange(clip.num_frames) / clip.fps
    t_new = np.arange(int(np.floor(clip.duration * fps + 1e-9)) + 1) / fps
    q = clip.joint_pos.double().numpy()
    p = clip.root_pos.double().numpy()
    joint_pos = np.stack([np.interp(t_new, t_old, q[:, j]) for j in range(q.shape[1])], axis=1)
    root_pos = np.stack([np.interp(t_new, t_old, p[:, k]) for k in range(3)], axis=1)
    rotations = Rotation.from_quat(clip.root_quat.double().numpy(), scalar_first=True)
    root_quat = Slerp(t_old, rotations)(t_new).as_quat(scalar_first=True)
    out = MotionClip.from_arrays(joint_pos, root_pos, root_quat, robot=clip.robot, joint_names=clip.joint_names,
                                 fps=fps, name=clip.name, meta=dict(clip.meta))
    return out.to(clip.joint_pos.dtype)
