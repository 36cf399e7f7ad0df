"""Retargeter-like artifacts on clean clips, to develop and test the corrector without a retargeter:
:func:`corrupt` (root jitter → foot skating, slow height offsets → penetration and floating, joint jitter) and
:func:`synthetic_set` (clean gaits of :mod:`xmorph.motion.synth`, planted stance feet, and their corrupted copies)."""

from __future__ import annotations

import numpy as np

from xmorph.motion.clip import MotionClip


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
    """(clean, corrupted) lists of ``count`` gaits of ``spec``'s default gait (:func:`xmorph.motion.synth.synthesize`)
    at speeds drawn in [0.2, ``max_speed``] m/s (default 0.6 × the gait's limit)."""
    from xmorph.motion.synth import synthesize
    from xmorph.motion.synth.behaviours import default_gait
    from xmorph.motion.synth.morphology import analyse
    from xmorph.motion.synth.plan import max_speed as gait_limit

    rng = np.random.default_rng(seed)
    morph = analyse(spec)
    gait = default_gait(morph)
    top = max_speed if max_speed is not None else 0.6 * gait_limit(morph, gait, 0)
    clean, raw = [], []
    for i in range(count):
        params = {"speed": float(rng.uniform(0.2, max(top, 0.2))), "yaw_rate": float(rng.uniform(-0.3, 0.3))}
        c = synthesize(spec, gait, seconds=seconds, params=params, seed=seed + i, fps=fps,
                       clip_name=f"{spec.name}_gait{i:02d}").clip
        clean.append(c)
        raw.append(corrupt(c, seed=seed * 1000 + i, name=c.name))
    return clean, raw
