"""FK accuracy against MuJoCo's own kinematics (``mujoco.mj_kinematics``)."""

from __future__ import annotations

import mujoco
import numpy as np
import torch
from pytorch_kinematics.transforms import random_quaternions

from xmorph.kinematics.fk import ForwardKinematics
from xmorph.sim.model import build_model


def random_configurations(spec, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` joint configurations uniform in the limits [n, J], root positions in ±2 m [n, 3], random unit quats [n, 4]."""
    rng = np.random.default_rng(seed)
    lo, hi = spec.joint_limits.T
    torch.manual_seed(seed)
    return (rng.uniform(lo, hi, size=(n, spec.num_joints)), rng.uniform(-2.0, 2.0, size=(n, 3)),
            random_quaternions(n, dtype=torch.float64).numpy())


def mujoco_positions(spec, names: list[str], q: np.ndarray, root_pos: np.ndarray, root_quat: np.ndarray) -> np.ndarray:
    """World positions [n, K, 3] of bodies/sites ``names`` from ``mj_kinematics`` (root ignored for fixed bases)."""
    robot = build_model(spec, scene=False)
    model, data = robot.model, mujoco.MjData(robot.model)
    out = np.zeros((len(q), len(names), 3))
    for i in range(len(q)):
        data.qpos[:] = model.qpos0
        data.qpos[robot.qpos_index] = q[i]
        if robot.root_qpos is not None:
            data.qpos[robot.root_qpos] = np.concatenate([root_pos[i], root_quat[i]])
        mujoco.mj_kinematics(model, data)
        for k, name in enumerate(names):
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            out[i, k] = data.xpos[body] if body >= 0 else data.site(name).xpos
    return out


def fk_max_error(spec, n: int = 100, seed: int = 0, dtype: torch.dtype = torch.float32) -> float:
    """Max |FK − mj_kinematics| position error (m) over ``n`` random configurations and root poses, all frames."""
    fk = ForwardKinematics(spec, dtype=dtype)
    q, root_pos, root_quat = random_configurations(spec, n, seed)
    as_t = lambda x: torch.as_tensor(x, dtype=dtype)  # noqa: E731
    out = fk(as_t(q)) if spec.fixed_base else fk(as_t(q), as_t(root_pos), as_t(root_quat))
    expected = mujoco_positions(spec, fk.names, q, root_pos, root_quat)
    return float(np.abs(out.pos.double().numpy() - expected).max())
