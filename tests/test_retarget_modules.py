"""Retargeter modules: built from every shipped task, TensorDict keys and shapes, the attention mask."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from retarget_helpers import tiny_config
from xmorph.errors import SpecError
from xmorph.retarget.config import TASK_LOSS_DEFAULTS, build_config
from xmorph.retarget.modules import (
    RetargetNet,
    discriminator_module,
    retarget_module,
    skeleton_batch,
)
from xmorph.retarget.morphology import side_layout
from xmorph.spec.task import load_task

TASKS = ["go2_locomotion", "go2_locomanip", "yuna_locomotion", "yuna_locomanip", "b2_z1_locomotion", "b2_z1_locomanip"]


@pytest.fixture(scope="module", params=TASKS)
def net(request):
    torch.manual_seed(0)
    return RetargetNet(load_task(request.param), tiny_config(request.param).model)


def test_shapes_both_directions(net):
    B, T = 2, 16
    K = len(net.task.correspondences) + 1
    for src, dst in (("source", "target"), ("target", "source")):
        n_src, n_dst = net.robot(src).num_joints, net.robot(dst).num_joints
        td = TensorDict({(src, "features"): torch.randn(B, T, n_src + 4),
                         (dst, "skeleton"): skeleton_batch(net, dst, B)}, batch_size=[B])
        retarget_module(net, src, dst)(td)
        assert td[src, "latent"].shape == (B, T // 4, K, net.cfg.latent_dim)
        assert td[dst, "skeleton_embedding"].shape == (B, K, net.cfg.skeleton_dim)
        assert td["retargeted", "features"].shape == (B, T, n_dst + 4)
        pos, root = net.disc_inputs(dst, td["retargeted", "features"])
        td[dst, "body_pos"], td[dst, "root_motion"] = pos, root
        discriminator_module(net, dst)(td)
        assert td[dst, "score"].shape[:1] == (B,) and torch.isfinite(td[dst, "score"]).all()


def test_root_height_channel_shapes():
    task = load_task("yuna_locomotion")
    cfg = tiny_config("yuna_locomotion").model
    cfg.root_height = True
    net = RetargetNet(task, cfg)
    n_src, n_dst = task.source.num_joints, task.target.num_joints
    assert net.feature_layout("target").size == n_dst + 5 and net.mean_target.shape == (n_dst + 5,)
    out = net.retarget(torch.randn(2, 16, n_src + 5))
    assert out.shape == (2, 16, n_dst + 5)
    assert net.disc_inputs("target", out)[1].shape == (2, 16, 4)   # the discriminator sees no height


def test_mask_follows_correspondences(net):
    task = net.task
    for side in ("source", "target"):
        layout = side_layout(task, side)
        robot = layout.robot
        P, n = len(task.correspondences), robot.num_joints
        allowed = layout.attention_mask == 0
        root = {P + n, P + n + 1}
        for p, group in enumerate(task.correspondences):
            joints = {P + robot.joint_names.index(j) for j in task.joints_of(side, group)}
            assert joints, f"{side} part {group.name} has no joints"
            assert set(allowed[p].nonzero().flatten().tolist()) == {p} | joints | root
            for j in joints:  # joint tokens stay inside their part
                assert set(allowed[j].nonzero().flatten().tolist()) == {p} | joints | root
        for r in root:  # root-motion tokens attend to everything
            assert allowed[r].all()
        covered = {j for g in task.correspondences for j in task.joints_of(side, g)}
        for j, name in enumerate(robot.joint_names):
            if name not in covered:
                assert not allowed[P + j, :P].any()


def test_part_token_ignores_other_parts():
    """Changing a joint outside a part leaves that part's encoder token untouched within a frame."""
    task = load_task("go2_locomanip")
    torch.manual_seed(0)
    net = RetargetNet(task, tiny_config("go2_locomanip").model).eval()
    enc = net.encoders["source"]
    x = torch.randn(1, 1, 33)
    tokens = lambda f: _part_outputs(enc, f)  # noqa: E731
    y = x.clone()
    y[0, 0, task.source.joint_names.index("left_shoulder_pitch_joint")] += 1.0
    a, b = tokens(x), tokens(y)
    legs = [c.name for c in task.correspondences].index("legs")
    left_arm = [c.name for c in task.correspondences].index("left_arm")
    assert torch.allclose(a[:, legs], b[:, legs]) and not torch.allclose(a[:, left_arm], b[:, left_arm])


def _part_outputs(enc, features):
    import math

    B, T, _ = features.shape
    x = features.reshape(B * T, -1)
    joints = enc.joint_mlp(x[:, : enc.n, None]) * math.sqrt(enc.d) + enc.joint_code
    root = torch.stack([enc.vel_mlp(x[:, enc.n: enc.n + 3]), enc.yaw_mlp(x[:, enc.n + 3: enc.n + 4])], 1)
    tokens = torch.cat([enc.part_tokens.expand(B * T, -1, -1), joints, root], 1)
    return enc.layers[0](tokens, enc.mask, enc.out_rows)


def test_descriptor_from_mjcf():
    task = load_task("b2_z1_locomanip")
    d = side_layout(task, "target").descriptor()
    assert d.shape == (task.target.num_joints, 11) and torch.isfinite(d).all()
    assert not torch.allclose(d[0], d[12])  # a leg joint and an arm joint differ


def test_config_defaults_and_errors():
    cfg = build_config({}, task="go2_locomotion")
    assert (cfg.model.token_dim, cfg.model.num_layers, cfg.model.conv_layers, cfg.model.kernel_size) == (32, 1, 2, 15)
    assert (cfg.train.batch_size, cfg.train.lr_g, cfg.train.lr_d) == (128, 1e-4, 1e-4)
    assert (cfg.loss.rec, cfg.loss.cycle_motion, cfg.loss.retar_vel, cfg.loss.grounding) == (2.5, 50.0, 250.0, 10.0)
    b2 = build_config({}, task="b2_z1_locomanip").loss
    assert (b2.joint_limits, b2.skating, b2.ee, b2.retar_yaw) == (0.01, 0.1, 0.5, 20.0)
    assert set(TASK_LOSS_DEFAULTS) == set(TASKS)
    assert build_config({"train": {"steps": 7}}, profile="quick").train.steps == 7
    with pytest.raises(SpecError, match="train.bach_size"):
        build_config({"train": {"bach_size": 3}}, file="r.yaml")
    with pytest.raises(SpecError, match="expected int"):
        build_config({"train": {"steps": "many"}})
    with pytest.raises(SpecError, match="unknown key"):
        build_config({"optimiser": {}})
    with pytest.raises(SpecError, match=r"r\.yaml.*retarget\.loss\.swing_scale: must be ≥ 0"):
        build_config({"loss": {"swing_scale": -0.5}}, file="r.yaml")
    with pytest.raises(SpecError, match=r"r\.yaml.*retarget\.train\.time_budget_s: must be ≥ 0"):
        build_config({"train": {"time_budget_s": -1.0}}, file="r.yaml")
