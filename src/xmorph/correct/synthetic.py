"""Clean synthetic gaits and retargeter-like artifacts, to develop and test the corrector without a
retargeter: :func:`clean_gait` (feet planted exactly during stance, by IK on the robot's FK) and
:func:`corrupt` (root jitter → foot skating, slow height offsets → penetration and floating, joint jitter)."""

from __future__ import annotations

import math

import numpy as np
import torch

from xmorph.motion.clip import MotionClip


def _phases(feet_xy: np.ndarray) -> np.ndarray:
    """Gait phase offset per foot: diagonal pairs (trot) for 4 feet, alternating tripods for 6."""
    order = np.argsort(-feet_xy[:, 0], kind="stable")
    rank = np.empty(len(order), dtype=int)
    rank[order] = np.arange(len(order)) // 2
    left = (feet_xy[:, 1] > 0).astype(int)
    return 0.5 * ((rank + left) % 2)


def _leg_joints(spec, fk, default: torch.Tensor) -> torch.Tensor:
    """Bool [n]: joints that move some foot."""
    base = fk(default[None]).pos[0]
    moved = []
    for j in range(spec.num_joints):
        q = default.clone()
        q[j] += 0.1
        moved.append(bool((fk(q[None]).pos[0] - base).norm(dim=-1).max() > 1e-5))
    return torch.tensor(moved)


def clean_gait(spec, *, speed: float = 0.5, heading: float = 0.0, seconds: float = 4.0, fps: float = 30.0,
               period: float = 0.6, duty: float = 0.6, step_height: float = 0.06, name: str = "gait",
               arm_amplitude: float = 0.3) -> MotionClip:
    """A straight walk at ``speed`` (m/s) along ``heading`` (rad) with planted stance feet.

    One gait cycle is solved by IK in the body frame (root level at the nominal height, stance feet moving
    back at ``speed``, swing feet on a ``step_height`` arc) and tiled; joints that move no foot (an arm)
    follow a slow sinusoid of ``arm_amplitude`` rad about the default pose, inside their limits.
    """
    from xmorph.kinematics import ForwardKinematics

    fk = ForwardKinematics(spec, frames=list(spec.feet), dtype=torch.float64)
    default = torch.as_tensor(spec.default_pose, dtype=torch.float64)
    lo, hi = (torch.as_tensor(spec.joint_limits[:, i], dtype=torch.float64) for i in (0, 1))
    root = torch.tensor([0.0, 0.0, spec.nominal_base_height], dtype=torch.float64)
    ident = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=torch.float64)
    feet0 = fk(default[None], root[None], ident[None]).pos[0]                       # [K, 3]
    n_cycle = max(4, round(period * fps))
    phase = (torch.arange(n_cycle, dtype=torch.float64)[:, None] / n_cycle
             + torch.as_tensor(_phases(feet0[:, :2].numpy()))[None]) % 1.0          # [N, K]
    stride = speed * duty * period
    stance = phase < duty
    s_st = phase / duty
    s_sw = (phase - duty) / (1 - duty)
    smooth = 0.5 * (1 - torch.cos(math.pi * s_sw.clamp(0, 1)))          # zero speed at lift-off and touch-down
    dx = torch.where(stance, stride * (0.5 - s_st), stride * (smooth - 0.5))
    dz = torch.where(stance, torch.zeros_like(phase), step_height * torch.sin(math.pi * s_sw.clamp(0, 1)))
    target = feet0[None] + torch.stack([dx, torch.zeros_like(dx), dz], -1)          # [N, K, 3]
    q = default.expand(n_cycle, -1).clone().requires_grad_(True)
    opt = torch.optim.LBFGS([q], max_iter=60, line_search_fn="strong_wolfe")
    rootn, identn = root.expand(n_cycle, 3), ident.expand(n_cycle, 4)

    def closure():
        opt.zero_grad()
        err = ((fk(q, rootn, identn).pos - target) ** 2).sum() + 1e-6 * ((q - default) ** 2).sum()
        err.backward()
        return err

    opt.step(closure)
    q_cycle = torch.maximum(torch.minimum(q.detach(), hi), lo)
    frames = int(round(seconds * fps)) + 1
    t = torch.arange(frames, dtype=torch.float64)
    joint_pos = q_cycle[t.long() % n_cycle]
    free = ~_leg_joints(spec, fk, default)
    if free.any():
        wave = arm_amplitude * torch.sin(2 * math.pi * 0.4 * t / fps)[:, None] * torch.ones(int(free.sum()))
        joint_pos[:, free] = torch.maximum(torch.minimum(default[free] + wave, hi[free]), lo[free])
    dist = speed * t / fps
    root_pos = torch.stack([dist * math.cos(heading), dist * math.sin(heading),
                            torch.full_like(dist, spec.nominal_base_height)], -1)
    root_quat = torch.tensor([math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2)]).expand(frames, 4)
    return MotionClip.from_arrays(joint_pos, root_pos, root_quat, robot=spec.name, joint_names=spec.joint_names,
                                  fps=fps, name=name, meta={"synthetic": "clean_gait", "speed": speed})


