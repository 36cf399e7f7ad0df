"""Physical sanity checks of a robot spec in MuJoCo."""

from __future__ import annotations

import mujoco
import numpy as np

from xmorph.sim.model import build_model, standing_qpos


def hold_default_pose(spec, seconds: float = 2.0) -> dict[str, float]:
    """Start standing on the floor and hold the default pose with the spec's PD gains.

    Returns:
        ``max_height_error_m``: max |z_root − nominal_base_height| over the run (0 for fixed bases),
        ``final_tilt_deg``: angle between the root's z axis and the world's z axis at the end,
        ``max_joint_error_rad``: max |q − default_pose| over the run.
    """
    robot = build_model(spec, scene=True)
    model, data = robot.model, mujoco.MjData(robot.model)
    data.qpos[:] = standing_qpos(spec, robot)
    data.ctrl[robot.actuator_index] = spec.default_pose
    mujoco.mj_forward(model, data)
    root = model.body(spec.root_body).id
    height_err, joint_err = 0.0, 0.0
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)
        if not spec.fixed_base:
            height_err = max(height_err, abs(float(data.xpos[root, 2]) - spec.nominal_base_height))
        joint_err = max(joint_err, float(np.abs(data.qpos[robot.qpos_index] - spec.default_pose).max()))
    up = data.xmat[root].reshape(3, 3)[:, 2]
    tilt = float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))))
    return {"max_height_error_m": height_err, "final_tilt_deg": tilt, "max_joint_error_rad": joint_err}
