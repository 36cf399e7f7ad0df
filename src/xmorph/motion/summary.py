"""A clip at a glance (``xmorph motion info``): length, root motion statistics, joint-limit violations, repairs."""

from __future__ import annotations

import numpy as np

from xmorph.motion.clip import MotionClip
from xmorph.motion.formats._common import LIMIT_TOL, limit_excess


def yaw(root_quat: np.ndarray) -> np.ndarray:
    """Heading (rad, unwrapped) of the root's x axis in the ground plane; quaternions [T, 4] w,x,y,z."""
    w, x, y, z = root_quat.T
    return np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def limit_report(clip: MotionClip, spec) -> list[dict]:
    """Joints leaving their range: name, worst excess (rad), fraction of frames outside; worst first."""
    clip.check_robot(spec)
    excess = limit_excess(clip.joint_pos.double().numpy(), spec)
    rows = [{"joint": j, "max_excess_rad": float(excess[:, i].max()),
             "fraction_of_frames": float((excess[:, i] > LIMIT_TOL).mean())}
            for i, j in enumerate(clip.joint_names) if excess[:, i].max() > LIMIT_TOL]
    return sorted(rows, key=lambda r: -r["max_excess_rad"])


def summarize(clip: MotionClip, spec=None) -> dict:
    """Statistics of ``clip`` (SI units; speeds from frame-to-frame differences of the root in the ground plane)."""
    from xmorph.spec import load_robot

    spec = spec or load_robot(clip.robot)
    p = clip.root_pos.double().numpy()
    step = np.linalg.norm(np.diff(p[:, :2], axis=0), axis=-1)
    speed = step * clip.fps
    yaw_rate = np.abs(np.diff(yaw(clip.root_quat.double().numpy()))) * clip.fps
    violations = limit_report(clip, spec)
    return {
        "name": clip.name,
        "robot": clip.robot,
        "frames": clip.num_frames,
        "fps": clip.fps,
        "duration_s": clip.duration,
        "root_path_length_xy_m": float(step.sum()),
        "root_speed_xy_mps": {"mean": float(speed.mean()), "p95": float(np.percentile(speed, 95)),
                              "max": float(speed.max())},
        "root_height_m": {"min": float(p[:, 2].min()), "max": float(p[:, 2].max())},
        "yaw_rate_p95_radps": float(np.percentile(yaw_rate, 95)),
        "limit_violations": violations,
        "repairs": list(clip.meta.get("repairs", [])),
        "flags": list(clip.meta.get("flags", [])),
        "filled_joints": list(clip.meta.get("filled_joints", [])),
        "source": clip.meta.get("source", ""),
        "source_format": clip.meta.get("source_format", ""),
    }
