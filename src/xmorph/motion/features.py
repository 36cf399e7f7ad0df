"""Network features of a clip (paper §3.2) and their inverse, root integration.

m_t = [q_t, v_t, ω_z,t] ∈ R^{n+4}: joint angles, the root's linear velocity in the local heading
frame (x forward, y left, z up; m/s) and the yaw rate (rad/s). Optional extra channels:
``height`` (root z, m) so the reconstructed height cannot drift, and ``tilt`` (root roll and pitch
relative to the heading frame, rad) so a pitched or rolled trunk survives the round trip; the paper's
layout has neither and reconstructs a level root.

Discrete scheme (exactly invertible): forward differences,
    v_t = R_z(ψ_t)ᵀ (p_{t+1} − p_t) · fps,   ω_t = wrap(ψ_{t+1} − ψ_t) · fps,
and the last frame repeats the previous one. Integration inverts it given p_0 and ψ_0:
    ψ_{t+1} = ψ_t + ω_t / fps,   p_{t+1} = p_t + R_z(ψ_t) v_t / fps.
Integration runs in float64, so a 60 s clip round-trips far inside 1 mm / 1e-3 rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from xmorph.motion.clip import MotionClip
from xmorph.motion.rotations import quat_from_euler_zyx, quat_to_euler_zyx, wrap_angle


@dataclass(frozen=True)
class FeatureLayout:
    """Channel layout of the features: ``[q (n) | v (3) | ω_z (1) | height (1)? | roll, pitch (2)?]``."""

    num_joints: int
    height: bool = False
    tilt: bool = False

    @property
    def size(self) -> int:
        return self.num_joints + 4 + int(self.height) + 2 * int(self.tilt)

    @property
    def joints(self) -> slice:
        return slice(0, self.num_joints)

    @property
    def lin_vel(self) -> slice:
        return slice(self.num_joints, self.num_joints + 3)

    @property
    def yaw_rate(self) -> slice:
        return slice(self.num_joints + 3, self.num_joints + 4)

    @property
    def height_channel(self) -> slice | None:
        return slice(self.num_joints + 4, self.num_joints + 5) if self.height else None

    @property
    def tilt_channels(self) -> slice | None:
        start = self.num_joints + 4 + int(self.height)
        return slice(start, start + 2) if self.tilt else None

    def channel_names(self, joint_names: list[str]) -> list[str]:
        names = list(joint_names) + ["vx_local", "vy_local", "vz_local", "yaw_rate"]
        return names + (["height"] if self.height else []) + (["roll", "pitch"] if self.tilt else [])


def clip_to_features(clip: MotionClip, layout: FeatureLayout | None = None) -> torch.Tensor:
    """Features [T, layout.size] (the clip's dtype) of ``clip``; see the module docstring for the scheme."""
    layout = layout or FeatureLayout(len(clip.joint_names))
    return root_to_features(clip.joint_pos, clip.root_pos, clip.root_quat, clip.fps, layout)


def root_to_features(joint_pos: torch.Tensor, root_pos: torch.Tensor, root_quat: torch.Tensor, fps: float,
                     layout: FeatureLayout) -> torch.Tensor:
    """Batched form of :func:`clip_to_features`: inputs [..., T, n], [..., T, 3], [..., T, 4] → [..., T, C]."""
    dtype = joint_pos.dtype
    pos, quat = root_pos.double(), root_quat.double()
    yaw, pitch, roll = quat_to_euler_zyx(quat).unbind(-1)
    dp = (pos[..., 1:, :] - pos[..., :-1, :]) * fps
    dyaw = wrap_angle(yaw[..., 1:] - yaw[..., :-1]) * fps
    c, s = torch.cos(yaw[..., :-1]), torch.sin(yaw[..., :-1])
    v_local = torch.stack([c * dp[..., 0] + s * dp[..., 1], -s * dp[..., 0] + c * dp[..., 1], dp[..., 2]], dim=-1)
    v_local = torch.cat([v_local, v_local[..., -1:, :]], dim=-2)
    dyaw = torch.cat([dyaw, dyaw[..., -1:]], dim=-1)
    parts = [joint_pos.double(), v_local, dyaw.unsqueeze(-1)]
    if layout.height:
        parts.append(pos[..., 2:3])
    if layout.tilt:
        parts.append(torch.stack([roll, pitch], dim=-1))
    return torch.cat(parts, dim=-1).to(dtype)


def integrate_root(features: torch.Tensor, fps: float, layout: FeatureLayout, start_pos: torch.Tensor | None = None,
                   start_yaw: torch.Tensor | float = 0.0) -> tuple[torch.Tensor, torch.Tensor]:
    """Root trajectory from features [..., T, C]: positions [..., T, 3] (m) and quaternions [..., T, 4] (w,x,y,z).

    ``start_pos`` [..., 3] (default the origin; its z is replaced by the height channel if present) and
    ``start_yaw`` (rad) fix the integration constants. Differentiable; computed in float64.
    """
    f = features.double()
    batch = f.shape[:-2]
    v = f[..., layout.lin_vel]
    omega = f[..., layout.yaw_rate].squeeze(-1)
    start_yaw = torch.as_tensor(start_yaw, dtype=torch.float64).expand(batch)
    yaw = torch.cat([start_yaw.unsqueeze(-1), start_yaw.unsqueeze(-1) + torch.cumsum(omega[..., :-1], -1) / fps], -1)
    c, s = torch.cos(yaw), torch.sin(yaw)
    v_world = torch.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1], v[..., 2]], dim=-1)
    start = torch.zeros(*batch, 3, dtype=torch.float64) if start_pos is None else start_pos.double().expand(*batch, 3)
    steps = torch.cumsum(v_world[..., :-1, :], dim=-2) / fps
    pos = torch.cat([start.unsqueeze(-2), start.unsqueeze(-2) + steps], dim=-2)
    if layout.height:
        pos = torch.cat([pos[..., :2], f[..., layout.height_channel]], dim=-1)
    if layout.tilt:
        roll, pitch = f[..., layout.tilt_channels].unbind(-1)
    else:
        roll = pitch = torch.zeros_like(yaw)
    quat = quat_from_euler_zyx(torch.stack([yaw, pitch, roll], dim=-1))
    return pos.to(features.dtype), quat.to(features.dtype)


def features_to_clip(features: torch.Tensor, *, robot: str, joint_names: list[str], fps: float,
                     layout: FeatureLayout | None = None, start_pos: torch.Tensor | None = None,
                     start_yaw: float = 0.0, name: str = "") -> MotionClip:
    """Inverse of :func:`clip_to_features` for one clip [T, C]: joints copied, root integrated."""
    layout = layout or FeatureLayout(len(joint_names))
    if features.shape[-1] != layout.size:
        raise ValueError(f"features have {features.shape[-1]} channels, layout expects {layout.size}")
    pos, quat = integrate_root(features, fps, layout, start_pos, start_yaw)
    return MotionClip.from_arrays(features[..., layout.joints], pos, quat, robot=robot, joint_names=joint_names,
                                  fps=fps, name=name)


def heading_yaw(root_quat: torch.Tensor) -> torch.Tensor:
    """Yaw (rad) of the heading frame of quaternions [..., 4] (ZYX Euler yaw)."""
    return quat_to_euler_zyx(root_quat)[..., 0]
