"""Differentiable, batched forward kinematics of a robot spec (pytorch-kinematics + a floating root).

pytorch-kinematics builds the chain below the root body from the robot's MJCF; the root pose
(position [..., 3] in m, quaternion [..., 4] w,x,y,z, world frame) is composed on top, so the output
is in the world frame like MuJoCo's ``xpos``/``site_xpos``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import pytorch_kinematics.mjcf as pk_mjcf
import torch
from pytorch_kinematics.transforms import quaternion_to_matrix as quat_to_matrix

from xmorph.errors import XMorphError

# pytorch-kinematics 0.10 keys its joint-type map by mujoco enums but looks it up with plain ints
# (``joint.type[0]``), which raises KeyError with MuJoCo 4: re-key it by int.
pk_mjcf.JOINT_TYPE_MAP = {int(k): v for k, v in pk_mjcf.JOINT_TYPE_MAP.items()}


@dataclass
class FKResult:
    """Poses of named frames (bodies and sites).

    Attributes:
        names: the K frame names.
        pos: [..., K, 3] world positions (m).
        rot: [..., K, 3, 3] world rotation matrices.
    """

    names: list[str]
    pos: torch.Tensor
    rot: torch.Tensor

    def index(self, names: list[str]) -> list[int]:
        return [self.names.index(n) for n in names]

    def positions(self, names: list[str]) -> torch.Tensor:
        """[..., len(names), 3] world positions of the given frames."""
        return self.pos[..., self.index(names), :]


class ForwardKinematics(torch.nn.Module):
    """FK of ``spec`` for joint positions in MJCF order.

    Args:
        spec: a RobotSpec.
        frames: frame names to return (bodies and/or sites); default all bodies of the robot then its sites.
        dtype, device: tensor settings of the chain.
    """

    def __init__(self, spec, frames: list[str] | None = None, dtype: torch.dtype = torch.float32,
                 device: str | torch.device = "cpu"):
        super().__init__()
        root = spec.mjcf()
        xml, assets = root.to_xml_string(), root.get_assets()
        model = mujoco.MjModel.from_xml_string(xml, assets=assets)
        self.chain = pk_mjcf.build_chain_from_mjcf(xml, body=spec.root_body, assets=assets).to(dtype=dtype,
                                                                                               device=device)
        chain_joints = self.chain.get_joint_parameter_names()
        missing = [j for j in spec.joint_names if j not in chain_joints]
        if missing:
            raise ValueError(f"{spec.name}: joints {missing} are not below root body {spec.root_body!r}")
        # pytorch-kinematics orders joints depth-first; map from the spec's MJCF order.
        self.register_buffer("_perm", torch.tensor([spec.joint_names.index(j) for j in chain_joints]))
        if frames is None:
            frames = [model.body(b).name for b in range(1, model.nbody)] + [model.site(s).name
                                                                           for s in range(model.nsite)]
        self.names = list(frames)
        unknown = [f for f in self.names if f not in self.chain.frame_to_idx]
        if unknown:
            raise XMorphError(f"{spec.name}: no body or site named {unknown} in its MJCF below {spec.root_body!r} "
                              f"(known: {sorted(self.chain.frame_to_idx)}) — use one of those names, or add the "
                              "site to the robot's MJCF")
        self._frame_idx = self.chain.get_frame_indices(*self.names)
        # The chain's root link carries the root body's pose in the world; FK is wanted relative to it.
        rb = model.body(spec.root_body)
        offset = torch.eye(4, dtype=torch.float64)
        offset[:3, :3] = quat_to_matrix(torch.tensor(rb.quat, dtype=torch.float64))
        offset[:3, 3] = torch.tensor(rb.pos, dtype=torch.float64)
        self.register_buffer("_root_inv", torch.linalg.inv(offset).to(dtype=dtype, device=device))
        self.register_buffer("_root_default", offset.to(dtype=dtype, device=device))

    def forward(self, joint_pos: torch.Tensor, root_pos: torch.Tensor | None = None,
                root_quat: torch.Tensor | None = None) -> FKResult:
        """World poses of ``self.names``.

        Args:
            joint_pos: [..., n] joint angles (rad), MJCF order.
            root_pos: [..., 3] root body position (m); default: the MJCF's root body position.
            root_quat: [..., 4] root orientation w,x,y,z; default: the MJCF's root body orientation.
        """
        batch = joint_pos.shape[:-1]
        flat = joint_pos.reshape(-1, joint_pos.shape[-1])[:, self._perm]
        rel = self.chain.forward_kinematics_tensor(flat)[self._frame_idx]  # [K, B, 4, 4], chain-root frame
        n = flat.shape[0]
        # world ← root pose ∘ (chain root → root body)⁻¹, composed per configuration before touching K frames
        rot = (quat_to_matrix(root_quat.reshape(-1, 4)).expand(n, 3, 3) if root_quat is not None
               else self._root_default[:3, :3].expand(n, 3, 3))
        pos = root_pos.reshape(-1, 3).expand(n, 3) if root_pos is not None else self._root_default[:3, 3].expand(n, 3)
        a = rot @ self._root_inv[:3, :3]
        b = (rot @ self._root_inv[:3, 3:]).squeeze(-1) + pos
        world_rot = a @ rel[..., :3, :3]  # [K, B, 3, 3]
        world_pos = (a @ rel[..., :3, 3:]).squeeze(-1) + b
        k = len(self.names)
        return FKResult(self.names, world_pos.transpose(0, 1).reshape(*batch, k, 3),
                        world_rot.transpose(0, 1).reshape(*batch, k, 3, 3))
