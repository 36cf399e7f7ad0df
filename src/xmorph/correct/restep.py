"""Re-stepping: plant the stance feet of a locomotion reference with a gait clock; the root motion is kept.

The corrector network cleans contacts frame by frame, but a reference whose legs barely step (every foot
near the floor gliding with the body at about the root's speed) has no stance phase to clean. Re-stepping
keeps the reference's root trajectory (position and orientation, so its velocity and yaw-rate intent) and
rebuilds the legs the way the motion synthesizer builds its gaits (:mod:`xmorph.motion.synth.plan`): a gait
clock runs while the root moves, each stance foot stays planted where the reference has it at mid-stance (on
the floor), swing feet follow a cycloid between footholds, and whole-body IK (started from the reference's
joints) gives the joint angles. Standing still, the feet stay where the reference has them mid-way.

A leg whose foot the reference holds above ``hold_height`` for ``hold_time`` or longer (a raised, waving or
reaching limb, not a step) keeps the reference's joints there, blended in and out over ``blend`` s; so do
joints that move no foot (arms).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from pytorch_kinematics.transforms import quaternion_to_matrix as quat_to_matrix

from xmorph.errors import SpecError, XMorphError, closest
from xmorph.motion.clip import MotionClip
from xmorph.motion.summary import yaw
from xmorph.motion.synth.behaviours import default_gait
from xmorph.motion.synth.core import single_thread
from xmorph.motion.synth.gaits import get_gait
from xmorph.motion.synth.ik import solve_ik
from xmorph.motion.synth.kinematics import DTYPE
from xmorph.motion.synth.morphology import analyse
from xmorph.motion.synth.plan import Segment, contact_schedule, point_targets, smoothstep, true_runs
from xmorph.motion.synth.quality import foot_positions
from xmorph.spec.config import apply_mapping


@dataclass
class RestepConfig:
    """A recipe's ``restep:`` section (applied by the ``correct`` stage after the corrector network when
    ``enabled``). Speeds in m/s, rates in rad/s, heights in m, times in s."""

    enabled: bool = False
    gait: str | None = None           # a gait of xmorph.motion.synth.gaits; None: the robot's default
    move_speed: float = 0.15          # the gait clock runs while the root moves faster than this ...
    move_yaw_rate: float = 0.3        # ... or turns faster than this
    min_still: float = 0.5            # shorter pauses keep stepping
    min_move: float = 0.4             # shorter moves (a weight shift) do not step
    hold_height: float = 0.05         # a foot held above this for hold_time or longer keeps the reference's leg
    hold_time: float = 0.6
    swing_height: float | None = None  # None: the synthesizer's (0.15 × leg length)
    blend: float = 0.2                # ramp between re-stepped and held legs
    min_period: float = 0.5           # the gait cycle shortens (down to this × the natural one) for long strides

    @classmethod
    def from_mapping(cls, mapping, file: str = "<recipe>", key: str = "restep") -> "RestepConfig":
        """The recipe's ``restep:`` section, checked (unknown keys and out-of-range values name the key)."""
        cfg = apply_mapping(cls(), mapping, file, key)
        for name in ("move_speed", "move_yaw_rate", "min_still", "min_move", "hold_height", "hold_time", "blend"):
            if getattr(cfg, name) < 0:
                raise SpecError(file, f"{key}.{name}", f"must be ≥ 0, got {getattr(cfg, name)!r}")
        if not 0 < cfg.min_period <= 1:
            raise SpecError(file, f"{key}.min_period", f"must be in (0, 1], got {cfg.min_period!r}",
                            "the shortest gait cycle as a fraction of the natural one, e.g. 0.5")
        if cfg.gait is not None:
            from xmorph.motion.synth.gaits import GAITS

            if cfg.gait not in GAITS:
                raise SpecError(file, f"{key}.gait", f"unknown gait {cfg.gait!r}", closest(cfg.gait, list(GAITS)))
        return cfg


def restep_gait(spec, cfg: RestepConfig):
    """(the robot's :class:`~xmorph.motion.synth.morphology.Morphology`, the gait name re-stepping uses: ``cfg.gait``
    or the robot's default); raises for a robot without feet or a gait its legs cannot walk."""
    morph = analyse(spec)
    if spec.fixed_base or not morph.contacts:
        raise XMorphError(f"restep: robot {spec.name!r} has no feet — set `restep: {{enabled: false}}` for this task")
    gait = cfg.gait or default_gait(morph)
    try:
        get_gait(gait, morph)
    except XMorphError as exc:
        raise XMorphError(f"restep.gait: {exc} — set restep.gait to one of them in the recipe") from None
    return morph, gait


