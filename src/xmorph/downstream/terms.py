"""Task terms, registered in the tracking env's registries (:mod:`xmorph.track.terms`) so that a recipe's
``track:`` section lists them next to the tracker's. They read ``env.task_s``
(:class:`xmorph.downstream.env.TaskState`) and so need the task env (``xmorph train task``).

Progress is the door angle (rad) or the box's push along +x (m); ``env.task.success`` is its goal.
"""

from __future__ import annotations

import torch

from xmorph.errors import XMorphError
from xmorph.track.terms import observation, reward, termination


def _task(env):
    ts = getattr(env, "task_s", None)
    if ts is None:
        raise XMorphError("task terms (object_*, limb_*, task_*) need the task env: train with `xmorph train task`")
    return ts


def _to_base(env, v_w: torch.Tensor) -> torch.Tensor:
    """World vectors [N, 3] in the robot's base frame."""
    return (v_w.unsqueeze(1) @ env.s.root_rot).squeeze(1)


# ----------------------------------------------------------------------------------------- observations
@observation
def object_target_pos(env) -> torch.Tensor:
    """The object's target site (door handle / box rear face) relative to the root, base frame (m) [N, 3]."""
    return _to_base(env, _task(env).target_w - env.s.root_pos)


@observation
def limb_to_target(env) -> torch.Tensor:
    """Target site minus the task limb's point, base frame (m) [N, 3]."""
    ts = _task(env)
    return _to_base(env, ts.target_w - ts.limb_w)


@observation
def object_progress(env) -> torch.Tensor:
    """Progress (door angle, rad / box push, m) as a fraction of the goal [N, 1]."""
    return (_task(env).progress / env.task.success).unsqueeze(-1)


# ----------------------------------------------------------------------------------------- rewards
@reward
def task_progress(env) -> torch.Tensor:
    """clamp(progress / goal, 0, 1): how far the door is open / the box is pushed."""
    return (_task(env).progress / env.task.success).clamp(0.0, 1.0)


@reward
def limb_reach(env, sigma: float = 0.1) -> torch.Tensor:
    """exp(−‖target − limb‖² / σ²): the task limb near the object's target site."""
    ts = _task(env)
    return torch.exp(-(ts.target_w - ts.limb_w).square().sum(-1) / (sigma * sigma))


@reward
def limb_contact(env) -> torch.Tensor:
    """1 while the task limb's body touches the object."""
    return _task(env).contact.float()


@reward
def task_success(env) -> torch.Tensor:
    """1 when progress reaches the goal (with ``terminations: task_success`` a one-off bonus)."""
    return _task(env).success.float()


# ----------------------------------------------------------------------------------------- terminations
@termination(name="task_success")
def task_done(env) -> torch.Tensor:
    """Progress reached the goal: the episode ends (a success)."""
    return _task(env).success
