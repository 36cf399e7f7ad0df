"""The task environment: :class:`~xmorph.track.env.TrackingEnv` with a task object in every world.

Everything of the tracking env is reused as is: the batched ``mujoco.batch`` stepping, the observation /
reward / termination term registries (the task's terms live in :mod:`xmorph.downstream.terms`), domain
randomisation, the APEX action prior λ (the ``action`` prior variant) and the PPO loop. What this adds:

* the object (:mod:`xmorph.downstream.scene`), composed into the MJCF through ``build_scene`` and placed per
  world at every reset through ``place_scene`` (within the YAML ranges, no recompilation);
* ``env.task_s`` (:class:`TaskState`), refreshed with the robot state after every step / reset;
* episodes that start at the reference's first frame (the robot standing before the reach);
* reward shaping that fades: the rewards labelled in ``shaping`` get weight × max(0, 1 − it / iterations);
* the diagnostics ``task_progress``, ``task_success`` (the goal was reached in this episode, and the
  episode did not just end in a termination: kicking the object away and falling is no success) and
  ``task_reward`` (the reward without the shaping terms: the same for every prior variant) in each step's output.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from xmorph.downstream import terms as _terms  # noqa: F401  (registers the task terms)
from xmorph.downstream.config import DownstreamCfg
from xmorph.downstream.scene import Placement, add_objects
from xmorph.errors import XMorphError
from xmorph.track import terms as T
from xmorph.track.env import TrackingEnv


@dataclass
class TaskState:
    """Task quantities of the N worlds (float32 torch; world frame ``_w``)."""

    progress: torch.Tensor      # [N] door angle (rad) / box push along +x (m)
    target_w: torch.Tensor      # [N, 3] the object's target site (handle / rear face centre)
    limb_w: torch.Tensor        # [N, 3] the task limb's point
    contact: torch.Tensor       # [N] bool: the task limb's body touches the object
    success: torch.Tensor       # [N] bool: progress ≥ the recipe's ``success`` and the limb has touched the object
                                # (with ``hold_s`` > 0: both held together, limb on the object, for ``hold_s``)


class FirstFrameSampler:
    """Episode starts for the task: clip 0, frame 0 (the AdaptiveSampler interface, nothing to adapt)."""

    def sample(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        return torch.zeros(n, dtype=torch.long), torch.zeros(n, dtype=torch.long)

    def update(self, *args) -> None:
        pass

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class TaskEnv(TrackingEnv):
    """N worlds of ``cfg.robot`` with ``task``'s object; see the module docstring.

    Args:
        cfg: the variant's tracker config (observations, rewards incl. task terms, prior λ, PPO).
        task: the recipe's ``downstream:`` config.
        clips: the prior's reference clip(s); episodes follow ``clips[0]`` from its first frame.
        shaping: reward labels whose weight fades to 0 over ``shaping_iterations`` PPO iterations.
    """

    def __init__(self, cfg, task: DownstreamCfg, clips=None, num_envs: int | None = None, seed: int = 0,
                 shaping: tuple[str, ...] = (), shaping_iterations: int = 0, device: str = "cpu"):
        from xmorph.spec import load_robot

        spec = load_robot(cfg.robot)
        if task.limb not in spec.end_effectors:
            raise XMorphError(f"{task.file}: downstream.limb {task.limb!r} is not an end-effector of {spec.name} — "
                              f"valid: {', '.join(spec.end_effectors)}")
        point = spec.end_effectors[task.limb]
        robot = spec.robot_model
        self.task = task
        self.limb_point = spec.points.index(point)
        self.limb_body = robot.body(robot.site_bodyid[robot.site(point).id]).name if _is_site(robot, point) else point
        self.placement: Placement | None = None
        self.task_s: TaskState | None = None
        n = int(num_envs or cfg.env.num_envs)
        self.ep_contact = torch.zeros(n, dtype=torch.bool)     # the limb touched the object in this episode
        self.ep_success = torch.zeros(n, dtype=torch.bool)     # ... and the goal was reached
        self.held = torch.zeros(n, dtype=torch.long)           # control steps the goal has been held (``hold_s``)
        super().__init__(cfg, clips=clips, num_envs=num_envs, seed=seed, device=device)
        labels = [t.label for t in cfg.rewards]
        missing = [s for s in shaping if s not in labels]
        if missing:
            raise XMorphError(f"shaping reward {missing[0]!r} is not among the rewards ({', '.join(labels)})")
        self._shaping = torch.tensor([t.label in shaping for t in cfg.rewards], dtype=torch.bool)
        self._shaping_iterations = int(shaping_iterations)
        self._base_w = self._reward_w.clone()
        self.sampler = FirstFrameSampler()
        self._full_reset()

    # ------------------------------------------------------------------ scene hooks
    def build_scene(self, root) -> None:
        add_objects(root, self.task.scene, self.limb_body)

    def place_scene(self, ids: np.ndarray) -> None:
        if self.placement is None:
            self.placement = Placement(self.model, self.task.scene, self.N)
            self._origin = torch.from_numpy(self.placement.origin)          # a view: follows the placements
        mocap = self.batch.bind("mocap_pos") if self.task.scene.object == "door" else None
        self.placement.place(ids, self._qpos, mocap, self.np_rng)       # batch.reset zeroed the object's qvel
        self.ep_success[torch.as_tensor(ids)] = False
        self.ep_contact[torch.as_tensor(ids)] = False
        self.held[torch.as_tensor(ids)] = 0

    # ------------------------------------------------------------------ state and terms
    def _read_state(self, reset) -> None:
        super()._read_state(reset)
        p, t = self.placement, self._t
        if p.is_box:
            progress = (t["qpos"][:, p.qadr] - self._origin[:, 0]).float()
        else:
            progress = t["qpos"][:, p.qadr].float()
        target = t["site_xpos"][:, p.target_site].float()
        contact = t["sensordata"][:, p.sensor_adr] > 0
        self.ep_contact |= contact
        reached = progress >= self.task.success
        if self.task.hold_s > 0:      # after a step every world's count moves on; a reset zeroed its worlds' counts
            if reset is None:
                self.held = torch.where(reached & contact, self.held + 1, 0)
            success = self.held * self.control_dt >= self.task.hold_s - 1e-9
        else:
            success = reached & self.ep_contact
        self.task_s = TaskState(progress=progress, target_w=target, limb_w=self.s.points_w[:, self.limb_point],
                                contact=contact, success=success)
        self.ep_success |= self.task_s.success

    def shaping_scale(self) -> float:
        """Weight factor of the shaping rewards now: 1 → 0 linearly over ``shaping_iterations``."""
        if not self._shaping_iterations:
            return 0.0
        it = self.steps_done // self.cfg.ppo.steps_per_env
        return max(0.0, 1.0 - it / self._shaping_iterations)

    def _step_impl(self, tensordict):
        if bool(self._shaping.any()):
            self._reward_w = torch.where(self._shaping, self._base_w * self.shaping_scale(), self._base_w)
        out = super()._step_impl(tensordict)
        out["task_success"] = out["task_success"] * (~out["terminated"]).float()     # a fall is no success
        return out

    def _rewards(self) -> torch.Tensor:
        reward = super()._rewards()
        self._task_reward = reward
        if bool(self._shaping.any()) and self.shaping_scale() > 0:
            dt = self.control_dt if self.cfg.env.reward_dt_scale else 1.0
            shaped = sum(T.REWARDS[t.term](self, **t.params).float() * (float(w) * dt)
                         for t, w, on in zip(self.cfg.rewards, self._reward_w, self._shaping) if on)
            self._task_reward = reward - shaped
        return reward

    def _observations(self, finite: bool = False) -> dict[str, torch.Tensor]:
        out = super()._observations(finite)
        ts = self.task_s
        out["task_progress"] = ts.progress.unsqueeze(-1)
        out["task_success"] = self.ep_success.float().unsqueeze(-1)         # reached the goal in this episode
        out["task_reward"] = getattr(self, "_task_reward", torch.zeros(self.N)).reshape(self.N, 1).clone()
        return out


def _is_site(model, name: str) -> bool:
    try:
        model.site(name)
        return True
    except KeyError:
        return False
