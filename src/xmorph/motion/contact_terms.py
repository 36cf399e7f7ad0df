"""Differentiable foot-contact terms shared by the retargeter's and the corrector's losses.

Shapes: any leading dims ``...``, frames T, feet K. ``height`` [..., T, K] is each foot's contact-surface
height above the ground (m, < 0 = inside it), ``foot_pos`` [..., T, K, 3] world positions (m), ``weight``
[..., T, K] contact weights (no gradient expected). ``skating`` and ``grounding`` are the paper's (Tables 6
and 9). ``scuffing`` and ``support`` go beyond it: Table 1's foot slip counts *every* foot near the ground,
so a foot that moves there must stop or lift (``scuffing``, or ``clearance`` with a set step height), and
lifting must not turn into hovering (``support``).
"""

from __future__ import annotations

import torch


def _weighted_mean(x: torch.Tensor, weight: torch.Tensor | None) -> torch.Tensor:
    if weight is None:
        return x.mean()
    w = weight.to(x.dtype).expand_as(x)
    return (x * w).sum() / w.sum().clamp(min=1e-6)


def horizontal_steps(foot_pos: torch.Tensor, fps: float) -> torch.Tensor:
    """Horizontal speed [..., T − 1, K] (m/s) of each step t → t + 1 of points [..., T, K, 3]."""
    return (foot_pos[..., 1:, :, :2] - foot_pos[..., :-1, :, :2]).norm(dim=-1) * fps


def step_heights(height: torch.Tensor) -> torch.Tensor:
    """Mean height [..., T − 1, K] (m) of each step t → t + 1 of heights [..., T, K]."""
    return 0.5 * (height[..., 1:, :] + height[..., :-1, :])


def clearance_shortfall(height: torch.Tensor, speed: torch.Tensor, target: float, speed_scale: float) -> torch.Tensor:
    """Per foot max(target − h, 0)² · tanh(u / speed_scale) (m²) of heights h (m) and horizontal speeds u (m/s) of
    the same shape: how far a moving foot stays under the step height ``target`` (a still foot scores 0)."""
    return (target - height).clamp(min=0.0).square() * torch.tanh(speed / max(speed_scale, 1e-6))


def skating(foot_pos: torch.Tensor, weight: torch.Tensor, fps: float,
            step_weight: torch.Tensor | None = None) -> torch.Tensor:
    """Contact-weighted mean horizontal foot speed (m/s), the authors' skating loss.

    Step t → t + 1 weighs the mean of the weights at t and t + 1 (× ``step_weight`` [..., T − 1] if given);
    0 iff every weighted foot keeps its xy position, or nothing is weighted.
    """
    w = 0.5 * (weight[..., 1:, :] + weight[..., :-1, :])
    if step_weight is not None:
        w = w * step_weight.unsqueeze(-1)
    return _weighted_mean(horizontal_steps(foot_pos, fps), w)


def grounding(height: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
    """Contact-weighted mean squared contact-surface height (m²): penalises floating and penetration alike.

    0 iff every weighted foot rests exactly on the ground (h = 0), or nothing is weighted.
    """
    return _weighted_mean(height ** 2, weight)


def scuffing(foot_pos: torch.Tensor, height: torch.Tensor, margin: float, fps: float,
             step_weight: torch.Tensor | None = None) -> torch.Tensor:
    """Mean horizontal foot speed (m/s) weighted by the foot's own nearness to the ground, differentiated.

    Step t → t + 1 weighs exp(−(max(h̄, 0)/margin)²) at the step's mean height h̄, *with* gradient: a foot moving
    near the ground lowers the term by stopping or by lifting (swing clearance). ``step_weight`` [..., T − 1]
    (e.g. 1 where both frames are real) masks steps. 0 iff no foot moves within a few margins of the ground.
    """
    step = horizontal_steps(foot_pos, fps)
    h = step_heights(height).clamp(min=0.0)
    near = torch.exp(-(h / max(margin, 1e-3)) ** 2)
    return _weighted_mean(step * near, None if step_weight is None else step_weight.unsqueeze(-1))


def clearance(foot_pos: torch.Tensor, height: torch.Tensor, target: float, speed_scale: float, fps: float,
              step_weight: torch.Tensor | None = None) -> torch.Tensor:
    """Mean over steps and feet of max(target − h̄, 0)² · tanh(u / speed_scale) (m²), differentiated.

    h̄ is the step's mean contact-surface height, u its horizontal speed (m/s). A foot that moves lower than
    ``target`` (m) costs, a still foot or one above ``target`` does not: swings reach a step height, stance feet
    stay put. ``step_weight`` [..., T − 1] masks steps. 0 iff every moving foot clears ``target``.
    """
    cost = clearance_shortfall(step_heights(height), horizontal_steps(foot_pos, fps), target, speed_scale)
    return _weighted_mean(cost, None if step_weight is None else step_weight.unsqueeze(-1))


def support(height: torch.Tensor, frame_weight: torch.Tensor | None = None, feet: int = 1) -> torch.Tensor:
    """Mean |h| (m) of the ``feet`` lowest feet per frame, weighted by ``frame_weight`` [..., T] (e.g. real frames ×
    the source's contact) when given.

    0 iff on every weighted frame ``feet`` feet rest exactly on the ground: the motion neither hovers nor sinks,
    whichever feet are the ones down (1: some foot; 2: a trot's diagonal pair; 3: a hexapod's tripod).
    """
    lowest = height.topk(min(feet, height.shape[-1]), dim=-1, largest=False).values      # [..., T, feet]
    return _weighted_mean(lowest.abs().mean(dim=-1), frame_weight)
