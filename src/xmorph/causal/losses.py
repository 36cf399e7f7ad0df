"""Losses of the causal student (paper Table 7): plain functions and a LossModule-style class.

Predictions and targets are normalised target features [..., T, C_t] = [q | v_local | ω_z | (height)]
(see :mod:`xmorph.motion.features`); the joint-limit term works in radians (denormalised).

* joint imitation  — MSE of the joint channels (normalised).
* root-motion consistency — MSE of the root-motion channels (v_local, ω_z and height if present).
* temporal smoothness — MSE between the predicted and the target first differences over time,
  Δŝ_t − Δs_t; it punishes jitter without pulling the prediction towards a lagging, still motion.
* joint limits — mean(relu(lo′ − q)² + relu(q − hi′)²) with [lo′, hi′] the central ``threshold``
  fraction of each joint range (0.9, as the authors' student).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torch import nn

from xmorph.causal.config import LossConfig


def joint_imitation_loss(pred_q: torch.Tensor, target_q: torch.Tensor) -> torch.Tensor:
    return (pred_q - target_q).pow(2).mean()


def root_motion_loss(pred_root: torch.Tensor, target_root: torch.Tensor) -> torch.Tensor:
    return (pred_root - target_root).pow(2).mean()


def smoothness_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """``pred``/``target`` [..., T, C] with T ≥ 2: MSE of (Δpred − Δtarget) along time."""
    return ((pred[..., 1:, :] - pred[..., :-1, :]) - (target[..., 1:, :] - target[..., :-1, :])).pow(2).mean()


def joint_limit_loss(q: torch.Tensor, limits: torch.Tensor, threshold: float = 0.9) -> torch.Tensor:
    """``q`` [..., n] rad, ``limits`` [n, 2]: squared excursion outside the central ``threshold`` of the range."""
    lo, hi = limits[:, 0].to(q), limits[:, 1].to(q)
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * threshold
    return (torch.relu((mid - half) - q).pow(2) + torch.relu(q - (mid + half)).pow(2)).mean()


class CausalLoss(nn.Module):
    """TorchRL-style loss: ``forward(td)`` → TensorDict of weighted ``loss_*`` terms (sum them to train).

    Reads ``pred`` and ``target`` [B, T, C_t] (normalised) and optionally ``prev_target`` [B, 1, C_t],
    the frame before the window (prepended for the smoothness term). ``mean``/``std`` [C_t] are the
    target normalisation, ``limits`` [n, 2] the target robot's joint ranges (rad).
    """

    in_keys = ["pred", "target", "prev_target"]

    def __init__(self, num_joints: int, mean: torch.Tensor, std: torch.Tensor, limits: torch.Tensor,
                 cfg: LossConfig | None = None):
        super().__init__()
        self.cfg = cfg or LossConfig()
        self.num_joints = num_joints
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32)[:num_joints].clone())
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32)[:num_joints].clone())
        self.register_buffer("limits", torch.as_tensor(limits, dtype=torch.float32).clone())

    def forward(self, td: TensorDict) -> TensorDict:
        pred, target = td["pred"], td["target"]
        n, c = self.num_joints, self.cfg
        before = td.get("prev_target", None)
        seq_p = pred if before is None else torch.cat([before, pred], dim=-2)
        seq_t = target if before is None else torch.cat([before, target], dim=-2)
        q = pred[..., :n] * self.std + self.mean
        terms = {
            "loss_joint_imitation": c.joint_imitation * joint_imitation_loss(pred[..., :n], target[..., :n]),
            "loss_root_motion": c.root_motion * root_motion_loss(pred[..., n:], target[..., n:]),
            "loss_smoothness": (c.smoothness * smoothness_loss(seq_p, seq_t) if seq_p.shape[-2] > 1
                                else pred.new_zeros(())),
            "loss_joint_limits": c.joint_limits * joint_limit_loss(q, self.limits, c.joint_limit_threshold),
        }
        return TensorDict(terms, batch_size=[])


def total_loss(terms: TensorDict) -> torch.Tensor:
    return sum(v for k, v in terms.items() if k.startswith("loss_"))
