"""Batched quaternion helpers for the tracker (w,x,y,z, torch, any leading shape)."""

from __future__ import annotations

import torch


def conj(q: torch.Tensor) -> torch.Tensor:
    return torch.cat([q[..., :1], -q[..., 1:]], dim=-1)


def mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], dim=-1)


def rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R(q) v."""
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(u, v, dim=-1)
    return v + w * t + torch.cross(u, t, dim=-1)


def rotate_inv(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R(q)ᵀ v."""
    return rotate(conj(q), v)


def yaw(q: torch.Tensor) -> torch.Tensor:
    w, x, y, z = q.unbind(-1)
    return torch.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def yaw_quat(q: torch.Tensor) -> torch.Tensor:
    """The heading-only part of ``q`` (rotation about z)."""
    half = yaw(q) / 2
    zero = torch.zeros_like(half)
    return torch.stack([torch.cos(half), zero, zero, torch.sin(half)], dim=-1)


def from_axis_angle(v: torch.Tensor) -> torch.Tensor:
    """Rotation vector [..., 3] (rad) → unit quaternion."""
    angle = v.norm(dim=-1, keepdim=True)
    axis = v / angle.clamp_min(1e-9)
    return torch.cat([torch.cos(angle / 2), axis * torch.sin(angle / 2)], dim=-1)


def to_axis_angle(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternion → rotation vector [..., 3] (rad), shortest rotation."""
    q = torch.where(q[..., :1] < 0, -q, q)
    s = q[..., 1:].norm(dim=-1, keepdim=True)
    angle = 2 * torch.atan2(s, q[..., :1])
    return q[..., 1:] * (angle / s.clamp_min(1e-9))


def matrix6d(q: torch.Tensor) -> torch.Tensor:
    """First two columns of R(q), flattened [..., 6] (a continuous orientation code)."""
    ex = torch.zeros(q.shape[:-1] + (3,), dtype=q.dtype)
    ey = torch.zeros_like(ex)
    ex[..., 0] = 1.0
    ey[..., 1] = 1.0
    return torch.cat([rotate(q, ex), rotate(q, ey)], dim=-1)


def matrix(q: torch.Tensor) -> torch.Tensor:
    """Rotation matrix R(q) [..., 3, 3] of unit quaternions (w,x,y,z). ``R.T v`` = ``v @ R`` (row vectors)."""
    w, x, y, z = q.unbind(-1)
    xx, yy, zz, xy, xz, yz, wx, wy, wz = x * x, y * y, z * z, x * y, x * z, y * z, w * x, w * y, w * z
    return torch.stack([1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
                        2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
                        2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)], dim=-1).reshape(q.shape[:-1] + (3, 3))
