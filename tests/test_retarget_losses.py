"""Each retargeter loss is zero exactly when it should be, and positive otherwise."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.objectives import LossModule

from retarget_helpers import tiny_config
from xmorph.motion import contact_terms as C
from xmorph.retarget import losses as L
from xmorph.retarget.modules import RetargetNet
from xmorph.spec.task import load_task


def test_reconstruction_and_cycle_terms():
    x, pos = torch.randn(2, 8, 5), torch.randn(2, 8, 3, 3)
    assert L.reconstruction_loss(x, x, pos, pos) == 0
    assert L.reconstruction_loss(x + 0.1, x, pos, pos) > 0
    assert L.reconstruction_loss(x, x, pos + 0.1, pos) > 0
    assert L.mse(x, x) == 0 and L.mse(x, -x) > 0


def test_lsgan():
    ones, zeros = torch.ones(4, 3), torch.zeros(4, 3)
    assert L.lsgan_generator_loss(ones) == 0 and L.lsgan_generator_loss(zeros) == 1
    assert L.lsgan_discriminator_loss(ones, zeros) == 0 and L.lsgan_discriminator_loss(zeros, ones) == 1


def test_velocity_mapping():
    v = torch.tensor([[0.03, 0.0, 0.1], [0.5, 0.5, 0.0], [3.0, 0.0, -0.2]])
    assert L.retarget_velocity_loss(v, v, 5.0, 5.0, 0.0) < 1e-12  # same robot scale: identity
    assert L.retarget_velocity_loss(v, v, 1.0, 1.0, 0.0) > 0  # speeds above vmax saturate
    assert L.retarget_velocity_loss(v * 0.5, v, 5.0, 5.0, 0.0) > 0
    # half the speed range: a source at vmax_src must move at vmax_dst, in the same direction
    src = torch.tensor([[2.0, 0.0, 0.0]])
    assert L.retarget_velocity_loss(torch.tensor([[1.0, 0.0, 0.0]]), src, 2.0, 1.0, 0.0) < 1e-12
    assert L.retarget_velocity_loss(torch.tensor([[0.0, 1.0, 0.0]]), src, 2.0, 1.0, 0.0) > 0
    # below the dead zone the speed is kept
    slow = torch.tensor([[0.04, 0.0, 0.0]])
    assert L.retarget_velocity_loss(slow, slow, 2.0, 1.0, 0.05) < 1e-12
    assert torch.allclose(L.mapped_speed(torch.tensor([0.05, 1.025, 5.0]), 2.0, 1.0, 0.05),
                          torch.tensor([0.05, 0.525, 1.0]))


def test_yaw_rate():
    w = torch.randn(3, 10)
    assert L.retarget_yaw_loss(0.5 * w, w, 0.5) == 0 and L.retarget_yaw_loss(w, w, 0.5) > 0


def test_height_mapping():
    """Heights match as fractions of each robot's nominal height: a G1 at 86 % of 0.757 m wants a Yuna at 86 %."""
    z_src = torch.tensor([0.757, 0.651])
    assert L.retarget_height_loss(z_src * 0.253 / 0.757, z_src, 0.253, 0.757) < 1e-12
    assert L.retarget_height_loss(torch.full((2,), 0.253), z_src, 0.253, 0.757) > 0


def test_height_channel_loss_terms():
    """With model.root_height the features carry z (C = n + 5), loss_retar_height is on and reaches the decoders'
    height output; without it the term reads 0."""
    task = load_task("go2_locomotion")
    cfg = tiny_config()
    cfg.model.root_height = True
    net = RetargetNet(task, cfg.model)
    loss = RetargetLoss(net, cfg.loss, 30.0)
    ns, nt = task.source.num_joints + 5, task.target.num_joints + 5
    td = TensorDict({("source", "features"): torch.randn(3, 16, ns), ("target", "features"): torch.randn(2, 16, nt)},
                    batch_size=[])
    out = loss(td)
    assert out["loss_retar_height"] > 0 and all(torch.isfinite(out[k]) for k in L.LOSS_KEYS)
    out["loss_retar_height"].backward()
    assert net.decoders["target"].root_head[-1].weight.grad[4].abs().sum() > 0   # the height output row
    plain = tiny_config()
    td_plain = TensorDict({("source", "features"): torch.randn(3, 16, ns - 1),
                           ("target", "features"): torch.randn(2, 16, nt - 1)}, batch_size=[])
    assert RetargetLoss(RetargetNet(task, plain.model), plain.loss, 30.0)(td_plain)["loss_retar_height"] == 0


