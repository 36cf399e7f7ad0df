"""The corrector network: a non-causal temporal residual CNN over whole clips (paper §3.3, Appendix C).

Inputs (batch [B, T]) are a robot's raw reference: ``joint_pos`` [n] (rad), ``root_pos`` [3] (m, world),
``root_quat`` [4] (w,x,y,z) and ``mask`` (1 = real frame, 0 = padding). The network sees translation- and
heading-invariant features of it (joints minus the default pose, the local root velocity and yaw rate,
root height and tilt, and FK foot heights and speeds) and predicts a bounded residual on the trajectory
``[q (n) | root xyz (3) | yaw (1)]``: Δ = tanh(raw) · (joint_delta_max, root_pos_delta_max, yaw_delta_max).
The corrected clip is ``q + Δq``, ``p + Δp`` and ``R_z(Δψ) · quat`` (roll and pitch relative to the heading
are kept). The output projection starts at zero, so an untrained corrector is the identity; the local
root motion of the input is kept by the root-velocity preservation losses, and frozen root channels
(``correct_root_xy/z/yaw: false``) copy it exactly.
"""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torch import nn

from xmorph.correct.config import ModelConfig
from xmorph.motion.rotations import quat_to_euler_zyx, wrap_angle

IN_KEYS = ["joint_pos", "root_pos", "root_quat", "mask"]
OUT_KEYS = [("corrected", "joint_pos"), ("corrected", "root_pos"), ("corrected", "root_quat"), "residual"]

HEIGHT_SCALE = 0.05   # m: foot heights enter the network divided by this
SPEED_SCALE = 1.0     # m/s


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product of quaternions [..., 4] (w,x,y,z)."""
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], dim=-1)


def yaw_quat(yaw: torch.Tensor) -> torch.Tensor:
    """Quaternions [..., 4] of rotations by ``yaw`` [...] about the world z axis."""
    zero = torch.zeros_like(yaw)
    return torch.stack([torch.cos(yaw / 2), zero, zero, torch.sin(yaw / 2)], dim=-1)


class Block(nn.Module):
    """Residual block: dilated conv (replicate padding) → LayerNorm → GELU → dropout, added to the input."""

    def __init__(self, hidden: int, kernel: int, dilation: int, dropout: float):
        super().__init__()
        self.conv = nn.Conv1d(hidden, hidden, kernel, dilation=dilation, padding=dilation * (kernel - 1) // 2,
                              padding_mode="replicate")
        self.norm = nn.LayerNorm(hidden)
        self.drop = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # [B, H, T]
        y = self.norm(self.conv(x).transpose(1, 2)).transpose(1, 2)
        return x + self.drop(nn.functional.gelu(y))


class CorrectorNet(nn.Module):
    """The residual CNN; ``forward(joint_pos, root_pos, root_quat, mask)`` → corrected q, p, quat and Δ."""

    def __init__(self, spec, cfg: ModelConfig | None = None, fps: float = 30.0):
        super().__init__()
        from xmorph.kinematics import ForwardKinematics
        from xmorph.metrics.common import foot_contact_offsets

        cfg = cfg or ModelConfig()
        if cfg.kernel_size % 2 == 0:
            raise ValueError(f"kernel_size must be odd, got {cfg.kernel_size}")
        self.cfg, self.fps, self.robot = cfg, float(fps), spec.name
        n, k = spec.num_joints, len(spec.feet)
        self.num_joints, self.num_feet = n, k
        self.fk = ForwardKinematics(spec, frames=list(spec.feet), dtype=torch.float32)
        self.register_buffer("foot_offset", torch.as_tensor(foot_contact_offsets(spec), dtype=torch.float32))
        self.register_buffer("default_pose", torch.as_tensor(spec.default_pose, dtype=torch.float32))
        self.nominal_height = float(spec.nominal_base_height)
        bound = [cfg.joint_delta_max] * n + [cfg.root_pos_delta_max * cfg.correct_root_xy] * 2 + [
            cfg.root_pos_delta_max * cfg.correct_root_z, cfg.yaw_delta_max * cfg.correct_yaw]
        self.register_buffer("bound", torch.tensor(bound, dtype=torch.float32), persistent=False)  # from cfg
        self.in_dim = n + 7 + 2 * k
        self.inp = nn.Conv1d(self.in_dim, cfg.hidden, 1)
        self.blocks = nn.ModuleList(Block(cfg.hidden, cfg.kernel_size, 2 ** (i % 3), cfg.dropout)
                                    for i in range(cfg.num_blocks))
        self.out = nn.Conv1d(cfg.hidden, n + 4, 1)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def features(self, joint_pos, root_pos, root_quat) -> torch.Tensor:
        """Invariant input features [B, T, n + 7 + 2K] (see the module docstring)."""
        euler = quat_to_euler_zyx(root_quat)
        yaw, tilt = euler[..., 0], euler[..., 1:]
        dp = torch.gradient(root_pos, spacing=1.0 / self.fps, dim=1)[0]
        c, s = torch.cos(yaw), torch.sin(yaw)
        v = torch.stack([c * dp[..., 0] + s * dp[..., 1], -s * dp[..., 0] + c * dp[..., 1], dp[..., 2]], -1)
        steps = wrap_angle(yaw[:, 1:] - yaw[:, :-1]) * self.fps
        w = torch.cat([steps[:, :1], steps], 1).unsqueeze(-1) if yaw.shape[1] > 1 else torch.zeros_like(yaw)[..., None]
        with torch.no_grad():
            feet = self.fk(joint_pos, root_pos, root_quat).pos
        height = (feet[..., 2] - self.foot_offset) / HEIGHT_SCALE
        speed = torch.gradient(feet[..., :2], spacing=1.0 / self.fps, dim=1)[0].norm(dim=-1) / SPEED_SCALE
        z = (root_pos[..., 2:3] - self.nominal_height) / 0.1
        return torch.cat([joint_pos - self.default_pose, v, w, z, tilt, height, speed], dim=-1)

    def forward(self, joint_pos, root_pos, root_quat, mask=None):
        dtype = joint_pos.dtype
        q, p, quat = joint_pos.float(), root_pos.float(), root_quat.float()
        x = self.features(q, p, quat).transpose(1, 2)                       # [B, C, T]
        h = self.inp(x)
        for block in self.blocks:
            h = block(h)
        delta = torch.tanh(self.out(h).transpose(1, 2)) * self.bound         # [B, T, n + 4]
        if mask is not None:
            delta = delta * mask.to(delta.dtype).unsqueeze(-1)
        n = self.num_joints
        q_new = q + delta[..., :n]
        p_new = p + delta[..., n:n + 3]
        quat_new = quat_mul(yaw_quat(delta[..., n + 3]), quat)
        quat_new = quat_new / quat_new.norm(dim=-1, keepdim=True)
        return q_new.to(dtype), p_new.to(dtype), quat_new.to(dtype), delta


def make_corrector(spec, cfg: ModelConfig | None = None, fps: float = 30.0) -> TensorDictModule:
    """The corrector as a ``TensorDictModule``: reads :data:`IN_KEYS`, writes :data:`OUT_KEYS`.

    in: ``joint_pos`` [B, T, n], ``root_pos`` [B, T, 3], ``root_quat`` [B, T, 4], ``mask`` [B, T];
    out: ``("corrected", "joint_pos" | "root_pos" | "root_quat")`` (same shapes) and ``residual``
    [B, T, n + 4] = the bounded Δ on ``[q | root xyz | yaw]``.
    """
    return TensorDictModule(CorrectorNet(spec, cfg, fps), in_keys=list(IN_KEYS), out_keys=list(OUT_KEYS))
