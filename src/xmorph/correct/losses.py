"""The corrector's losses (paper Table 9) as plain functions, and :class:`CorrectorLoss`, which computes all
of them from a TensorDict and returns the weighted terms as ``loss_*`` keys (TorchRL's convention).

Shapes: batch B, frames T, joints n, feet K. ``mask`` [B, T] is 1 on real frames and 0 on padding; every
term is a mean over real frames (and over the pairs of real frames for differences). Units: m, rad, s.
Time differences of joints and residuals are per frame (rad / frame, as the authors' residual smoothness);
the joint-acceleration term is by default relative to the input's (``LossConfig.joint_acc_norm``);
velocities of the root and feet are per second (dt = 1/fps).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torch import nn

from xmorph.correct.config import ContactConfig, LossConfig
from xmorph.motion.contact_terms import balance, clearance, grounding, scuffing, skating, support
from xmorph.motion.rotations import quat_to_euler_zyx, wrap_angle

LOSS_TERMS = ("preserve_joints", "preserve_root_vel_xy", "preserve_root_vel_z", "preserve_yaw_rate",
              "smooth_residual", "smooth_joint_vel", "smooth_joint_acc", "skating", "scuffing", "clearance",
              "grounding", "support", "balance", "joint_limits")


# ---------------------------------------------------------------------------------------------- helpers
def masked_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean of ``x`` [B, T, ...] over the entries whose frame has ``mask`` [B, T] = 1 (0 if there are none)."""
    m = mask.to(x.dtype).reshape(*mask.shape, *([1] * (x.dim() - mask.dim()))).expand_as(x)
    return (x * m).sum() / m.sum().clamp(min=1.0)


def pair_mask(mask: torch.Tensor, lag: int = 1) -> torch.Tensor:
    """[B, T − lag]: 1 where frames t … t + lag are all real."""
    out = mask[:, lag:].to(torch.float32)
    for i in range(lag):
        out = out * mask[:, i:mask.shape[1] - lag + i]
    return out


def smooth_time(x: torch.Tensor, passes: int = 1) -> torch.Tensor:
    """``passes`` of the [0.25, 0.5, 0.25] filter along dim 1 of ``x`` [B, T, ...], edges replicated."""
    for _ in range(passes):
        prev = torch.cat([x[:, :1], x[:, :-1]], dim=1)
        nxt = torch.cat([x[:, 1:], x[:, -1:]], dim=1)
        x = 0.25 * prev + 0.5 * x + 0.25 * nxt
    return x


def heading(root_quat: torch.Tensor) -> torch.Tensor:
    """Heading yaw [..., T] (rad) of quaternions [..., T, 4] (w,x,y,z)."""
    return quat_to_euler_zyx(root_quat)[..., 0]


