"""Corrector: config, every loss term (zero exactly when it should be), the module, training, inference,
feasibility and the commands."""

import math

import pytest
import torch

from xmorph.correct.config import AUTHORS_LOSS, CorrectConfig, LossConfig
from xmorph.errors import SpecError

B, T, N = 2, 12, 3


@pytest.fixture(scope="module")
def go2():
    from xmorph.spec import load_robot

    return load_robot("go2")


def standing(spec, frames=20, dz=0.0, name="stand"):
    from xmorph.motion.clip import MotionClip

    q = torch.as_tensor(spec.default_pose, dtype=torch.float64).expand(frames, -1)
    p = torch.tensor([0.3, -0.2, spec.nominal_base_height + dz], dtype=torch.float64).expand(frames, 3)
    quat = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=torch.float64).expand(frames, 4)
    return MotionClip.from_arrays(q, p, quat, robot=spec.name, joint_names=spec.joint_names, fps=30.0, name=name)


# ---------------------------------------------------------------------------------------------- config
def test_config_defaults_are_table9_and_appendix_c():
    cfg = CorrectConfig()
    assert (cfg.model.num_blocks, cfg.model.hidden, cfg.model.kernel_size, cfg.model.dropout) == (6, 192, 5, 0.1)
    assert (cfg.model.joint_delta_max, cfg.model.root_pos_delta_max, cfg.model.yaw_delta_max) == (1.0, 1.0, 0.25)
    assert vars(cfg.loss) == dict(preserve_joints=10.0, preserve_root_vel_xy=0.5, preserve_root_vel_z=1.0,
                                  preserve_yaw_rate=0.5, smooth_residual=0.05, smooth_joint_vel=0.05,
                                  smooth_joint_acc=0.05, skating=1.0, scuffing=0.0, grounding=25.0, clearance=0.0,
                                  support=0.0, balance=0.0, joint_limits=0.01, joint_acc_norm="input")
    assert (cfg.train.batch_size, cfg.train.epochs, cfg.train.lr, cfg.train.weight_decay) == (4, 100, 3e-4, 1e-5)
    assert cfg.contact.ground_margin == 0.025
    authors = CorrectConfig.from_mapping({}, profile="authors")
    assert {k: v for k, v in vars(authors.loss).items() if k != "joint_acc_norm"} == AUTHORS_LOSS


def test_config_from_mapping_and_errors():
    cfg = CorrectConfig.from_mapping({"loss": {"skating": 2}, "profiles": {"quick": {"train": {"epochs": 3}}}},
                                     "r.yaml", "correct", profile="quick")
    assert cfg.loss.skating == 2.0 and cfg.train.epochs == 3 and cfg.model.hidden == 96
    with pytest.raises(SpecError, match=r"correct\.loss\.skatin: unknown key.*valid:.*skating"):
        CorrectConfig.from_mapping({"loss": {"skatin": 1.0}}, "r.yaml", "correct")
    with pytest.raises(SpecError, match=r"correct\.modell: unknown key"):
        CorrectConfig.from_mapping({"modell": {}}, "r.yaml", "correct")
    with pytest.raises(SpecError, match="expected int"):
        CorrectConfig.from_mapping({"train": {"epochs": "many"}}, "r.yaml", "correct")
    with pytest.raises(SpecError, match=r"correct\.loss\.joint_acc_norm: unknown value.*valid: input, frame"):
        CorrectConfig.from_mapping({"loss": {"joint_acc_norm": "second"}}, "r.yaml", "correct")
    with pytest.raises(SpecError, match=r"correct\.contact\.contact_reference: unknown value.*floor, lowest_foot"):
        CorrectConfig.from_mapping({"contact": {"contact_reference": "ground"}}, "r.yaml", "correct")
    with pytest.raises(SpecError, match=r"correct\.contact\.support_feet: must be ≥ 1, got 0"):
        CorrectConfig.from_mapping({"contact": {"support_feet": 0}}, "r.yaml", "correct")
    assert CorrectConfig.from_dict(cfg.to_dict()) == cfg


