"""Rotation helpers for motions (quaternions w,x,y,z; ZYX Euler = yaw, pitch, roll), batched, differentiable."""

from __future__ import annotations

import math

import torch


def wrap_angle(a: torch.Tensor) -> torch.Tensor:
    """Angles wrapped to [−π, π)."""
    return torch.remainder(a + math.pi, 2 * math.pi) - math.pi


def quat_to_euler_zyx(q: torch.Tensor) -> torch.Tensor:
    """[..., 4] (w,x,y,z) → [..., 3] (yaw, pitch, roll) with R = R_z(yaw) R_y(pitch) R_x(roll)."""
    w, x, y, z = q.unbind(-1)
    yaw = torch.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = torch.asin(torch.clamp(2 * (w * y - z * x), -1.0, 1.0))
    roll = torch.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return torch.stack([yaw, pitch, roll], dim=-1)


def quat_from_euler_zyx(euler: torch.Tensor) -> torch.Tensor:
    """[..., 3] (yaw, pitch, roll) → [..., 4] unit quaternions (w,x,y,z), inverse of :func:`quat_to_euler_zyx`."""
    half = euler / 2
    cy, cp, cr = torch.cos(half).unbind(-1)
    sy, sp, sr = torch.sin(half).unbind(-1)
    return torch.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                        cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], dim=-1)
