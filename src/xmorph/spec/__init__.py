"""Declarative specs: robots (``specs/robots``) and retargeting tasks (``specs/tasks``)."""

from xmorph.spec.paths import available, find_spec
from xmorph.spec.robot import Mount, RobotSpec, load_robot
from xmorph.spec.task import Correspondence, EndEffectorPair, TaskSpec, load_task

__all__ = ["Correspondence", "EndEffectorPair", "Mount", "RobotSpec", "TaskSpec", "available", "find_spec",
           "load_robot", "load_task"]