def root_local_velocity(root_pos: torch.Tensor, yaw: torch.Tensor, fps: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Forward-difference root velocity [B, T − 1, 3] in the heading frame at t (m/s) and yaw rate [B, T − 1]."""
    dp = (root_pos[:, 1:] - root_pos[:, :-1]) * fps
    c, s = torch.cos(yaw[:, :-1]), torch.sin(yaw[:, :-1])
    v = torch.stack([c * dp[..., 0] + s * dp[..., 1], -s * dp[..., 0] + c * dp[..., 1], dp[..., 2]], dim=-1)
    return v, wrap_angle(yaw[:, 1:] - yaw[:, :-1]) * fps


def soft_contact(height: torch.Tensor, speed: torch.Tensor | None, cfg: ContactConfig) -> torch.Tensor:
    """Soft contact weight [B, T, K] in [0, 1] from contact-surface heights h (m) and horizontal speeds u (m/s).

    c = exp(−(max(h, 0)/ground_margin)²) · exp(−(u/contact_speed)²) (the speed factor only when
    ``contact_speed`` > 0), then ``smooth_passes`` of the [0.25, 0.5, 0.25] filter, clamped to [0, 1].
    A foot below the ground counts fully (height factor 1).
    """
    sigma = max(cfg.ground_margin, 1e-3)
    c = torch.exp(-(height.clamp(min=0.0) / sigma) ** 2)
    if speed is not None and cfg.contact_speed > 0:
        c = c * torch.exp(-(speed / cfg.contact_speed) ** 2)
    return smooth_time(c, cfg.smooth_passes).clamp(0.0, 1.0)


def foot_speed(foot_pos: torch.Tensor, fps: float) -> torch.Tensor:
    """Horizontal foot speed [B, T, K] (m/s): central differences inside, one-sided at the ends."""
    return torch.gradient(foot_pos[..., :2], spacing=1.0 / fps, dim=1)[0].norm(dim=-1)


# ---------------------------------------------------------------------------------------------- loss terms
def joint_preservation(q: torch.Tensor, q_ref: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean squared joint change (rad²); 0 iff the corrected joints equal the input's on every real frame."""
    return masked_mean((q - q_ref) ** 2, mask)


def root_velocity_preservation(root_pos, yaw, ref_pos, ref_yaw, fps: float, mask):
    """(xy, z, yaw-rate) mean squared errors of the local root velocity / yaw rate against the input's.

    Each is 0 iff that component of the local root motion is the input's (e.g. a constant height offset
    keeps all three at 0; a constant xy offset too).
    """
    v, w = root_local_velocity(root_pos, yaw, fps)
    v_ref, w_ref = root_local_velocity(ref_pos, ref_yaw, fps)
    m = pair_mask(mask)
    xy = masked_mean(((v[..., :2] - v_ref[..., :2]) ** 2).sum(-1), m)
    z = masked_mean((v[..., 2] - v_ref[..., 2]) ** 2, m)
    yaw_rate = masked_mean((w - w_ref) ** 2, m)
    return xy, z, yaw_rate


def residual_smoothness(residual: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean squared first difference of the residual [B, T, C] (per frame); 0 iff the residual is constant."""
    return masked_mean((residual[:, 1:] - residual[:, :-1]) ** 2, pair_mask(mask))


def joint_velocity_smoothness(q: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean squared joint step Δq (rad/frame)²; 0 iff the joints do not move."""
    return masked_mean((q[:, 1:] - q[:, :-1]) ** 2, pair_mask(mask))


def joint_acceleration_smoothness(q: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean squared second difference Δ²q (rad/frame²)²; 0 iff every joint moves at constant velocity."""
    return masked_mean((q[:, 2:] - 2 * q[:, 1:-1] + q[:, :-2]) ** 2, pair_mask(mask, 2))


def relative_joint_acceleration(q: torch.Tensor, q_ref: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """:func:`joint_acceleration_smoothness` of ``q`` over that of the input ``q_ref`` (no gradient through
    the input): dimensionless and independent of the frame rate; 1 for an unchanged clip, 0 iff ``q`` moves at
    constant velocity, < 1 iff the output is smoother than the input."""
    ref = joint_acceleration_smoothness(q_ref, mask).detach()
    return joint_acceleration_smoothness(q, mask) / ref.clamp(min=1e-12)


def joint_limit_violation(q: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean of relu(lower − q)² + relu(q − upper)² (rad²); 0 iff every joint is inside its range."""
    return masked_mean(torch.relu(lower - q) ** 2 + torch.relu(q - upper) ** 2, mask)


# ---------------------------------------------------------------------------------------------- the module
class CorrectorLoss(nn.Module):
    """All Table-9 terms of a corrected batch, weighted, as ``loss_<term>`` entries of a TensorDict.

    Reads (batch [B, T]): ``joint_pos`` [n], ``root_pos`` [3], ``root_quat`` [4] (the input), ``mask``,
    ``contact`` [K] (soft contact of the input's feet, see :func:`xmorph.correct.data.prepare_batch`),
    optional ``source_gate`` (source-robot contact per frame; multiplies the skating and grounding weights),
    ``residual`` [n + 4] and ``("corrected", joint_pos | root_pos | root_quat)``. Writes a TensorDict [] with
    ``loss_<term>`` (weighted) for every term of :data:`LOSS_TERMS`; ``raw`` holds the unweighted values.
    Terms with weight 0 are still computed (for logging). With ``contact.own_contact`` the grounding weight is
    the larger of the input's contact and the corrected clip's own (same rule, no gradient).

    ``feet`` (default: all of ``spec.feet``) are the points the contact terms act on — the task's target
    contacts, so that a loco-manipulation limb (a Go2 front paw, a Yuna front leg) is not pulled to the ground.
    """

    def __init__(self, spec, weights: LossConfig | None = None, fps: float = 30.0, contact: ContactConfig | None = None,
                 feet: list[str] | None = None):
        super().__init__()
        from xmorph.kinematics.com import CenterOfMass, support_order
        from xmorph.metrics.common import contact_offsets

        self.weights = weights or LossConfig()
        self.fps = float(fps)
        self.feet = list(feet or spec.feet)
        self.com = CenterOfMass(spec, extra_frames=self.feet, dtype=torch.float32)   # one FK pass: CoM and feet
        self.register_buffer("support_cycle", torch.as_tensor(support_order(spec, self.feet)))
        self.register_buffer("foot_offset", torch.as_tensor(contact_offsets(spec, self.feet), dtype=torch.float32))
        limits = torch.as_tensor(spec.joint_limits, dtype=torch.float32)
        self.register_buffer("lower", limits[:, 0])
        self.register_buffer("upper", limits[:, 1])
        self.contact = contact or ContactConfig()

    def foot_heights(self, joint_pos, root_pos, root_quat) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """World foot points [B, T, K, 3], their contact-surface heights [B, T, K] (m above the ground) and the
        centre of mass [B, T, 3] (m, world)."""
        com, pos = self.com(joint_pos, root_pos, root_quat)
        return pos, pos[..., 2] - self.foot_offset - self.contact.ground_height, com

    def still_frames(self, root_pos, root_quat, mask) -> torch.Tensor:
        """[B, T] 1 on the real frames where the *input* root moves and turns slower than the balance thresholds."""
        c = self.contact
        if root_pos.shape[1] < 2:
            return torch.zeros_like(mask)
        v, yaw_rate = root_local_velocity(root_pos, heading(root_quat), self.fps)       # [B, T − 1]: steps
        still = (v[..., :2].norm(dim=-1) < c.balance_speed) & (yaw_rate.abs() < c.balance_yaw_rate)
        return mask * torch.cat([still, still[:, -1:]], 1).to(mask.dtype)             # frame t: step t → t + 1

    def forward(self, td: TensorDict) -> TensorDict:
        mask = td["mask"].to(torch.float32)
        q, pos, quat = td["corrected", "joint_pos"], td["corrected", "root_pos"], td["corrected", "root_quat"]
        weight = td["contact"].detach()
        gate = td["source_gate"].detach() if "source_gate" in td.keys() else None
        if gate is not None:
            weight = weight * gate.unsqueeze(-1)
        feet, height, com = self.foot_heights(q, pos, quat)
        ground_w = weight
        if self.contact.own_contact:
            with torch.no_grad():
                own = soft_contact(height, foot_speed(feet, self.fps), self.contact)
            ground_w = torch.maximum(weight, own * gate.unsqueeze(-1) if gate is not None else own)
        xy, z, yaw_rate = root_velocity_preservation(pos, heading(quat), td["root_pos"], heading(td["root_quat"]),
                                                     self.fps, mask)
        raw = {
            "preserve_joints": joint_preservation(q, td["joint_pos"], mask),
            "preserve_root_vel_xy": xy, "preserve_root_vel_z": z, "preserve_yaw_rate": yaw_rate,
            "smooth_residual": residual_smoothness(td["residual"], mask),
            "smooth_joint_vel": joint_velocity_smoothness(q, mask),
            "smooth_joint_acc": (relative_joint_acceleration(q, td["joint_pos"], mask)
                                 if self.weights.joint_acc_norm == "input" else joint_acceleration_smoothness(q, mask)),
            "skating": skating(feet, weight, self.fps, pair_mask(mask)),
            "scuffing": scuffing(feet, height, self.contact.ground_margin, self.fps, pair_mask(mask)),
            "clearance": clearance(feet, height, self.contact.swing_height, self.contact.swing_speed, self.fps,
                                   pair_mask(mask)),
            "grounding": grounding(height, ground_w * mask.unsqueeze(-1)),
            "support": support(height, mask if gate is None else mask * gate, self.contact.support_feet),
            "balance": balance(com[..., :2], feet[..., self.support_cycle, :2], height[..., self.support_cycle],
                               self.still_frames(td["root_pos"], td["root_quat"], mask), self.contact.balance_margin,
                               self.contact.balance_down),
            "joint_limits": joint_limit_violation(q, self.lower, self.upper, mask),
        }
        out = TensorDict({f"loss_{k}": getattr(self.weights, k) * v for k, v in raw.items()}, batch_size=[])
        out["raw"] = TensorDict({k: v.detach() for k, v in raw.items()}, batch_size=[])
        return out


def total_loss(losses: TensorDict) -> torch.Tensor:
    """Sum of the ``loss_*`` entries."""
    return sum(v for k, v in losses.items() if k.startswith("loss_"))