# ---------------------------------------------------------------------------------------------- losses
def test_loss_terms_zero_exactly_when_they_should():
    from xmorph.correct import losses as L
    from xmorph.motion import contact_terms as C

    mask = torch.ones(B, T)
    q = torch.randn(B, T, N)
    assert L.joint_preservation(q, q, mask) == 0 and L.joint_preservation(q + 0.1, q, mask) > 0
    lin = torch.linspace(0, 1, T)[None, :, None].expand(B, T, N)
    assert L.joint_velocity_smoothness(torch.ones(B, T, N), mask) == 0 and L.joint_velocity_smoothness(lin, mask) > 0
    assert L.joint_acceleration_smoothness(lin, mask) < 1e-12 and L.joint_acceleration_smoothness(lin ** 2, mask) > 0
    assert L.residual_smoothness(torch.full((B, T, N), 0.3), mask) == 0 and L.residual_smoothness(q, mask) > 0
    # relative acceleration: 1 for the unchanged input, 0 at constant velocity, < 1 once smoothed, fps-free
    assert torch.isclose(L.relative_joint_acceleration(q, q, mask), torch.tensor(1.0))
    assert L.relative_joint_acceleration(lin, q, mask) < 1e-10
    assert L.relative_joint_acceleration(L.smooth_time(q, 2), q, mask) < 0.5
    lo, hi = -torch.ones(N), torch.ones(N)
    assert L.joint_limit_violation(q.clamp(-1, 1), lo, hi, mask) == 0
    assert L.joint_limit_violation(q.clamp(-1, 1) + 2.5, lo, hi, mask) > 0
    # root velocities: constant xyz offset preserves them, a changed speed or yaw rate does not
    pos = torch.cumsum(torch.rand(B, T, 3), 1)
    yaw = torch.cumsum(0.1 * torch.rand(B, T), 1)
    assert all(t.abs() < 1e-10 for t in L.root_velocity_preservation(pos + 0.4, yaw, pos, yaw, 30.0, mask))
    xy, z, w = L.root_velocity_preservation(pos * torch.tensor([1.1, 1.0, 1.0]), yaw + 0.0, pos, yaw, 30.0, mask)
    assert xy > 0 and z.abs() < 1e-10 and w.abs() < 1e-10
    assert L.root_velocity_preservation(pos, yaw * 1.5, pos, yaw, 30.0, mask)[2] > 0
    # skating: weighted feet that keep their xy → 0; a sliding weighted foot → > 0; unweighted sliding → 0
    feet = torch.zeros(B, T, 2, 3)
    slide = feet.clone()
    slide[:, :, 0, 0] = torch.linspace(0, 1, T)
    weight = torch.tensor([1.0, 0.0]).expand(B, T, 2)
    assert C.skating(feet, weight, 30.0) == 0
    assert math.isclose(float(C.skating(slide, weight, 30.0)), 30.0 / (T - 1), rel_tol=1e-5)
    assert C.skating(slide, weight.flip(-1), 30.0) == 0
    # grounding: weighted feet at h = 0 → 0; floating or penetrating → > 0
    h = torch.zeros(B, T, 2)
    assert C.grounding(h, weight) == 0
    assert C.grounding(h + 0.02, weight) > 0 and C.grounding(h - 0.02, weight) > 0
    # scuffing: a still foot → 0; a foot sliding on the ground → its speed; the same slide 10 cm up → ~0, and
    # the gradient on the height of a sliding near-ground foot lifts it
    h_slide = torch.zeros(B, T, 2, requires_grad=True)
    assert C.scuffing(feet, h_slide, 0.025, 30.0) == 0
    on_ground = C.scuffing(slide, h_slide, 0.025, 30.0)
    assert math.isclose(float(on_ground), 0.5 * 30.0 / (T - 1), rel_tol=1e-5)   # one of the two feet slides
    assert float(C.scuffing(slide, h_slide.detach() + 0.1, 0.025, 30.0)) < 1e-6
    (grad,) = torch.autograd.grad(C.scuffing(slide, h_slide + 0.01, 0.025, 30.0), h_slide)
    assert grad[:, :, 0].sum() < 0 and grad[:, :, 1].abs().sum() == 0
    # clearance: still feet → 0 at any height; the fast slide 2 cm up → ≈ half of (3 cm)² (one foot of two moves);
    # 6 cm up → 0; its gradient lifts only the moving foot
    assert C.clearance(feet, h_slide, 0.05, 0.3, 30.0) == 0
    assert math.isclose(float(C.clearance(slide, h_slide.detach() + 0.02, 0.05, 0.3, 30.0)), 0.5 * 0.03**2, rel_tol=1e-3)
    assert C.clearance(slide, h_slide.detach() + 0.06, 0.05, 0.3, 30.0) == 0
    (grad,) = torch.autograd.grad(C.clearance(slide, h_slide + 0.02, 0.05, 0.3, 30.0), h_slide)
    assert grad[:, :, 0].sum() < 0 and grad[:, :, 1].abs().sum() == 0
    # support: some foot at h = 0 on every frame → 0 (the other may be up); all feet up or sunk → > 0; the gate
    # leaves out frames where the source has no foot down
    lifted = torch.stack([torch.zeros(B, T), torch.full((B, T), 0.1)], -1)
    assert C.support(lifted) == 0
    assert math.isclose(float(C.support(lifted + 0.03)), 0.03, rel_tol=1e-5)
    assert math.isclose(float(C.support(lifted - 0.2)), 0.2, rel_tol=1e-5)
    gate = torch.ones(B, T)
    gate[:, : T // 2] = 0
    up = lifted.clone()
    up[:, : T // 2] += 0.5
    assert C.support(up, gate) == 0 and C.support(up) > 0
    # support with feet=2: the two lowest feet must both be down — one foot down and one 10 cm up costs 5 cm
    assert math.isclose(float(C.support(lifted, feet=2)), 0.05, rel_tol=1e-5)
    assert C.support(torch.zeros(B, T, 2), feet=2) == 0 and C.support(lifted, feet=5) == C.support(lifted, feet=2)
    # padding is ignored
    pad = mask.clone()
    pad[:, T // 2:] = 0
    q2 = q.clone()
    q2[:, T // 2:] += 5
    assert L.joint_preservation(q2, q, pad) == 0



def test_support_margin_and_balance():
    """A 1 m square of feet, counter-clockwise: the margin is the distance to the nearest edge inside, negative
    outside; two feet down give −(distance to their line), one gives NaN. ``balance`` is 0 for a centre of mass
    2 cm inside feet that touch the floor, and its gradient moves an outside one in."""
    from xmorph.motion import contact_terms as C

    sq = torch.tensor([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    every = torch.ones(4, dtype=torch.bool)
    margin = lambda p, down=every: float(C.support_margin(torch.tensor(p), sq, down))
    assert margin([0.5, 0.5]) == pytest.approx(0.5) and margin([0.9, 0.5]) == pytest.approx(0.1)
    assert margin([1.2, 0.5]) == pytest.approx(-0.2)
    three = torch.tensor([True, True, False, True])            # the triangle (0,0) (1,0) (0,1)
    assert margin([0.2, 0.2], three) == pytest.approx(0.2) and margin([0.6, 0.6], three) < 0
    two = torch.tensor([True, False, True, False])             # the diagonal
    assert margin([0.5, 0.5], two) == pytest.approx(0.0, abs=1e-7) and margin([1.0, 0.0], two) == pytest.approx(-0.5 ** 0.5)
    assert math.isnan(margin([0.5, 0.5], torch.tensor([True, False, False, False])))

    feet = sq.expand(1, T, 4, 2)
    still = torch.ones(1, T)
    h = torch.zeros(1, T, 4)
    com = torch.full((1, T, 2), 0.5)
    assert float(C.balance(com, feet, h, still, 0.02, 0.03)) == 0
    assert float(C.balance(com, feet, h + 0.01, still, 0.02, 0.03)) == pytest.approx(1e-4)   # feet hover 1 cm
    assert float(C.balance(com, feet, h + 0.05, still, 0.02, 0.03)) == 0                      # no foot down
    outside = torch.full((1, T, 2), 1.1).requires_grad_(True)
    loss = C.balance(outside, feet, h, still, 0.02, 0.03)
    assert float(loss) == pytest.approx(0.12 ** 2)
    (grad,) = torch.autograd.grad(loss, outside)
    assert (grad[..., 0] > 0).all() and (grad[..., 1] == 0).all()   # descending it moves the CoM inwards (−x)
    assert float(C.balance(outside, feet, h, torch.zeros(1, T), 0.02, 0.03)) == 0            # no still frame

def test_soft_contact_rule():
    from xmorph.correct.config import ContactConfig
    from xmorph.correct.losses import soft_contact

    cfg = ContactConfig(smooth_passes=0, contact_speed=0.0)
    h = torch.tensor([[[-0.01, 0.0, 0.025, 0.05]]])
    c = soft_contact(h, None, cfg)[0, 0]
    assert torch.allclose(c, torch.tensor([1.0, 1.0, math.exp(-1), math.exp(-4)]))
    moving = soft_contact(torch.zeros(1, 1, 1), torch.ones(1, 1, 1), ContactConfig(smooth_passes=0))
    assert math.isclose(float(moving), math.exp(-1), rel_tol=1e-6)


def test_corrector_loss_zero_on_a_clean_standing_clip(go2):
    from xmorph.correct import CorrectorLoss, make_corrector, prepare_batch
    from xmorph.correct.losses import LOSS_TERMS, total_loss

    td = prepare_batch([standing(go2)], go2)
    out = CorrectorLoss(go2, LossConfig())(make_corrector(go2)(td))
    assert set(out.keys()) == {f"loss_{t}" for t in LOSS_TERMS} | {"raw"}
    assert float(total_loss(out).detach()) < 1e-6  # the nominal height is rounded to 0.1 mm
    sunk = prepare_batch([standing(go2, dz=-0.05)], go2)
    assert float(CorrectorLoss(go2)(make_corrector(go2)(sunk))["raw", "grounding"]) == pytest.approx(0.05 ** 2,
                                                                                                      abs=2e-5)



def test_balance_asks_a_go2_lifting_a_paw_to_shift_its_weight(go2):
    """Standing on four feet the CoM is 14 cm inside them (balance 0). With the FR paw lifted 7 cm it sits on
    the FL–RR diagonal, the edge of the three feet left: short of the 2-cm margin (≈ 0.02²). A clip that moves
    at 0.75 m/s has no still frame, so the term is 0 there."""
    from xmorph.correct import CorrectorLoss, make_corrector, prepare_batch

    model, loss = make_corrector(go2), CorrectorLoss(go2)
    balance = lambda clip: float(loss(model(prepare_batch([clip], go2)))["raw", "balance"])
    clip = standing(go2)
    assert balance(clip) < 1e-8
    q = clip.joint_pos.clone()
    for joint in ("FR_thigh_joint", "FR_calf_joint"):
        q[:, go2.joint_names.index(joint)] -= 0.3
    clip.data["joint_pos"] = q
    assert balance(clip) == pytest.approx(0.02 ** 2, rel=0.2)
    clip.data["root_pos"] = clip.root_pos + torch.linspace(0, 0.5, clip.num_frames, dtype=torch.float64)[:, None] * \
        torch.tensor([1.0, 0.0, 0.0], dtype=torch.float64)
    assert balance(clip) == 0

def test_contact_from_the_lowest_foot(go2):
    """A clip standing 10 cm above the floor: no contact measured from the floor, full contact from its lowest foot
    (every foot is level with it)."""
    from xmorph.correct import prepare_batch
    from xmorph.correct.config import ContactConfig

    up = standing(go2, dz=0.10)
    assert float(prepare_batch([up], go2)["contact"].max()) < 1e-6
    relative = prepare_batch([up], go2, ContactConfig(contact_reference="lowest_foot"))["contact"]
    assert torch.allclose(relative, torch.ones_like(relative), atol=1e-4)


def test_contact_terms_act_on_the_task_contacts_only(go2):
    """A loco-manipulation corrector (``feet`` = the task's target contacts) leaves a raised paw alone."""
    from xmorph.correct import CorrectorLoss, make_corrector, prepare_batch
    from xmorph.correct.data import point_heights

    clip = standing(go2)
    q = clip.joint_pos.clone()
    q[:, go2.joint_names.index("FR_calf_joint")] -= 0.15          # the FR paw held ~2 cm up, still
    clip.data["joint_pos"] = q
    h, _ = point_heights(clip, go2, ["FR_foot"])
    assert 0.01 < float(h[0, 0]) < 0.04
    others = ["FL_foot", "RL_foot", "RR_foot"]
    model = make_corrector(go2)
    every_foot = CorrectorLoss(go2)(model(prepare_batch([clip], go2)))["raw", "grounding"]
    contacts_only = CorrectorLoss(go2, feet=others)(model(prepare_batch([clip], go2, feet=others)))
    assert float(every_foot) > 1e-5 and float(contacts_only["raw", "grounding"]) < 1e-8
    assert prepare_batch([clip], go2, feet=others)["contact"].shape[-1] == 3


# ---------------------------------------------------------------------------------------------- module
def test_module_identity_at_start_bounded_and_frozen(go2):
    from xmorph.correct import IN_KEYS, OUT_KEYS, make_corrector, prepare_batch
    from xmorph.correct.config import ModelConfig

    td = prepare_batch([standing(go2, 16), standing(go2, 10, dz=0.02)], go2)
    module = make_corrector(go2, ModelConfig(hidden=16, num_blocks=2))
    assert module.in_keys == IN_KEYS and module.out_keys == OUT_KEYS
    out = module(td.clone())
    assert torch.equal(out["corrected", "joint_pos"], td["joint_pos"])
    assert torch.allclose(out["corrected", "root_quat"], td["root_quat"])
    net = module.module
    torch.nn.init.normal_(net.out.weight, std=100.0)
    cfg = ModelConfig(hidden=16, num_blocks=2, correct_root_xy=False, correct_yaw=False)
    frozen = make_corrector(go2, cfg)
    frozen.module.load_state_dict(net.state_dict(), strict=False)
    frozen.module.out.load_state_dict(net.out.state_dict())
    big = module(td.clone())["residual"]
    assert big.abs().amax((0, 1))[:12].max() <= 1.0 + 1e-6 and big[..., 12:15].abs().max() <= 1.0 + 1e-6
    assert big[..., 15].abs().max() <= 0.25 + 1e-6 and big[..., :12].abs().max() > 0.5
    assert (big[1, 10:] == 0).all()  # padded frames are not edited
    f = frozen(td.clone())
    assert torch.equal(f["corrected", "root_pos"][..., :2], td["root_pos"][..., :2])
    from xmorph.correct.losses import heading

    assert torch.allclose(heading(f["corrected", "root_quat"]), heading(td["root_quat"]), atol=1e-6)


# ---------------------------------------------------------------------------------------------- training
def test_train_two_steps_resume_and_correct_clip(go2, tmp_path):
    from xmorph.correct import correct_clip, load_corrector, train_corrector
    from xmorph.correct.synthetic import corrupt
    from xmorph.motion.synth import synthesize

    clean = synthesize(go2, "trot", seconds=4.0, params={"speed": 0.4}, clip_name="g").clip
    clips = [corrupt(clean, seed=s, name=f"c{s}") for s in range(2)]
    cfg = CorrectConfig.from_mapping({"model": {"hidden": 16, "num_blocks": 2}, "train": {"epochs": 1,
                                                                                        "batch_size": 1}})
    lines = []
    s1 = train_corrector(clips, go2, cfg, tmp_path / "run", progress=lines.append)
    assert s1["epochs"] == 1 and (tmp_path / "run" / "last.pt").exists() and (tmp_path / "run" / "best.pt").exists()
    assert lines and math.isfinite(lines[0]["train"])
    cfg.train.epochs = 2
    s2 = train_corrector(clips, go2, cfg, tmp_path / "run", resume=True)
    assert s2["epochs"] == 2
    model, meta = load_corrector(tmp_path / "run" / "last.pt")
    assert meta["robot"] == "go2" and meta["epoch"] == 2 and meta["feet"] == list(go2.feet)
    fixed = correct_clip(tmp_path / "run", clips[0])
    assert fixed.num_frames == clips[0].num_frames and fixed.meta["corrected"]


# ---------------------------------------------------------------------------------------------- feasibility
def test_feasibility_standing_is_trackable_floating_is_not(go2):
    from xmorph.correct.feasibility import feasibility_report

    ok = feasibility_report(standing(go2, 10), go2)
    assert ok["trackable"] and ok["grf_z_mean_weight"] == pytest.approx(1.0, abs=0.02)
    assert ok["torque_ratio_max"] < 1.0
    floating = feasibility_report(standing(go2, 10, dz=0.2), go2)
    assert not floating["trackable"] and floating["no_contact_fraction"] == 1.0
    assert floating["unexplained_force_p95_weight"] == pytest.approx(1.0, abs=0.02)


# ---------------------------------------------------------------------------------------------- commands
def test_commands_train_correct_eval(go2, tmp_path, capsys):
    import json

    from xmorph.commands import correct as cmd
    from xmorph.correct.synthetic import corrupt
    from xmorph.motion.synth import synthesize

    clean = synthesize(go2, "trot", seconds=4.0, params={"speed": 0.4}, clip_name="g").clip
    for s in range(2):
        corrupt(clean, seed=s, name=f"c{s}").save(tmp_path / "raw" / f"c{s}.npz")
    from xmorph.cli import main

    run = lambda *argv: main(list(argv))
    assert run("train", "correct", "--task", "go2_locomotion", "--retarget", str(tmp_path / "raw"), "--out",
               str(tmp_path / "run"), "--profile", "quick", "--epochs", "1", "--json") == 0
    capsys.readouterr()
    assert run("correct", "--checkpoint", str(tmp_path / "run"), "--in", str(tmp_path / "raw"), "--out",
               str(tmp_path / "fixed"), "--feasibility", "--json") == 0
    rows = json.loads(capsys.readouterr().out)["clips"]
    assert len(rows) == 2 and "trackable" in rows[0]["feasibility"]
    assert run("eval", "references", "--task", "go2_locomotion", "--raw", str(tmp_path / "raw"), "--corrected",
               str(tmp_path / "fixed"), "--json") == 0
    result = json.loads(capsys.readouterr().out)
    assert result["clips"] == 2 and set(result["metrics"]) == set(cmd.TABLE1_NAMES)
    per_clip = result["per_clip"]
    assert sorted(per_clip) == ["c0", "c1"]
    assert sum(per_clip[n]["corrected"]["frames"] for n in per_clip) == result["corrected_all"]["frames"]
    assert run("eval", "references", "--task", "go2_locomotion", "--raw", str(tmp_path / "raw"), "--corrected",
               str(tmp_path / "fixed"), "--clips") == 0
    table = capsys.readouterr().out
    assert "per clip" in table and "c0" in table and "c1" in table
    recipe = tmp_path / "r.yaml"
    recipe.write_text("name: r\nextends: go2_locomotion\nrestep: {enabled: true, swing_height: 0.06}\n")
    assert run("correct", "--checkpoint", str(tmp_path / "run"), "--in", str(tmp_path / "raw"), "--out",
               str(tmp_path / "restepped"), "--recipe", str(recipe), "--json") == 0
    rows = json.loads(capsys.readouterr().out)["clips"]
    assert [r["restep"]["gait"] for r in rows] == ["trot", "trot"] and rows[0]["restep"]["moving_fraction"] > 0.4
    recipe.write_text("name: r\nextends: go2_locomotion\nrestep: {swing_hieght: 0.06}\n")
    assert run("correct", "--checkpoint", str(tmp_path / "run"), "--in", str(tmp_path / "raw"), "--out",
               str(tmp_path / "bad"), "--recipe", str(recipe), "--restep") == 1
    assert "restep.swing_hieght" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_clip_outputs_of_one_name_are_refused_before_writing(go2, tmp_path):
    from xmorph.commands.output import clip_paths
    from xmorph.errors import XMorphError
    from xmorph.motion.synth import synthesize

    a = synthesize(go2, "trot", seconds=2.0, clip_name="same").clip
    b = synthesize(go2, "walk", seconds=2.0, clip_name="same").clip
    with pytest.raises(XMorphError, match="both named 'same'"):
        clip_paths(tmp_path / "out", [a, b], ["in/"])
    assert not (tmp_path / "out").exists()
    b.name = "other"
    assert [p.name for p in clip_paths(tmp_path / "out", [a, b], ["in/"])] == ["same.npz", "other.npz"]
