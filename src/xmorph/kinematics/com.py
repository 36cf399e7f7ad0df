"""Whole-body centre of mass of a robot spec, differentiable and batched, on top of :class:`ForwardKinematics`.

pytorch-kinematics has no mass model, so this adds MuJoCo's: each body's mass (``body_mass``) at its
inertial frame's origin (``body_ipos``, in the body frame). The result matches MuJoCo's ``subtree_com`` of the
root body (tested).
"""

from __future__ import annotations

from functools import lru_cache

import torch
from torch import nn

from xmorph.kinematics.fk import ForwardKinematics


class CenterOfMass(nn.Module):
    """World centre of mass [..., 3] (m) of ``spec`` for joint angles [..., n] (rad, MJCF order) and a root pose
    (position [..., 3] m, quaternion [..., 4] w,x,y,z; default the MJCF's root pose).

    ``extra_frames`` (bodies or sites) are returned too, from the same FK pass: ``forward`` gives
    ``(com [..., 3], positions [..., len(extra_frames), 3])``.
    """

    def __init__(self, spec, extra_frames: list[str] | None = None, dtype: torch.dtype = torch.float32):
        super().__init__()
        model = spec.robot_model
        root = model.body(spec.root_body).id   # a top-level body (the spec loader checks): its subtree's bodies
        below = [b for b in range(1, model.nbody) if model.body_rootid[b] == root and model.body_mass[b] > 0]
        self.extra = list(extra_frames or [])
        self.fk = ForwardKinematics(spec, frames=self.extra + [model.body(b).name for b in below], dtype=dtype)
        mass = torch.as_tensor(model.body_mass[below], dtype=dtype)
        self.register_buffer("weight", mass / mass.sum())                               # [M]
        self.register_buffer("ipos", torch.as_tensor(model.body_ipos[below], dtype=dtype))  # [M, 3] body frame

    def forward(self, joint_pos: torch.Tensor, root_pos: torch.Tensor | None = None,
                root_quat: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        out = self.fk(joint_pos, root_pos, root_quat)
        k = len(self.extra)
        body_pos, body_rot = out.pos[..., k:, :], out.rot[..., k:, :, :]
        com_b = body_pos + (body_rot @ self.ipos.unsqueeze(-1)).squeeze(-1)            # [..., M, 3]
        return (com_b * self.weight.unsqueeze(-1)).sum(-2), out.pos[..., :k, :]


def support_order(spec, feet: list[str]) -> list[int]:
    """Indices into ``feet`` that go once counter-clockwise (seen from above) around their centroid in the
    spec's default pose: the order in which a support polygon's corners follow each other."""
    return list(_support_order(spec, tuple(feet)))


@lru_cache(maxsize=16)
def _support_order(spec, feet: tuple[str, ...]) -> tuple[int, ...]:
    fk = ForwardKinematics(spec, frames=list(feet), dtype=torch.float64)
    with torch.no_grad():
        xy = fk(torch.as_tensor(spec.default_pose, dtype=torch.float64)).pos[:, :2]
    rel = xy - xy.mean(0)
    return tuple(torch.atan2(rel[:, 1], rel[:, 0]).argsort().tolist())