def corrupt(clip: MotionClip, seed: int = 0, *, root_jitter: float = 0.01, speed_error: float = 0.1,
            joint_drift: float = 0.12, height_offset: tuple[float, float] = (-0.08, 0.04), height_wave: float = 0.02,
            joint_jitter: float = 0.015, name: str | None = None) -> MotionClip:
    """``clip`` with retargeter-like artifacts (all amplitudes in m / rad, drawn per clip from ``seed``):

    - root xy wobble of ``root_jitter`` m at 2–3 Hz and a root speed error of up to ±``speed_error`` (relative)
      → planted feet slide (foot skating);
    - a slow joint drift of ``joint_drift`` rad (0.5–1.2 Hz, random phase per joint) → planted feet slide;
    - a constant height offset in ``height_offset`` plus a slow wave of ``height_wave`` m → penetration or
      floating;
    - joint noise of ``joint_jitter`` rad (one smoothing pass) → joint-acceleration spikes.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(clip.num_frames) / clip.fps
    q = clip.joint_pos.double().numpy().copy()
    p = clip.root_pos.double().numpy().copy()
    start = p[:1].copy()
    scale = 1.0 + rng.uniform(-speed_error, speed_error)
    p[:, :2] = start[:, :2] + (p[:, :2] - start[:, :2]) * scale
    for axis in (0, 1):
        f, phi = rng.uniform(2.0, 3.0), rng.uniform(0, 2 * np.pi)
        p[:, axis] += root_jitter * rng.uniform(0.5, 1.0) * np.sin(2 * np.pi * f * t + phi)
    freq, phase = rng.uniform(0.5, 1.2, q.shape[1]), rng.uniform(0, 2 * np.pi, q.shape[1])
    q += joint_drift * rng.uniform(0.3, 1.0, q.shape[1]) * np.sin(2 * np.pi * freq * t[:, None] + phase)
    offset = rng.uniform(*height_offset)
    p[:, 2] += offset + height_wave * np.sin(2 * np.pi * rng.uniform(0.2, 0.5) * t + rng.uniform(0, 2 * np.pi))
    noise = rng.normal(0.0, joint_jitter, q.shape)
    noise[1:-1] = 0.25 * noise[:-2] + 0.5 * noise[1:-1] + 0.25 * noise[2:]
    q += noise
    return MotionClip.from_arrays(q, p, clip.root_quat.double().numpy(), robot=clip.robot,
                                  joint_names=clip.joint_names, fps=clip.fps, name=name or f"{clip.name}_raw",
                                  meta={**clip.meta, "corrupted": {"seed": seed, "height_offset": offset,
                                                                   "speed_scale": scale}})


def synthetic_set(spec, count: int = 8, seed: int = 0, seconds: float = 4.0, fps: float = 30.0,
                  max_speed: float | None = None) -> tuple[list[MotionClip], list[MotionClip]]:
    """(clean, corrupted) lists of ``count`` gaits at varied speeds, headings and step heights."""
    rng = np.random.default_rng(seed)
    top = max_speed if max_speed is not None else (0.9 if spec.nominal_base_height < 0.4 else 1.2)
    clean, raw = [], []
    for i in range(count):
        c = clean_gait(spec, speed=float(rng.uniform(0.2, top)), heading=float(rng.uniform(-np.pi, np.pi)),
                       seconds=seconds, fps=fps, period=float(rng.uniform(0.5, 0.8)),
                       step_height=float(rng.uniform(0.04, 0.08)), name=f"{spec.name}_gait{i:02d}")
        clean.append(c)
        raw.append(corrupt(c, seed=seed * 1000 + i, name=c.name))
    return clean, raw