def test_joint_limits():
    limits = torch.tensor([[-1.0, 1.0], [0.0, 2.0]])
    inside = torch.tensor([[0.84, 1.0], [-0.84, 1.84]])
    assert L.joint_limit_loss(inside, limits, 0.85) == 0
    assert L.joint_limit_loss(torch.tensor([[0.9, 1.0]]), limits, 0.85) > 0
    assert L.joint_limit_loss(torch.tensor([[0.0, -0.5]]), limits, 0.85) > 0


def test_soft_contact_rule():
    h = torch.tensor([-0.01, 0.0, 0.025, 0.1]).expand(5, 4)  # [T, F], constant in time
    c = L.soft_contact(h, 0.025)
    assert torch.allclose(c[:, :2], torch.ones(5, 2)) and torch.allclose(c[:, 2], torch.full((5,), 0.3679), atol=1e-4)
    assert (c[:, 3] < 1e-6).all()


def test_skating():
    T, F = 6, 2
    still = torch.zeros(T, F, 3)
    slide = still.clone()
    slide[:, :, 0] = torch.arange(T, dtype=torch.float32)[:, None] * 0.01
    ones = torch.ones(T, F)
    assert C.skating(still, ones, 30) == 0
    assert torch.isclose(C.skating(slide, ones, 30), torch.tensor(0.3))
    assert C.skating(slide, torch.zeros(T, F), 30) == 0  # swing feet may move
    lifted = slide.clone()
    lifted[:, :, 2] = torch.arange(T, dtype=torch.float32)[:, None]  # vertical motion is no skating
    lifted[:, :, 0] = 0
    assert C.skating(lifted, ones, 30) == 0


def test_grounding():
    w = torch.ones(4, 2)
    assert C.grounding(torch.zeros(4, 2), w) == 0
    assert C.grounding(torch.full((4, 2), 0.05), w) > 0
    assert C.grounding(torch.full((4, 2), -0.05), w) > 0
    assert C.grounding(torch.full((4, 2), 0.05), torch.zeros(4, 2)) == 0


def test_end_effector_displacement():
    src = torch.randn(2, 10, 2, 3)
    assert L.ee_displacement_loss(src + torch.tensor([0.3, -0.2, 0.1]), src, 5) < 1e-12  # offsets do not count
    assert L.ee_displacement_loss(src * 0.5, src, 5) > 0


def test_end_effector_direction():
    """Scale-free: 0 for a smaller path the same way, 2 for one against the hand, 1 for a still paw (with a
    bounded gradient); a hand that does not move does not count."""
    torch.manual_seed(0)
    src = 0.1 * torch.randn(2, 10, 2, 3)
    shift = torch.tensor([0.3, -0.2, 0.1])
    assert L.ee_direction_loss(0.3 * src + shift, src, 5) < 1e-6
    assert L.ee_direction_loss(-0.3 * src, src, 5) == pytest.approx(2.0, abs=1e-5)
    still = torch.zeros_like(src, requires_grad=True)
    loss = L.ee_direction_loss(still + shift, src, 5)
    loss.backward()
    assert float(loss) == pytest.approx(1.0, abs=1e-6) and torch.isfinite(still.grad).all() and still.grad.abs().max() > 0
    moving_one = src.clone()
    moving_one[:, :, 1] = 0.0                       # the second hand is still: whatever its paw does is free
    wild = 0.3 * moving_one
    wild[:, :, 1] = torch.randn(2, 10, 3)
    assert L.ee_direction_loss(wild, moving_one, 5) < 1e-6


