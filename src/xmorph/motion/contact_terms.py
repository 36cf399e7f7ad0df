"""Differentiable foot-contact terms shared by the retargeter's and the corrector's losses.

Shapes: any leading dims ``...``, frames T, feet K. ``height`` [..., T, K] is each foot's contact-surface
height above the ground (m, < 0 = inside it), ``foot_pos`` [..., T, K, 3] world positions (m), ``weight``
[..., T, K] contact weights (no gradient expected). ``skating`` and ``grounding`` are the paper's (Tables 6
and 9). ``scuffing`` and ``support`` go beyond it: Table 1's foot slip counts *every* foot near the ground,
so a foot that moves there must stop or lift (``scuffing``, or ``clearance`` with a set step height), and
lifting must not turn into hovering (``support``), and a still robot must stand balanced over the feet it
stands on (``balance``, which also needs the centre of mass).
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


def support_margin(point_xy: torch.Tensor, feet_xy: torch.Tensor, down: torch.Tensor) -> torch.Tensor:
    """Signed distance [...] (m) of ``point_xy`` [..., 2] to the support polygon of the feet ``down`` [..., K]
    (bool) at ``feet_xy`` [..., K, 2], the feet listed counter-clockwise around the body
    (:func:`xmorph.kinematics.com.support_order`); positive inside.

    The polygon's edges join each foot down to the next one down in that order, and the distance is the least
    one to their lines: exact inside the polygon, a lower bound of the distance outside it. With two feet
    down it is −(distance to their line); with fewer, NaN.
    """
    k = feet_xy.shape[-2]
    idx = torch.arange(k, device=feet_xy.device)
    nxt = torch.full(down.shape, -1, dtype=torch.long, device=feet_xy.device)
    for offset in range(k - 1, 0, -1):      # the nearest following foot down is written last
        j = (idx + offset) % k
        nxt = torch.where(down[..., j], j.expand_as(nxt), nxt)
    edge_start = down & (nxt >= 0)
    end = feet_xy.gather(-2, nxt.clamp(min=0).unsqueeze(-1).expand(*nxt.shape, 2))
    edge = end - feet_xy
    inward = torch.stack([-edge[..., 1], edge[..., 0]], -1) / edge.norm(dim=-1, keepdim=True).clamp(min=1e-6)
    dist = ((point_xy.unsqueeze(-2) - feet_xy) * inward).sum(-1)
    dist = torch.where(edge_start, dist, torch.full_like(dist, float("inf"))).min(-1).values
    return torch.where(down.sum(-1) >= 2, dist, torch.full_like(dist, float("nan")))


def balance(com_xy: torch.Tensor, feet_xy: torch.Tensor, height: torch.Tensor, frame_weight: torch.Tensor,
            margin: float, down_height: float) -> torch.Tensor:
    """Static balance (m²) of a standing motion: on the frames weighted by ``frame_weight`` [..., T] (the still
    ones), the feet within ``down_height`` (m) of the ground rest on it and the centre of mass ``com_xy``
    [..., T, 2] lies at least ``margin`` (m) inside their support polygon (:func:`support_margin`; feet in
    counter-clockwise order).

    Mean over weighted frames of max(margin − d, 0)² plus the mean h² of their feet down. Frames with fewer
    than two feet down add only the second part (``support`` is the term that puts feet down). 0 iff every
    weighted frame stands statically balanced on feet that touch the ground.
    """
    down = height.detach() <= down_height
    d = support_margin(com_xy, feet_xy, down)
    d = torch.where(down.sum(-1) >= 2, d, torch.full_like(d, margin))   # no polygon: no CoM part (and no NaN grad)
    short = (margin - d).clamp(min=0.0).square()
    w = frame_weight.to(height.dtype)
    grounded = (height.square() * down).sum(-1) / down.sum(-1).clamp(min=1)
    return _weighted_mean(short + grounded, w)