def cycle_period(speed: float, morph, gait: str, cfg: RestepConfig, raised: float = 0.0) -> float:
    """The gait cycle (s) for walking at ``speed`` (m/s): the gait's natural one, shortened when a stance at that
    speed would outrun the robot's stride (down to ``cfg.min_period`` × the natural one). ``raised`` (m): the body
    above its nominal height, which shortens the stride as the synthesizer's planner has it."""
    g = get_gait(gait, morph)
    nominal = g.period * morph.reach["period"]
    duty = g.duty(morph.rows)
    stride = 2 * morph.reach["foot_x"] * (1.0 - min(max(raised, 0.0) / max(morph.reach["height_max"], 1e-9), 0.9))
    period = nominal if speed * duty * nominal <= stride else stride / (speed * duty)
    return max(period, cfg.min_period * nominal)


def _moving(frame: np.ndarray, fps: float, cfg: RestepConfig) -> tuple[np.ndarray, np.ndarray]:
    """[T] bool: the root moves or turns (moves shorter than ``min_move`` dropped, then pauses shorter than
    ``min_still`` filled), and the local velocity [T, 2] (m/s, heading frame)."""
    width = max(1, int(round(0.2 * fps)))                                   # 0.2 s moving average
    kernel = np.ones(width) / width
    vel = np.gradient(frame, 1.0 / fps, axis=0)
    vel = np.stack([np.convolve(vel[:, k], kernel, mode="same") for k in range(3)], -1)
    c, s = np.cos(frame[:, 2]), np.sin(frame[:, 2])
    local = np.stack([c * vel[:, 0] + s * vel[:, 1], -s * vel[:, 0] + c * vel[:, 1]], -1)
    moving = (np.linalg.norm(local, axis=-1) > cfg.move_speed) | (np.abs(vel[:, 2]) > cfg.move_yaw_rate)
    for a, b in true_runs(moving):
        if (b - a) / fps < cfg.min_move:
            moving[a:b] = False
    for a, b in true_runs(~moving):
        if 0 < a and b < len(moving) and (b - a) / fps < cfg.min_still:
            moving[a:b] = True
    return moving, local


def _segments(moving: np.ndarray, local: np.ndarray, fps: float, morph, gait: str, cfg: RestepConfig):
    """Runs of ``moving`` as synthesizer segments; a moving one gets a cycle short enough for its stride."""
    bounds = [0, *(np.flatnonzero(np.diff(moving)) + 1), len(moving)]        # runs of equal ``moving``, in order
    segments = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        if moving[a]:
            speed = float(np.percentile(np.linalg.norm(local[a:b], axis=-1), 90))
            segments.append(Segment((b - a) / fps, gait, period=cycle_period(speed, morph, gait, cfg)))
        else:
            segments.append(Segment((b - a) / fps, None))
    return segments, np.array(bounds[:-1]) / fps


def _held(heights: np.ndarray, morph, fps: float, cfg: RestepConfig) -> dict[int, np.ndarray]:
    """Contact index → [T] weight in [0, 1] of the reference's leg: 1 while the reference holds its foot up."""
    out = {}
    width = max(1, int(round(cfg.blend * fps)))
    for ci, c in enumerate(morph.contacts):
        up = np.zeros(len(heights), dtype=bool)
        for a, b in true_runs((heights[:, c.feet] > cfg.hold_height).any(-1)):
            up[a:b] = (b - a) / fps >= cfg.hold_time
        if not up.any():
            continue
        grown = np.convolve(up.astype(float), np.ones(2 * width + 1), mode="same") > 0     # dilate by blend
        out[ci] = np.clip(np.convolve(grown.astype(float), np.ones(width) / width, mode="same"), 0.0, 1.0)
    return out


