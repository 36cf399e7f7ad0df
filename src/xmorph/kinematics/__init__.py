"""Differentiable batched forward kinematics (pytorch-kinematics) with a floating root.

Rotation helpers come from ``pytorch_kinematics.transforms`` (quaternions w,x,y,z, as MuJoCo).
"""

from xmorph.kinematics.fk import FKResult, ForwardKinematics

__all__ = ["FKResult", "ForwardKinematics"]
