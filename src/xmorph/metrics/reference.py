"""Reference quality of a robot motion (the paper's Table 1), from FK foot positions; see ``docs/metrics.md``.

Per clip, with h[t,k] the height of foot k's contact surface above the ground (m), u[t,k] its horizontal
speed (m/s), N = {(t,k): h ≤ near_ground_height} and C = {(t,k): h ≤ contact_height and u ≤ contact_speed}:

    root_speed_p95      p95 over frames of ‖v_root,xy‖                                   m/s
    foot_slip           mean over N of u                                                 cm/s
    penetration_p95     p95 over frames of max(0, −min_k h[t,k])                         cm
    contact_height_err  mean over C of |h|                                               cm
    floating_err        mean over C of max(h, 0)                                         cm
    joint_acc_p95       p95 over interior frames × joints of |q̈|                         rad/s²

Also (extra): ``airborne_fraction``, the share of frames in which no foot is within ``near_ground_height`` of the
ground — a walking reference that hovers (every foot up while the base glides) scores a low ``foot_slip``, since
no foot is near the ground, yet no robot standing on a floor can execute it. ``unbalanced_fraction``: the share
of still frames (root slower than ``still_speed`` and ``still_yaw_rate``) whose centre of mass is not strictly
inside the support polygon of the feet near the ground (fewer than three such feet count as unbalanced) — a
standing reference that lifts a paw without shifting its weight, which no robot can hold.

Several clips are pooled sample by sample (frame-weighted): :func:`reference_metrics_batch`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from xmorph.metrics.common import foot_track, mean, percentile, second_derivative, time_derivative, yaw_rate
from xmorph.metrics.params import MetricsError, ReferenceMetricParams
from xmorph.motion.clip import MotionClip

REFERENCE_UNITS = {
    "root_speed_p95": "m/s", "foot_slip": "cm/s", "penetration_p95": "cm", "contact_height_err": "cm",
    "floating_err": "cm", "joint_acc_p95": "rad/s^2",
}


@dataclass
class ReferenceSamples:
    """The samples behind the reference metrics of one clip (SI units), kept so that clips can be pooled."""

    root_speed: np.ndarray          # [T] m/s: horizontal root speed of every frame
    near_ground_speed: np.ndarray   # [|N|] m/s: horizontal speed of every near-ground foot-frame
    penetration: np.ndarray         # [T] m: depth of the deepest foot below the ground per frame, 0 when none is
    contact_height: np.ndarray      # [|C|] m: signed height of every in-contact foot-frame
    joint_acc: np.ndarray           # [(T − 2)·n] rad/s²: |q̈| of every joint at every interior frame
    airborne: np.ndarray            # [T] bool: no foot near the ground in that frame
    still_margin: np.ndarray        # [S] m: CoM support margin of every still frame, NaN with < 2 feet near the ground
    frames: int
    foot_frames: int                # T · K

    @staticmethod
    def pool(parts: list["ReferenceSamples"]) -> "ReferenceSamples":
        """All samples of ``parts`` together (so every frame / foot-frame of every clip weighs the same)."""
        if not parts:
            raise MetricsError("no clips to aggregate")
        cat = lambda key: np.concatenate([getattr(p, key) for p in parts])
        return ReferenceSamples(cat("root_speed"), cat("near_ground_speed"), cat("penetration"), cat("contact_height"),
                                cat("joint_acc"), cat("airborne"), cat("still_margin"), sum(p.frames for p in parts),
                                sum(p.foot_frames for p in parts))


def reference_samples(clip: MotionClip, spec, params: ReferenceMetricParams | None = None) -> ReferenceSamples:
    """FK of ``clip`` on ``spec`` → the per-frame / per-foot-frame samples the reference metrics summarise."""
    params = params or ReferenceMetricParams()
    clip.check_robot(spec)
    if spec.fixed_base:
        raise MetricsError(f"robot {spec.name!r} has a fixed base: reference metrics need a legged robot with feet")
    root_velocity = time_derivative(clip.root_pos.double(), clip.dt)                # [T, 3] m/s
    root_speed = root_velocity[:, :2].norm(dim=-1)                                   # [T]
    feet = foot_track(clip, spec, params)                                            # heights, speeds [T, K]
    near_ground_speed = feet.speed[feet.near_ground]
    penetration = (-feet.height.min(dim=1).values).clamp(min=0.0)                   # [T] m
    in_contact = (feet.height <= params.contact_height) & (feet.speed <= params.contact_speed)
    contact_height = feet.height[in_contact]
    joint_acc = second_derivative(clip.joint_pos.double(), clip.dt).abs().reshape(-1)
    airborne = ~feet.near_ground.any(dim=1)                                          # [T]
    still = (root_speed < params.still_speed) & (yaw_rate(clip).abs() < params.still_yaw_rate)
    as_np = lambda t: t.detach().cpu().numpy().astype(np.float64)
    return ReferenceSamples(as_np(root_speed), as_np(near_ground_speed), as_np(penetration), as_np(contact_height),
                            as_np(joint_acc), airborne.cpu().numpy(), as_np(_still_margin(clip, spec, feet, still)),
                            clip.num_frames, int(feet.height.numel()))


def _still_margin(clip: MotionClip, spec, feet, still: torch.Tensor) -> torch.Tensor:
    """[S] support margin (m) of the centre of mass on the ``still`` frames (:func:`support_margin`)."""
    from xmorph.kinematics.com import support_order
    from xmorph.motion.contact_terms import support_margin
    from xmorph.motion.fk import clip_com

    if not still.any():
        return torch.zeros(0, dtype=torch.float64)
    com, foot_pos = clip_com(clip, spec)
    order = support_order(spec, spec.feet)
    return support_margin(com[still, :2], foot_pos[still][:, order, :2], feet.near_ground[still][:, order])


def summarise_reference(samples: ReferenceSamples) -> dict[str, float]:
    """The Table-1 metrics (units in :data:`REFERENCE_UNITS`) of ``samples``; NaN where a set is empty."""
    cm = 100.0
    return {
        "root_speed_p95": percentile(samples.root_speed),
        "foot_slip": cm * mean(samples.near_ground_speed),
        "penetration_p95": cm * percentile(samples.penetration),
        "contact_height_err": cm * mean(np.abs(samples.contact_height)),
        "floating_err": cm * mean(np.maximum(samples.contact_height, 0.0)),
        "joint_acc_p95": percentile(samples.joint_acc),
        "frames": samples.frames,
        "near_ground_fraction": samples.near_ground_speed.size / samples.foot_frames,
        "contact_fraction": samples.contact_height.size / samples.foot_frames,
        "airborne_fraction": float(samples.airborne.mean()) if samples.airborne.size else math.nan,
        "still_fraction": samples.still_margin.size / samples.frames if samples.frames else math.nan,
        "unbalanced_fraction": float((~(samples.still_margin > 0)).mean()) if samples.still_margin.size else math.nan,
    }


def reference_metrics(clip: MotionClip, spec, params: ReferenceMetricParams | None = None) -> dict[str, float]:
    """Reference quality of one clip on robot ``spec`` (its feet, FK and joint order)."""
    return summarise_reference(reference_samples(clip, spec, params))


def reference_metrics_batch(clips: list[MotionClip], spec=None, params: ReferenceMetricParams | None = None
                            ) -> dict[str, float]:
    """Reference quality of several clips pooled frame by frame (a long clip weighs more than a short one).

    ``spec`` is one robot for all clips; ``None`` loads each clip's own robot (``clip.robot``).
    """
    from xmorph.spec import load_robot

    parts = [reference_samples(c, spec if spec is not None else load_robot(c.robot), params) for c in clips]
    return summarise_reference(ReferenceSamples.pool(parts))


__all__ = ["REFERENCE_UNITS", "ReferenceMetricParams", "ReferenceSamples", "reference_metrics",
           "reference_metrics_batch", "reference_samples", "summarise_reference"]