def _follow_reference(targets: np.ndarray, stance: np.ndarray, index: list[int], reference: np.ndarray) -> None:
    """Shift one contact's targets [T, P, 3] in xy so that each stance run is planted where the reference's
    points [T, P, 3] are at its middle frame; swings blend from one foothold's shift to the next."""
    T = len(stance)
    shift = np.zeros((T, len(index), 2))
    for a, b in true_runs(stance):
        mid = (a + b - 1) // 2
        shift[a:b] = reference[mid, index, :2] - targets[mid, index, :2]
    for a, b in true_runs(~stance):
        start = shift[a - 1] if a > 0 else (shift[b] if b < T else 0.0)
        end = shift[b] if b < T else start
        u = smoothstep((np.arange(a, b) - (a - 1)) / (b - a + 1))[:, None, None]
        shift[a:b] = start + u * (end - start)
    targets[:, index, :2] += shift


def restep_clip(clip: MotionClip, spec, cfg: RestepConfig | None = None) -> MotionClip:
    """``clip`` with re-stepped legs (same root, frames and fps).

    ``meta['restep']`` holds the gait, the share of frames stepping (``moving_fraction``), of leg-frames in
    stance and of leg-frames that keep the reference's joints (``held_fraction``), and the IK's p95 miss (mm).
    """
    cfg = cfg or RestepConfig()
    clip.check_robot(spec)
    morph, gait = restep_gait(spec, cfg)
    fps, T = float(clip.fps), clip.num_frames
    q_ref = clip.joint_pos.to(DTYPE)
    root_pos = clip.root_pos.to(DTYPE).numpy()
    rot = quat_to_matrix(clip.root_quat.to(DTYPE)).numpy()
    frame = np.concatenate([root_pos[:, :2], yaw(clip.root_quat.to(DTYPE).numpy())[:, None]], -1)
    with single_thread():
        points = foot_positions(clip, spec)                                    # [T, P, 3] the reference's
    heights = points[..., 2] - morph.stance_height
    swing = cfg.swing_height if cfg.swing_height is not None else morph.reach["swing_height"]
    held = _held(heights, morph, fps, cfg)

    moving, local = _moving(frame, fps, cfg)
    segments, starts = _segments(moving, local, fps, morph, gait, cfg)
    for seg in segments:
        seg.swing_height = swing if seg.gait else None
    t = np.arange(T) / fps
    seg_of = np.clip(np.searchsorted(starts, t + 0.5 / fps, side="right") - 1, 0, len(segments) - 1)
    stance, swing_info = contact_schedule(segments, morph, t, seg_of, starts)
    lifted = {ci: w > 0 for ci, w in held.items()}
    for ci, window in lifted.items():
        stance[:, ci] &= ~window
    targets, weights = point_targets(segments, morph, t, frame, np.zeros((T, 6)), stance, swing_info, lifted,
                                     starts, 1.0)
    for ci, c in enumerate(morph.contacts):
        _follow_reference(targets, stance[:, ci], c.index, points)
    foot_points = {i for c in morph.contacts for i in c.index}
    weights[:, [p for p in range(len(morph.points)) if p not in foot_points]] = 0.0
    for ci, window in lifted.items():
        weights[np.ix_(window, morph.contacts[ci].index)] = 0.0

    with single_thread():
        res = solve_ik(morph.kin, torch.tensor(root_pos), torch.tensor(rot), torch.tensor(targets),
                       torch.tensor(weights), q_ref, torch.tensor(spec.joint_limits, dtype=DTYPE), q_init=q_ref)
    q = res.q
    for ci, w in held.items():
        joints = morph.contacts[ci].joints
        a = torch.tensor(w, dtype=DTYPE)[:, None]
        q[:, joints] = (1 - a) * q[:, joints] + a * q_ref[:, joints]
    if not torch.isfinite(q).all():
        raise XMorphError(f"restep: non-finite joints for clip {clip.name!r} — report this as a bug")
    miss = res.error[torch.tensor(weights > 0)]
    meta = dict(clip.meta)
    meta["restep"] = {"gait": gait, "moving_fraction": round(float(moving.mean()), 4),          # frames stepping
                      "stance_fraction": round(float(stance.mean()), 4),                        # leg-frames
                      "held_fraction": round(sum(float(w.sum()) for w in held.values()) / (T * len(morph.contacts)), 4),
                      "ik_p95_miss_mm": round(1000 * float(torch.quantile(miss, 0.95)) if len(miss) else 0.0, 3)}
    return MotionClip.from_arrays(q.to(clip.joint_pos.dtype), clip.root_pos, clip.root_quat, robot=clip.robot,
                                  joint_names=list(clip.joint_names), fps=clip.fps, name=clip.name, meta=meta)
