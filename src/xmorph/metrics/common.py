"""Building blocks shared by the reference and tracking metrics: finite differences, heading-frame root
velocities, foot heights above the ground and horizontal foot speeds (see ``docs/metrics.md``).

Conventions (the paper authors' where they exist): world frame z up, ground plane z = ``ground_height``
(0 by default), dt = 1/fps of the clip, SI units inside (m, rad, s); the metric functions convert to the
reported units (cm, deg) at the end. Velocities are central differences inside the clip and one-sided
differences at its two end frames (``torch.gradient``), one value per frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from xmorph.metrics.params import FootParams, MetricsError
from xmorph.motion.clip import MotionClip
from xmorph.motion.features import heading_yaw
from xmorph.motion.fk import clip_points
from xmorph.motion.rotations import wrap_angle

PERCENTILE = 95.0  # the paper's "p95"; numpy's default (linear) interpolation between order statistics
SPHERE_MATCH_TOLERANCE = 1e-3  # m: a collision sphere whose centre is this close to a foot point is that foot


# ---------------------------------------------------------------------------------------------- time derivatives
def time_derivative(x: torch.Tensor, dt: float) -> torch.Tensor:
    """d x / dt along dim 0 [T, ...]: central differences inside, one-sided at the two ends."""
    return torch.gradient(x, spacing=dt, dim=0)[0]


def second_derivative(x: torch.Tensor, dt: float) -> torch.Tensor:
    """d² x / dt² [T − 2, ...] at the interior frames: (x[t+1] − 2 x[t] + x[t−1]) / dt² (exact for a parabola)."""
    return (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2


def unwrapped_yaw(clip: MotionClip) -> torch.Tensor:
    """Heading yaw [T] (rad) of the root, made continuous (no 2π jumps) by summing wrapped frame-to-frame steps."""
    yaw = heading_yaw(clip.root_quat.double())
    steps = wrap_angle(yaw[1:] - yaw[:-1])
    return torch.cat([yaw[:1], yaw[:1] + torch.cumsum(steps, 0)])


def yaw_rate(clip: MotionClip) -> torch.Tensor:
    """Root yaw rate ω_z [T] (rad/s), the time derivative of the unwrapped heading yaw."""
    return time_derivative(unwrapped_yaw(clip), clip.dt)


def local_root_velocity(clip: MotionClip) -> torch.Tensor:
    """Root linear velocity [T, 3] (m/s) in the local heading frame: x forward, y left, z up (world z)."""
    v = time_derivative(clip.root_pos.double(), clip.dt)
    yaw = heading_yaw(clip.root_quat.double())
    c, s = torch.cos(yaw), torch.sin(yaw)
    return torch.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], v[:, 2]], dim=-1)


# ---------------------------------------------------------------------------------------------- feet
def foot_contact_offsets(spec) -> np.ndarray:
    """Per foot point of ``spec.feet`` [K]: its height (m) above the floor when that foot rests on a flat floor."""
    return contact_offsets(spec, spec.feet)


def contact_offsets(spec, names) -> np.ndarray:
    """Per point of ``names`` (sites or bodies of ``spec``) [K]: its height (m) above a flat floor it rests on.

    A point that is the centre of a collision sphere of its own body (Go2, B2, Yuna feet) sits one radius above
    the floor; any other point is taken to lie on the contact surface itself (G1's sole sites ``*_toe``/``*_heel``).
    """
    model = spec.robot_model
    offsets = []
    for name in names:
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if site >= 0:
            body, point = int(model.site_bodyid[site]), np.array(model.site_pos[site])
        else:
            body, point = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name), np.zeros(3)
            if body < 0:
                raise MetricsError(f"robot {spec.name!r}: foot {name!r} is neither a site nor a body of its MJCF")
        radius = 0.0
        for g in range(model.ngeom):
            collides = model.geom_contype[g] or model.geom_conaffinity[g]
            if (model.geom_bodyid[g] == body and collides and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE
                    and np.linalg.norm(model.geom_pos[g] - point) <= SPHERE_MATCH_TOLERANCE):
                radius = max(radius, float(model.geom_size[g][0]))
        offsets.append(radius)
    return np.array(offsets)


def resolve_foot_offsets(spec, params: FootParams) -> np.ndarray:
    """The contact offsets [K] (m) in use: ``params.foot_offset`` for every foot if given, else from the MJCF."""
    if not spec.feet:
        raise MetricsError(f"robot {spec.name!r} has no feet in its spec — foot metrics need `feet:` contact points")
    if params.foot_offset is not None:
        return np.full(len(spec.feet), float(params.foot_offset))
    return foot_contact_offsets(spec)


@dataclass
class FootTrack:
    """Feet along a clip: ``height`` [T, K] of each foot's contact surface above the ground (m; < 0 = inside it),
    ``point_height`` [T, K] of the foot point itself (no contact offset subtracted) and ``speed`` [T, K], its
    horizontal (xy) world speed (m/s)."""

    height: torch.Tensor
    point_height: torch.Tensor
    speed: torch.Tensor
    near_ground: torch.Tensor  # [T, K] bool: height ≤ near_ground_height (penetrating feet included)


def foot_track(clip: MotionClip, spec, params: FootParams) -> FootTrack:
    """FK foot points of ``spec.feet`` → heights above the ground, horizontal speeds and near-ground flags."""
    points = clip_points(clip, spec, spec.feet, dtype=torch.float64)  # [T, K, 3] m, world
    offsets = torch.as_tensor(resolve_foot_offsets(spec, params), dtype=torch.float64)
    point_height = points[..., 2] - params.ground_height
    height = point_height - offsets
    speed = time_derivative(points[..., :2], clip.dt).norm(dim=-1)
    return FootTrack(height=height, point_height=point_height, speed=speed,
                     near_ground=height <= params.near_ground_height)


def percentile(samples: np.ndarray, q: float = PERCENTILE) -> float:
    """``q``-th percentile of ``samples`` (NaN when there are none)."""
    return float(np.percentile(samples, q)) if samples.size else math.nan


def mean(samples: np.ndarray) -> float:
    """Mean of ``samples`` (NaN when there are none)."""
    return float(np.mean(samples)) if samples.size else math.nan
