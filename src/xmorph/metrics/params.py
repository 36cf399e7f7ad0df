"""The named thresholds of the metrics, as frozen dataclasses (SI units). Light: imports no torch or MuJoCo,
so the CLI can build its flags from the fields (``contact_height`` → ``--contact-height``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from xmorph.errors import XMorphError


class MetricsError(XMorphError):
    """Clips that cannot be measured together (other robot, length or frame rate), or a bad parameter."""


def param(default, help: str):
    """A dataclass field with its CLI help text."""
    return field(default=default, metadata={"help": help})


@dataclass(frozen=True)
class FootParams:
    """How foot points are turned into heights above the ground and into "near the ground" flags."""

    ground_height: float = param(0.0, "z of the ground plane (m); the authors' ground is z = 0")
    foot_offset: float | None = param(
        None, "height of every foot point above the floor when that foot rests on it (m); default: per foot, the "
              "radius of the MJCF collision sphere centred on the point, else 0 (the point lies on the sole)")
    near_ground_height: float = param(
        0.025, "a foot is near the ground when its contact surface is at most this high (m); 0.025 = the authors' "
               "ground_margin, the height scale of their soft contact weight")

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                continue
            if isinstance(value, (int, float)) and not math.isfinite(value):
                raise MetricsError(f"metric parameter {f.name}={value!r} is not a finite number")
        if self.near_ground_height < 0:
            raise MetricsError(f"near_ground_height={self.near_ground_height} must be ≥ 0 (m)")
        if self.foot_offset is not None and self.foot_offset < 0:
            raise MetricsError(f"foot_offset={self.foot_offset} must be ≥ 0 (m)")


@dataclass(frozen=True)
class ReferenceMetricParams(FootParams):
    """Thresholds of the reference metrics; ``near_ground_height`` gates the foot slip."""

    contact_height: float = param(
        0.05, "a slow foot is in contact when its contact surface is at most this high (m); 0.05 = the authors' "
              "parser-default ground_margin")
    contact_speed: float = param(
        0.10, "a low foot is in contact when its horizontal speed is at most this (m/s): planted, not swinging")
    still_speed: float = param(
        0.10, "a frame is still (for the balance figure) when its root moves slower than this (m/s) ...")
    still_yaw_rate: float = param(0.30, "... and turns slower than this (rad/s)")

    def __post_init__(self):
        super().__post_init__()
        if min(self.contact_height, self.contact_speed, self.still_speed, self.still_yaw_rate) < 0:
            raise MetricsError(f"contact_height={self.contact_height} m, contact_speed={self.contact_speed} m/s, "
                               f"still_speed={self.still_speed} m/s and still_yaw_rate={self.still_yaw_rate} rad/s "
                               "must be ≥ 0")


@dataclass(frozen=True)
class TrackingMetricParams(FootParams):
    """Options of the tracking metrics; the foot parameters define the executed clip's foot slip."""

    include_vertical_velocity: bool = param(
        False, "include the vertical (z) component in the root-velocity error (default: horizontal xy only, as the "
               "tracker's commanded-velocity reward)")
    skip_start_s: float = param(0.0, "seconds left out at the start (startup buffer), after differentiation")
    skip_end_s: float = param(0.0, "seconds left out at the end (shutdown buffer), after differentiation")
    soft_contact_sigma: float = param(
        0.025, "height scale σ (m) of foot_slip_soft's contact weight exp(−(h/σ)²), h the foot point's own height; "
               "0.025 = the authors' Go2 ground_margin")
    touch_height: float = param(
        0.003, "sole height (m) at or under which an executed foot counts as touching the floor (foot_slip_touching, "
               "touching_share); ≤ near_ground_height")

    def __post_init__(self):
        super().__post_init__()
        if not 0 <= self.touch_height <= self.near_ground_height:
            raise MetricsError(f"touch_height={self.touch_height} must be in [0, near_ground_height="
                               f"{self.near_ground_height}] (m)")
        if self.skip_start_s < 0 or self.skip_end_s < 0:
            raise MetricsError(f"skip_start_s={self.skip_start_s} and skip_end_s={self.skip_end_s} must be ≥ 0 (s)")
        if self.soft_contact_sigma <= 0:
            raise MetricsError(f"soft_contact_sigma={self.soft_contact_sigma} must be > 0 (m)")
