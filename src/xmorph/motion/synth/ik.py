"""Batched damped-least-squares (Levenberg–Marquardt) whole-body IK over all frames at once.

Per frame, with point errors e (weights w), the geometric Jacobian J and a pull toward a reference pose:

    (Jᵀ W J + λ I + diag(μ)) Δq = Jᵀ W e + diag(μ) (q_ref − q),     q ← clamp(q + Δq, limits)

μ is ``pull`` for joints that move no weighted point in that frame (they settle at ``q_ref``) and
``pull_task`` (tiny) for the others (it only resolves redundancy). Converged frames drop out of the batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from xmorph.motion.synth.kinematics import DTYPE, TreeKinematics


@dataclass
class IKResult:
    q: torch.Tensor          # [B, n]
    error: torch.Tensor      # [B, P] point error norms (m), weighted points only (0 elsewhere)
    iterations: int


def solve_ik(kin: TreeKinematics, root_pos: torch.Tensor, root_rot: torch.Tensor, targets: torch.Tensor,
             weights: torch.Tensor, q_ref: torch.Tensor, limits: torch.Tensor, q_init: torch.Tensor | None = None,
             iterations: int = 40, tol: float = 2e-6, damping: float = 1e-6, pull: float = 1.0,
             pull_task: float = 1e-7, max_step: float = 0.35, chunk: int = 6000) -> IKResult:
    """Joint positions [B, n] placing ``kin.points`` at ``targets`` [B, P, 3] (world) with weights [B, P].

    ``root_pos`` [B, 3], ``root_rot`` [B, 3, 3]: the root pose (given, not solved); ``q_ref`` [B, n]
    the reference pose; ``limits`` [n, 2] joint ranges (projection every iteration).
    """
    batch, n = q_ref.shape
    q = (q_init if q_init is not None else q_ref).clone().to(DTYPE)
    lo, hi = limits[:, 0].to(DTYPE), limits[:, 1].to(DTYPE)
    q = torch.minimum(torch.maximum(q, lo), hi)
    moved = ((weights[:, :, None] > 0) & kin.mask[None]).any(1)                # [B, n]
    mu = torch.where(moved, torch.tensor(pull_task, dtype=DTYPE), torch.tensor(pull, dtype=DTYPE))
    error = torch.zeros(batch, len(kin.points), dtype=DTYPE)
    eye = torch.eye(n, dtype=DTYPE)
    used = 0
    for start in range(0, batch, chunk):
        idx = torch.arange(start, min(batch, start + chunk))
        for it in range(iterations):
            pts, jac = kin.forward(q[idx], root_pos[idx], root_rot[idx], jacobian=True)
            w = weights[idx]
            e = targets[idx] - pts                                                # [b, P, 3]
            err = e.norm(dim=-1) * (w > 0)
            error[idx] = err
            qi = q[idx]
            step_ref = q_ref[idx] - qi
            done = (err.max(dim=-1).values < tol) & ((step_ref.abs() * (~moved[idx])).max(-1).values < 1e-6)
            if it > 0 and done.all():
                break
            keep = ~done if it > 0 else torch.ones_like(done)
            idx, e, jac, w, qi, step_ref = idx[keep], e[keep], jac[keep], w[keep], qi[keep], step_ref[keep]
            j = jac.reshape(len(idx), -1, n)                                       # [b, 3P, n]
            wv = w.repeat_interleave(3, dim=1)                                      # [b, 3P]
            jt = (j * wv[:, :, None]).transpose(1, 2)
            h = jt @ j + torch.diag_embed(mu[idx] + damping) + 0 * eye
            g = (jt @ e.reshape(len(idx), -1, 1)).squeeze(-1) + mu[idx] * step_ref
            dq = torch.linalg.solve(h, g)
            dq = dq.clamp(-max_step, max_step)   # per joint, so one unreachable limb does not slow the others
            q[idx] = torch.minimum(torch.maximum(qi + dq, lo), hi)
            used = max(used, it + 1)
        if len(idx):
            pts = kin.forward(q[idx], root_pos[idx], root_rot[idx])
            error[idx] = (targets[idx] - pts).norm(dim=-1) * (weights[idx] > 0)
    return IKResult(q=q, error=error, iterations=used)