def test_balanced_partitions():
    assert L.balanced_partitions(4).tolist() == [[1, 1, -1, -1], [1, -1, 1, -1], [1, -1, -1, 1]]
    assert L.balanced_partitions(6).shape == (10, 6) and (L.balanced_partitions(6).sum(-1) == 0).all()


def test_gait_sync():
    """0 when some split of the target's feet steps with the source's left/right (either sign), more for a
    target striding at half the frequency, 1 for still feet; a still source counts for nothing."""
    t = torch.arange(32) / 30.0
    step = torch.sin(2 * math.pi * 1.5 * t)
    src = torch.stack([0.05 * step, 0.05 * step, -0.05 * step, -0.05 * step], -1)[None]   # left toe/heel, right
    trot = torch.stack([step, -step, -step, step], -1)[None] * 0.03                        # FL+RR vs FR+RL
    half = torch.sin(2 * math.pi * 0.75 * t)
    slow = torch.stack([half, -half, -half, half], -1)[None] * 0.03
    assert L.gait_sync_loss(trot, src) < 1e-5 and L.gait_sync_loss(-trot, src) < 1e-5
    assert 0.3 < L.gait_sync_loss(slow, src) < 1.0
    assert L.gait_sync_loss(torch.zeros(1, 32, 4), src) == pytest.approx(1.0)
    standing = torch.cat([src, torch.zeros_like(src)])                   # the second window's source stands still
    assert L.gait_sync_loss(torch.cat([trot, slow]), standing) < 1e-5


def test_swing_amplitude():
    """0 when every target foot swings ``scale`` times as far as the source's feet, ≈ 1 for still feet (with a
    gradient that makes them swing), and grows with the mismatch either way; a still source counts for nothing."""
    t = torch.arange(32) / 30.0
    step = torch.sin(2 * math.pi * 1.5 * t)
    path = torch.stack([step, torch.zeros_like(step), 0.3 * step], -1)                     # [T, 3], forward + up
    src = torch.stack([0.08 * path, 0.08 * path, -0.08 * path, -0.08 * path], -2)[None]    # [1, T, 4, 3]
    trot = torch.stack([path, -path, -path, path], -2)[None] * 0.08 * 0.9
    assert L.swing_amplitude_loss(trot, src, 0.9) < 1e-6
    still = torch.zeros(1, 32, 4, 3, requires_grad=True)
    loss = L.swing_amplitude_loss(still + 0.001 * torch.randn(1, 32, 4, 3), src, 0.9)
    loss.backward()
    assert 0.9 < float(loss) <= 1.0 and torch.isfinite(still.grad).all() and still.grad.abs().max() > 0
    assert L.swing_amplitude_loss(2 * trot, src, 0.9) == pytest.approx(1.0, rel=1e-3)   # twice as far: (2 − 1)²
    standing = torch.cat([src, torch.zeros_like(src)])                                    # second window stands
    assert L.swing_amplitude_loss(torch.cat([trot, 5 * trot]), standing, 0.9) < 1e-6


@pytest.fixture(scope="module")
def loss_module():
    torch.manual_seed(0)
    task = load_task("go2_locomanip")
    cfg = tiny_config("go2_locomanip")
    return RetargetLoss(RetargetNet(task, cfg.model), cfg.loss, 30.0)


def RetargetLoss(*args, **kwargs):
    return L.RetargetLoss(*args, **kwargs)


def test_retarget_loss_terms(loss_module):
    assert isinstance(loss_module, LossModule)
    td = TensorDict({("source", "features"): torch.randn(3, 16, 33), ("target", "features"): torch.randn(2, 16, 16)},
                    batch_size=[])
    out = loss_module(td)
    assert set(L.LOSS_KEYS) <= set(out.keys())
    for k in L.LOSS_KEYS:
        assert out[k].shape == () and torch.isfinite(out[k]), k
    assert out["loss_ee"] > 0 and out["loss_rec"] > 0
    L.total_loss(out).backward()
    grads = [p.grad for p in L.generator_parameters(loss_module.net)]
    assert any(g is not None and g.abs().sum() > 0 for g in grads)
    loss_module.net.zero_grad(set_to_none=True)
    d = loss_module.discriminator_loss(td, out)["loss_disc"]
    d.backward()
    assert any(p.grad is not None for p in loss_module.net.discriminators.parameters())
    assert all(p.grad is None for p in L.generator_parameters(loss_module.net))  # fakes are detached
    with torch.no_grad():  # the FK inputs kept from the generator pass = recomputing them
        again = loss_module.discriminator_loss(td, out.exclude("disc_in"))["loss_disc"]
    assert torch.allclose(d.detach(), again, atol=1e-5)


