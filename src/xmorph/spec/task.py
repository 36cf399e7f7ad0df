"""TaskSpec: the retargeting specification C^{h→r} for one source/target pair and task family.

It says only which semantic parts correspond, which points are contacts and which end-effectors
must match; the robots themselves come from their robot specs (paper Appendix A, Table 5).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from xmorph.errors import SpecError, closest
from xmorph.spec.paths import find_spec
from xmorph.spec.robot import RobotSpec, load_robot
from xmorph.spec.yaml_io import Fields, read_yaml

FAMILIES = ("locomotion", "loco_manip")
TASK_KEYS = ("name", "description", "family", "source", "target", "correspondences", "contacts", "end_effectors")
GROUP_KEYS = ("source", "target")


@dataclass(frozen=True)
class Correspondence:
    """A shared latent body part: ``source_parts`` of the source robot ↔ ``target_parts`` of the target."""

    name: str
    source_parts: tuple[str, ...]
    target_parts: tuple[str, ...]


@dataclass(frozen=True)
class EndEffectorPair:
    """A source point that the target point must follow (loco-manipulation), both point names."""

    source: str
    target: str


@dataclass
class TaskSpec:
    """A resolved retargeting spec; every name is checked against the two robot specs."""

    name: str
    file: Path
    family: str
    source: RobotSpec
    target: RobotSpec
    correspondences: list[Correspondence]
    source_contacts: list[str]
    target_contacts: list[str]
    end_effectors: list[EndEffectorPair]
    description: str = ""

    def joints_of(self, side: str, group: Correspondence) -> list[str]:
        """Joint names of ``group`` on ``side`` ('source' or 'target'), in MJCF order."""
        robot = self.source if side == "source" else self.target
        parts = group.source_parts if side == "source" else group.target_parts
        members = {j for p in parts for j in robot.parts[p]}
        return [j for j in robot.joint_names if j in members]

    def summary(self) -> dict[str, Any]:
        return {
            "name": self.name, "file": str(self.file), "family": self.family,
            "source": self.source.name, "target": self.target.name,
            "correspondences": {c.name: {"source": list(c.source_parts), "target": list(c.target_parts)}
                                for c in self.correspondences},
            "contacts": {"source": self.source_contacts, "target": self.target_contacts},
            "end_effectors": [{"source": e.source, "target": e.target} for e in self.end_effectors],
        }


def load_task(name_or_path: str | Path) -> TaskSpec:
    """Load and validate a task spec by name (search path) or path. Raises :class:`SpecError`."""
    path = find_spec("tasks", name_or_path)
    top = Fields(read_yaml(path), path, "", TASK_KEYS)
    file = str(path)
    family = top.get("family", str, fix=f"one of {FAMILIES}")
    if family not in FAMILIES:
        raise top.error("family", f"unknown family {family!r}", f"valid: {', '.join(FAMILIES)}")
    source = load_robot(top.get("source", str, fix="e.g. source: g1"), file, "source")
    target = load_robot(top.get("target", str, fix="e.g. target: go2"), file, "target")

    groups = top.get("correspondences", dict, fix="map shared part names to {source: [...], target: [...]}")
    if not groups:
        raise top.error("correspondences", "no correspondence given", "map at least one shared part")
    correspondences, used = [], {"source": {}, "target": {}}
    for gname, raw in groups.items():
        g = Fields(raw, path, f"correspondences.{gname}", GROUP_KEYS)
        sides = {}
        for side, robot in (("source", source), ("target", target)):
            parts = g.names(side)
            if not parts:
                raise g.error(side, "empty part list", f"parts of {robot.name}: {', '.join(robot.parts)}")
            for i, part in enumerate(parts):
                if part not in robot.parts:
                    raise g.error(f"{side}[{i}]", f"{part!r} is no part of robot {robot.name!r}",
                                  closest(part, list(robot.parts)))
                if part in used[side]:
                    raise g.error(f"{side}[{i}]", f"part {part!r} is already in correspondence {used[side][part]!r}",
                                  "a part belongs to one correspondence")
                used[side][part] = gname
            sides[side] = tuple(parts)
        correspondences.append(Correspondence(str(gname), sides["source"], sides["target"]))

    contacts = Fields(top.data.get("contacts", {}), path, "contacts", GROUP_KEYS)
    contact_lists = {}
    for side, robot in (("source", source), ("target", target)):
        names = contacts.names(side, robot.feet)
        valid = _points(robot)
        for i, point in enumerate(names):
            if point not in valid:
                ordered = robot.points + sorted(valid - set(robot.points))  # the robot's feet and EEs first
                raise contacts.error(f"{side}[{i}]", f"{point!r} is no point of robot {robot.name!r}",
                                     closest(point, ordered))
        contact_lists[side] = names

    pairs = []
    raw_pairs = top.get("end_effectors", list, [])
    for i, raw in enumerate(raw_pairs):
        e = Fields(raw, path, f"end_effectors[{i}]", GROUP_KEYS)
        ends = {}
        for side, robot in (("source", source), ("target", target)):
            name = e.get(side, str)
            point = robot.end_effectors.get(name, name)
            if point not in _points(robot):
                valid = sorted(set(robot.end_effectors) | _points(robot))
                raise e.error(side, f"{name!r} is no end-effector or point of robot {robot.name!r}",
                              closest(name, valid))
            ends[side] = point
        pairs.append(EndEffectorPair(ends["source"], ends["target"]))
    if family == "loco_manip" and not pairs:
        raise top.error("end_effectors", "a loco_manip task needs at least one end-effector pair",
                        "e.g. - {source: right_hand, target: gripper}")
    return TaskSpec(name=top.get("name", str), file=path, family=family, source=source, target=target,
                    correspondences=correspondences, source_contacts=contact_lists["source"],
                    target_contacts=contact_lists["target"], end_effectors=pairs,
                    description=top.get("description", str, ""))


def _points(robot: RobotSpec) -> set[str]:
    model = robot.robot_model
    return {model.body(b).name for b in range(1, model.nbody)} | {model.site(s).name for s in range(model.nsite)}


def spec_kind(path: str | Path) -> str:
    """'robot', 'task' or 'recipe', from the file's keys (used by ``xmorph spec check``)."""
    data = read_yaml(path)
    if "task" in data or "extends" in data or "profiles" in data:
        return "recipe"
    if "family" in data or "correspondences" in data:
        return "task"
    if "mjcf" in data or "compose" in data:
        return "robot"
    raise SpecError(str(path), "", "neither a robot spec (has 'mjcf' or 'compose'), a task spec (has 'family') "
                    "nor a recipe (has 'task')", "see docs/specs.md")
