"""Differentiable batched forward kinematics (pytorch-kinematics) with a floating root, and the centre of mass
on top of it.

Rotation helpers come from ``pytorch_kinematics.transforms`` (quaternions w,x,y,z, as MuJoCo).
"""

from xmorph.kinematics.com import CenterOfMass, support_order
from xmorph.kinematics.fk import FKResult, ForwardKinematics

__all__ = ["CenterOfMass", "FKResult", "ForwardKinematics", "support_order"]