def test_terms_of_ours_are_off_by_default_and_weighted_when_on(loss_module):
    """Scuffing, support, EE direction, gait sync, swing: not in Table 6, so weight 0 by default (the terms read 0);
    switched on they are weighted and positive for an untrained net's motion, with gradients."""
    import dataclasses

    td = TensorDict({("source", "features"): torch.randn(3, 16, 33), ("target", "features"): torch.randn(2, 16, 16)},
                    batch_size=[])
    off = loss_module(td)
    assert off["loss_scuffing"] == 0 and off["loss_support"] == 0
    assert off["loss_ee_direction"] == 0 and off["loss_gait_sync"] == 0 and off["loss_swing"] == 0
    on = RetargetLoss(loss_module.net, dataclasses.replace(loss_module.cfg, scuffing=2.0, support=10.0,
                                                           ee_direction=10.0, gait_sync=5.0, swing=20.0), 30.0)
    out = on(td)
    assert out["loss_scuffing"] > 0 and out["loss_support"] > 0
    assert out["loss_ee_direction"] > 0 and out["loss_gait_sync"] > 0 and out["loss_swing"] > 0
    assert on.swing_scale == pytest.approx(1.0)          # vmax not given: the speed mapping is the identity
    (out["loss_ee_direction"] + out["loss_gait_sync"] + out["loss_swing"]).backward()
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in L.generator_parameters(loss_module.net))
    loss_module.net.zero_grad(set_to_none=True)


def test_gait_sync_needs_two_contacts_per_robot(loss_module):
    import dataclasses

    from xmorph.errors import XMorphError

    net = RetargetNet(load_task("go2_locomanip"), tiny_config("go2_locomanip").model)
    net.contacts["target"] = net.contacts["target"][:1]
    with pytest.raises(XMorphError, match="gait_sync needs at least 2 contact points"):
        RetargetLoss(net, dataclasses.replace(loss_module.cfg, gait_sync=1.0), 30.0)


def test_feet_reference_height(loss_module):
    """Standing in the default pose at the nominal height puts the Go2 foot-sphere centres at their radius."""
    assert torch.allclose(loss_module.clearance_target, torch.full((2,), 0.022), atol=0.01)


def test_per_foot_grounding_weight():
    height = torch.tensor([[0.0, 0.10, 0.01, 0.08]])      # [T=1, F=4] m
    speed = torch.tensor([[0.0, 0.0, 1.0, 0.0]])          # m/s
    planted = L.planted_weight(height, speed, 0.025, 0.1)
    assert planted[0, 0] > 0.5 and planted[0, 1] < 1e-6 and planted[0, 2] < 1e-6  # high or fast: not planted
    w = L.support_weight(height, planted)
    assert w[0, 0] == 1 and w[0, 1] < 1e-6 and w[0, 2] < 1e-6                    # lifted / swinging feet are free
    lifted = torch.tensor([[0.05, 0.10, 0.06, 0.08]])      # all feet up: the lowest must still come down
    w = L.support_weight(lifted, L.planted_weight(lifted, speed, 0.025, 0.1))
    assert w[0, 0] == 1 and C.grounding(lifted, w) > 0
    assert C.grounding(torch.tensor([[0.0, 0.10, 0.06, 0.08]]), w) < 1e-6  # the lowest on the ground (soft weights)
    steps = torch.zeros(3, 1, 3)
    steps[:, 0, 0] = torch.tensor([0.0, 0.01, 0.03])
    assert torch.allclose(L.frame_speed(steps, 30)[:, 0], torch.tensor([0.3, 0.45, 0.6]))
