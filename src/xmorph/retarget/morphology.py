"""Token layout, attention mask and morphology descriptor of one side of a task, from the specs alone.

Shared latent parts: one per task correspondence (in the task's order), then ``root`` (root motion).
Tokens of one frame, in order: ``[part tokens (P) | joint tokens (n, MJCF order) | lin-vel | yaw-rate]``.

Attention mask (PAN's rule, additive, 0 = may attend, −inf = may not; rows attend to columns):
- a part token sees itself, the joint tokens of its correspondence on this side, and the two root tokens;
- a joint token sees its own part token, the joints of its part and the root tokens; a joint in no
  correspondence (e.g. the G1 waist in a legs-only task) sees the other such joints and the root tokens;
- the two root-motion tokens see every token (the paper's addition).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch

from xmorph.spec.robot import RobotSpec
from xmorph.spec.task import TaskSpec

SIDES = ("source", "target")
DESCRIPTOR_SIZE = 11  # per joint: body offset (3), axis (3), lower, upper, depth, in-part slot, part size


@dataclass
class SideLayout:
    """Where each joint of one robot goes in the shared part space of a task."""

    robot: RobotSpec
    side: str
    parts: list[str]           # shared part names (correspondences), without "root"
    joint_part: list[int]      # per joint: index into ``parts``, or -1 if in no correspondence
    joint_slot: list[int]      # per joint: position within its part (or within the uncovered set)

    @property
    def num_joints(self) -> int:
        return len(self.joint_part)

    @property
    def num_parts(self) -> int:
        """Shared latent parts including ``root``."""
        return len(self.parts) + 1

    @property
    def part_names(self) -> list[str]:
        return [*self.parts, "root"]

    @property
    def num_tokens(self) -> int:
        return len(self.parts) + self.num_joints + 2

    def joints_in(self, part: int) -> list[int]:
        return [j for j, p in enumerate(self.joint_part) if p == part]

    @cached_property
    def attention_mask(self) -> torch.Tensor:
        """Additive mask [S, S] (float32, 0 or −inf), S = :attr:`num_tokens`; see the module docstring."""
        P, n = len(self.parts), self.num_joints
        allow = torch.zeros(P + n + 2, P + n + 2, dtype=torch.bool)
        root = [P + n, P + n + 1]
        for p in range(P):
            members = [P + j for j in self.joints_in(p)]
            allow[p, [p, *members, *root]] = True
            for m in members:
                allow[m, [p, *members, *root]] = True
        loose = [P + j for j in self.joints_in(-1)]
        for m in loose:
            allow[m, [*loose, *root]] = True
        allow[root, :] = True
        mask = torch.zeros(allow.shape)
        mask[~allow] = float("-inf")
        return mask

    def descriptor(self) -> torch.Tensor:
        """Morphology descriptor [n, DESCRIPTOR_SIZE] from the MJCF: the input of the skeleton encoder."""
        model = self.robot.robot_model
        rows = []
        for j, name in enumerate(self.robot.joint_names):
            jid = model.joint(name).id
            body = int(model.jnt_bodyid[jid])
            depth, b = 0, body
            while b > 0:
                depth, b = depth + 1, int(model.body_parentid[b])
            lo, hi = self.robot.joint_limits[j]
            part = self.joint_part[j]
            size = len(self.joints_in(part))
            rows.append([*model.body_pos[body], *model.jnt_axis[jid], lo, hi, depth / 10.0,
                         self.joint_slot[j] / max(size, 1), size / 10.0])
        return torch.tensor(np.asarray(rows), dtype=torch.float32)


def side_layout(task: TaskSpec, side: str) -> SideLayout:
    """The :class:`SideLayout` of ``side`` ('source' or 'target') of ``task``."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    robot = task.source if side == "source" else task.target
    part_of = {}
    for p, group in enumerate(task.correspondences):
        for joint in task.joints_of(side, group):
            part_of[joint] = p
    joint_part = [part_of.get(j, -1) for j in robot.joint_names]
    counters: dict[int, int] = {}
    slots = []
    for p in joint_part:
        slots.append(counters.get(p, 0))
        counters[p] = counters.get(p, 0) + 1
    return SideLayout(robot, side, [c.name for c in task.correspondences], joint_part, slots)
