"""Schedule → whole-body IK → MotionClip (with its label, commands and a quality report in ``meta``)."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np
import torch

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.synth.ik import solve_ik
from xmorph.motion.synth.kinematics import DTYPE
from xmorph.motion.synth.morphology import analyse
from xmorph.motion.synth.plan import Plan, Segment, compile_plan, root_pose

IK_WARN = 5e-3   # m: a target missed by more than this is reported


@contextlib.contextmanager
def single_thread():
    """Small-tensor IK runs fastest (and steadiest on a shared machine) with one intra-op thread."""
    old = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(old)


@dataclass
class Synthesis:
    clip: MotionClip
    plan: Plan
    max_error: float          # m, largest weighted target error
    clamps: list[str]


def rot_to_quat(r: np.ndarray) -> np.ndarray:
    """[T, 3, 3] → [T, 4] w,x,y,z (w ≥ 0)."""
    import mujoco

    out = np.zeros((len(r), 4))
    for i, m in enumerate(r):
        mujoco.mju_mat2Quat(out[i], m.reshape(-1))
    return out * np.where(out[:, :1] < 0, -1.0, 1.0)


def run_schedule(spec, segments: list[Segment], fps: float = 30.0, name: str = "", label: str = "",
                 meta: dict | None = None, swing_scale: float = 1.0) -> Synthesis:
    """Synthesize the motion of ``spec`` for a schedule of segments."""
    morph = analyse(spec)
    if spec.fixed_base or not morph.contacts:
        raise XMorphError(f"robot {spec.name!r} has no feet (fixed base): the synthesizer makes legged motion — "
                          "pick a legged robot, e.g. go2, g1, yuna, b2_z1")
    plan = compile_plan(segments, morph, fps, swing_scale=swing_scale)
    root_p, root_r = root_pose(plan.frame, plan.body, spec.nominal_base_height)
    with single_thread():
        t = len(plan.t)
        q_ref = torch.tensor(spec.default_pose, dtype=DTYPE).expand(t, -1).clone()
        res = solve_ik(morph.kin, torch.tensor(root_p), torch.tensor(root_r), torch.tensor(plan.targets),
                       torch.tensor(plan.weights), q_ref, torch.tensor(spec.joint_limits, dtype=DTYPE))
    q = res.q.numpy()
    if not np.isfinite(q).all():
        raise XMorphError(f"{spec.name}: the IK produced non-finite joints — report this schedule as a bug")
    hard = res.error * (torch.tensor(plan.weights) >= 0.5)   # soft targets (arm swing) are not reported
    max_error = float(hard.max()) if hard.numel() else 0.0
    clamps = list(plan.clamps)
    if max_error > IK_WARN:
        frame, point = np.unravel_index(int(hard.argmax()), tuple(hard.shape))
        clamps.append(f"target of {morph.points[point]} missed by {100 * max_error:.1f} cm at t = "
                      f"{plan.t[frame]:.2f} s (outside the reach of {spec.name!r}); the nearest pose is kept")
    info = dict(meta or {})
    info.update({"label": label, "generator": "xmorph.motion.synth", "clamps": clamps,
                 "ik_max_error_m": round(max_error, 6)})
    clip = MotionClip.from_arrays(q, root_p, rot_to_quat(root_r), robot=spec.name, joint_names=spec.joint_names,
                                  fps=fps, name=name, meta=info)
    return Synthesis(clip=clip, plan=plan, max_error=max_error, clamps=clamps)
