"""MuJoCo models: MJCF loading and composition (dm_control.mjcf) and compiled models with spec gains."""

from xmorph.sim.model import RobotModel, build_model, standing_qpos

__all__ = ["RobotModel", "build_model", "standing_qpos"]
