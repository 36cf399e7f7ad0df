"""FK against MuJoCo: 100 random configurations with random root poses, every shipped robot."""

import pytest
import torch

from xmorph.errors import XMorphError
from xmorph.kinematics import ForwardKinematics
from xmorph.kinematics.validate import fk_max_error
from xmorph.spec.robot import load_robot


def test_fk_matches_mj_kinematics(robot):
    """All bodies and sites, 100 random in-limit configurations and random root poses, against mj_kinematics."""
    err = fk_max_error(robot, n=100, seed=0)
    assert err <= 1e-5, f"{robot.name}: max FK position error {err:.2e} m"
    assert set(robot.points) <= set(ForwardKinematics(robot).names)


def test_fk_is_differentiable_and_batched():
    from xmorph.spec import load_robot

    spec = load_robot("go2")
    fk = ForwardKinematics(spec, frames=spec.feet)
    q = torch.tensor(spec.default_pose, dtype=torch.float32).expand(2, 5, -1).clone().requires_grad_(True)
    out = fk(q, torch.zeros(2, 5, 3), torch.tensor([1.0, 0, 0, 0]).expand(2, 5, 4))
    assert out.pos.shape == (2, 5, 4, 3) and out.rot.shape == (2, 5, 4, 3, 3)
    out.pos[..., 2].sum().backward()
    assert torch.isfinite(q.grad).all() and q.grad.abs().sum() > 0


def test_unknown_frame_names_the_robot_and_the_known_frames():
    with pytest.raises(XMorphError, match=r"go2: no body or site named \['FL_paw'\].*FL_foot"):
        ForwardKinematics(load_robot("go2"), frames=["FL_paw"])


def test_center_of_mass_matches_mujoco_subtree_com(robot):
    """Random in-limit joints and (floating base) a random root pose: CoM = MuJoCo's subtree_com of the root body."""
    import mujoco
    import numpy as np

    from xmorph.kinematics.com import CenterOfMass
    from xmorph.sim.model import build_model

    rng = np.random.default_rng(0)
    rm = build_model(robot, scene=False)
    m, d = rm.model, mujoco.MjData(rm.model)
    com = CenterOfMass(robot, dtype=torch.float64)
    lo, hi = np.asarray(robot.joint_limits).T
    for _ in range(5):
        q = lo + (hi - lo) * rng.random(len(lo))
        d.qpos[:] = m.qpos0
        d.qpos[rm.qpos_index] = q
        root = None
        if rm.root_qpos is not None:
            quat = rng.normal(size=4)
            root = np.r_[rng.normal(size=3), quat / np.linalg.norm(quat)]
            d.qpos[rm.root_qpos] = root
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        args = (torch.tensor(root[:3]), torch.tensor(root[3:])) if root is not None else ()
        got, _ = com(torch.tensor(q), *args)
        assert torch.allclose(got, torch.tensor(d.subtree_com[m.body(robot.root_body).id]), atol=1e-6), robot.name


def test_support_order_goes_counter_clockwise():
    from xmorph.kinematics.com import support_order

    go2 = load_robot("go2")
    assert [go2.feet[i] for i in support_order(go2, go2.feet)] == ["RR_foot", "FR_foot", "FL_foot", "RL_foot"]
