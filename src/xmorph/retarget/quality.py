"""End-effector agreement of a retargeted clip with its source (issue 5, loco-manipulation): when the source
raises or reaches with a hand, does the corresponding target limb do the same?

For each end-effector pair of the task (``task.end_effectors``: source point → target point) the point is
expressed in its robot's heading frame (world position minus the root position, rotated by −heading yaw:
x forward, y left, z up) and divided by that robot's ``nominal_base_height`` (a size unit, so a Go2 paw and
a G1 hand are comparable). Per clip the mean is removed (only the motion counts, not where the limb sits);
then, pooled over clips, the Pearson correlation of source vs target per axis (``x``, ``y``, ``z``), of all
three axes together (``xyz``: the centred 3-D trajectories flattened), the amplitude ratio
``gain`` = RMS(target) / RMS(source) of the centred, size-normalised trajectories, and ``source_rms`` (a
correlation with a source point that barely moves is noise).
"""

from __future__ import annotations

import math

import numpy as np
import torch

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.features import heading_yaw
from xmorph.motion.fk import clip_points

AXES = ("x", "y", "z")


def heading_frame_points(clip: MotionClip, spec, names: list[str]) -> np.ndarray:
    """Points ``names`` of ``clip`` in the root's heading frame, in units of ``spec.nominal_base_height`` [T, K, 3]."""
    world = clip_points(clip, spec, names, dtype=torch.float64)                     # [T, K, 3] m
    rel = world - clip.root_pos.double()[:, None, :]
    yaw = heading_yaw(clip.root_quat.double())
    c, s = torch.cos(yaw)[:, None], torch.sin(yaw)[:, None]
    local = torch.stack([c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1], rel[..., 2]], -1)
    return (local / float(spec.nominal_base_height)).numpy()


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    den = float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(a @ b / den) if den > 1e-12 else math.nan


def ee_correlation(sources: list[MotionClip], targets: list[MotionClip], task) -> dict[str, dict[str, float]]:
    """{"<source>→<target>": {x, y, z, xyz, gain}} per end-effector pair of ``task``, pooled over the clip pairs
    (``sources[i]`` retargeted is ``targets[i]``); see the module docstring."""
    if not task.end_effectors:
        raise XMorphError(f"task {task.name!r} has no end_effectors: the EE correlation needs a loco-manipulation task")
    if len(sources) != len(targets) or not sources:
        raise XMorphError(f"need matching source/target clips, got {len(sources)} and {len(targets)}")
    src_names = [p.source for p in task.end_effectors]
    dst_names = [p.target for p in task.end_effectors]
    centred = {"source": [], "target": []}
    for s, t in zip(sources, targets):
        if s.num_frames != t.num_frames:
            raise XMorphError(f"{s.name}: source has {s.num_frames} frames, its retarget {t.num_frames}")
        for side, clip, spec, names in (("source", s, task.source, src_names), ("target", t, task.target, dst_names)):
            p = heading_frame_points(clip, spec, names)
            centred[side].append(p - p.mean(0, keepdims=True))
    src, dst = np.concatenate(centred["source"]), np.concatenate(centred["target"])   # [ΣT, K, 3]
    out = {}
    for k, (a, b) in enumerate(zip(src_names, dst_names)):
        row = {axis: _pearson(src[:, k, i], dst[:, k, i]) for i, axis in enumerate(AXES)}
        row["xyz"] = _pearson(src[:, k].reshape(-1), dst[:, k].reshape(-1))
        rms_src = float(np.sqrt((src[:, k] ** 2).sum(-1).mean()))
        row["gain"] = float(np.sqrt((dst[:, k] ** 2).sum(-1).mean())) / rms_src if rms_src > 1e-12 else math.nan
        row["source_rms"] = rms_src          # how much the source point moves (robot sizes): ~0 = a still hand
        out[f"{a}→{b}"] = row
    return out


def swing_ratio(source: MotionClip, target: MotionClip, src_spec, dst_spec, window_s: float = 1.0,
                min_rms: float = 0.01) -> float:
    """Leg-swing amplitude of ``target`` relative to its ``source`` (the retargeter's ``loss.swing`` as a metric).

    Per window of ``window_s`` seconds (half-overlapping) where the source's feet move (mean path RMS of its
    foot points ≥ ``min_rms`` m): the mean over the target's feet of their path RMS (heading frame, m, window
    mean removed) over the same for the source's foot points. Returns the median over those windows (NaN if
    the source never steps). A human walk retargeted with the speed mapping should give about the mapping's
    vmax ratio (Go2: 0.9); a target that glides on still legs gives ≈ 0."""
    def rms(points: np.ndarray) -> np.ndarray:                                     # [W, K, 3] → [K]
        return np.sqrt(((points - points.mean(0, keepdims=True)) ** 2).sum(-1).mean(0))

    src = heading_frame_points(source, src_spec, list(src_spec.feet)) * float(src_spec.nominal_base_height)
    dst = heading_frame_points(target, dst_spec, list(dst_spec.feet)) * float(dst_spec.nominal_base_height)
    n = max(2, int(round(window_s * source.fps)))
    ratios = []
    for a in range(0, len(src) - n + 1, n // 2):
        s = rms(src[a: a + n]).mean()
        if s >= min_rms:
            ratios.append(rms(dst[a: a + n]).mean() / s)
    return float(np.median(ratios)) if ratios else math.nan
