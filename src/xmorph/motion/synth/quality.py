"""Kinematic quality of synthesized clips, from the synthesizer's own stance schedule.

    slip_cm_s           max over stance foot-frames of the horizontal foot speed (cm/s)
    slip_mean_cm_s      mean of the same
    penetration_p95_mm  p95 over frames of the deepest foot point below its standing height (mm)
    limit_violations    number of joint-frames outside the joint range
    joint_acc_p95       p95 of |q̈| over interior frames × joints (rad/s²)
    velocity_err        max relative error of the achieved root velocity / yaw rate vs the command, over the
                        steady windows (command constant for ≥ 1 s), in the body frame
"""

from __future__ import annotations

import numpy as np
from pytorch_kinematics.transforms import quaternion_to_matrix as quat_to_matrix

from xmorph.motion.summary import yaw
from xmorph.motion.synth.kinematics import DTYPE
from xmorph.motion.synth.morphology import analyse


def foot_positions(clip, spec) -> np.ndarray:
    """[T, P] world positions of the morphology's points for a clip."""
    morph = analyse(spec)
    q = clip.joint_pos.to(DTYPE)
    return morph.kin.forward(q, clip.root_pos.to(DTYPE), quat_to_matrix(clip.root_quat.to(DTYPE))).numpy()


def measure(synthesis, spec) -> dict[str, float]:
    clip, plan = synthesis.clip, synthesis.plan
    morph = analyse(spec)
    pts = foot_positions(clip, spec)
    fps = clip.fps
    slips, pen = [], np.zeros(len(pts))
    for ci, c in enumerate(morph.contacts):
        feet = pts[:, c.feet]                                                   # [T, k, 3]
        vel = np.linalg.norm(np.diff(feet[..., :2], axis=0), axis=-1) * fps    # [T-1, k]
        both = plan.stance[1:, ci] & plan.stance[:-1, ci]
        slips.append(vel[both].reshape(-1))
        depth = morph.stance_height[c.feet][None] - feet[..., 2]
        pen = np.maximum(pen, np.maximum(depth, 0).max(-1))
    slip = np.concatenate(slips) if slips else np.zeros(1)
    q = clip.joint_pos.double().numpy()
    lo, hi = spec.joint_limits.T
    violations = int(((q < lo - 1e-6) | (q > hi + 1e-6)).sum())
    acc = np.abs(np.diff(q, 2, axis=0)) * fps * fps
    return {"slip_cm_s": 100 * float(slip.max()) if slip.size else 0.0,
            "slip_mean_cm_s": 100 * float(slip.mean()) if slip.size else 0.0,
            "penetration_p95_mm": 1000 * float(np.percentile(pen, 95)),
            "limit_violations": violations,
            "joint_acc_p95": float(np.percentile(acc, 95)) if acc.size else 0.0,
            "velocity_err": velocity_error(clip, plan)}


def velocity_error(clip, plan, window: float = 1.0) -> float:
    """Largest relative error of the achieved body-frame velocity (vx, vy) and yaw rate over steady windows."""
    fps = clip.fps
    cmd = plan.cmd
    steady = np.abs(np.diff(cmd, axis=0)).max(-1) < 1e-9
    n = int(window * fps)
    pos = clip.root_pos.double().numpy()
    heading = yaw(clip.root_quat.double().numpy())
    worst = 0.0
    start = None
    for i in range(len(steady) + 1):
        ok = i < len(steady) and steady[i] and plan.moving[i]
        if ok and start is None:
            start = i
        if not ok and start is not None:
            a, b = start, i
            start = None
            if b - a < n:
                continue
            c = cmd[a]
            dt = (b - a) / fps
            v_world = np.diff(pos[a:b + 1, :2], axis=0) * fps
            mid = (plan.frame[a:b, 2] + plan.frame[a + 1:b + 1, 2]) / 2
            ch, sh = np.cos(mid), np.sin(mid)
            v_body = np.stack([ch * v_world[:, 0] + sh * v_world[:, 1], -sh * v_world[:, 0] + ch * v_world[:, 1]], -1)
            achieved = np.array([v_body[:, 0].mean(), v_body[:, 1].mean(), (heading[b] - heading[a]) / dt])
            scale = max(np.linalg.norm(c[:2]), 1e-9)
            err_v = np.linalg.norm(achieved[:2] - c[:2]) / scale if scale > 1e-6 else 0.0
            err_w = abs(achieved[2] - c[2]) / abs(c[2]) if abs(c[2]) > 1e-6 else 0.0
            worst = max(worst, err_v if np.linalg.norm(c[:2]) > 1e-6 else 0.0, err_w)
    return float(worst)
