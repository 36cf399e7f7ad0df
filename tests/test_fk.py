"""FK against MuJoCo: 100 random configurations with random root poses, every shipped robot."""

import mujoco
import numpy as np
import torch
from pytorch_kinematics.transforms import random_quaternions

from xmorph.kinematics import ForwardKinematics
from xmorph.sim import build_model


def _random_configs(spec, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = spec.joint_limits.T
    q = rng.uniform(lo, hi, size=(n, spec.num_joints))
    root_pos = rng.uniform(-2.0, 2.0, size=(n, 3))
    torch.manual_seed(seed)
    root_quat = random_quaternions(n, dtype=torch.float64).numpy()
    return q, root_pos, root_quat


def test_fk_matches_mj_kinematics(robot):
    robot_model = build_model(robot, scene=False)
    model, data = robot_model.model, mujoco.MjData(robot_model.model)
    fk = ForwardKinematics(robot)
    q, root_pos, root_quat = _random_configs(robot, 100, seed=0)
    if robot.fixed_base:
        out = fk(torch.tensor(q, dtype=torch.float32))
    else:
        out = fk(torch.tensor(q, dtype=torch.float32), torch.tensor(root_pos, dtype=torch.float32),
                 torch.tensor(root_quat, dtype=torch.float32))
    expected = np.zeros((100, len(fk.names), 3))
    for i in range(100):
        data.qpos[:] = model.qpos0
        data.qpos[robot_model.qpos_index] = q[i]
        if robot_model.root_qpos is not None:
            data.qpos[robot_model.root_qpos] = np.concatenate([root_pos[i], root_quat[i]])
        mujoco.mj_kinematics(model, data)
        for k, name in enumerate(fk.names):
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            expected[i, k] = data.xpos[body] if body >= 0 else data.site(name).xpos
    err = np.abs(out.pos.numpy().astype(np.float64) - expected).max()
    assert err <= 1e-5, f"{robot.name}: max FK position error {err:.2e} m"
    assert set(robot.points) <= set(fk.names)


def test_fk_is_differentiable_and_batched():
    from xmorph.spec import load_robot

    spec = load_robot("go2")
    fk = ForwardKinematics(spec, frames=spec.feet)
    q = torch.tensor(spec.default_pose, dtype=torch.float32).expand(2, 5, -1).clone().requires_grad_(True)
    out = fk(q, torch.zeros(2, 5, 3), torch.tensor([1.0, 0, 0, 0]).expand(2, 5, 4))
    assert out.pos.shape == (2, 5, 4, 3) and out.rot.shape == (2, 5, 4, 3, 3)
    out.pos[..., 2].sum().backward()
    assert torch.isfinite(q.grad).all() and q.grad.abs().sum() > 0
