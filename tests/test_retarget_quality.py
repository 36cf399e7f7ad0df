"""End-effector trajectory correlation (xmorph.retarget.quality): heading-frame invariant, signed, NaN when still;
the leg-swing ratio: 1 for a clip against itself, ≈ 0 for still legs, NaN when the source never steps."""

from __future__ import annotations

import math

import pytest
import torch

from conftest import load_benchmark
from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.rotations import quat_from_euler_zyx
from xmorph.retarget.quality import ee_correlation, swing_ratio
from xmorph.spec.task import load_task

T, FPS = 60, 30.0


def posed(robot, joint: str, amplitude: float, phase: float = 0.0, yaw: float = 0.0, offset=(0.0, 0.0)):
    """``robot`` in its default pose at the nominal height, ``joint`` swinging by ``amplitude`` rad at 1 Hz,
    the root turned by ``yaw`` and moved by ``offset``."""
    t = torch.arange(T, dtype=torch.float64) / FPS
    q = torch.as_tensor(robot.default_pose, dtype=torch.float64).repeat(T, 1)
    q[:, robot.joint_names.index(joint)] += amplitude * torch.sin(2 * math.pi * t + phase)
    pos = torch.tensor([offset[0], offset[1], robot.nominal_base_height], dtype=torch.float64).repeat(T, 1)
    quat = quat_from_euler_zyx(torch.tensor([[yaw, 0.0, 0.0]], dtype=torch.float64)).repeat(T, 1)
    return MotionClip.from_arrays(q, pos, quat, robot=robot.name, joint_names=robot.joint_names, fps=FPS)


@pytest.fixture(scope="module")
def task():
    return load_task("go2_locomanip")


def test_ee_correlation_sign_and_heading_invariance(task):
    src = posed(task.source, "left_shoulder_pitch_joint", 0.5)
    same = ee_correlation([src], [posed(task.target, "FL_thigh_joint", 0.4)], task)
    pair = next(k for k in same if k.startswith("left_hand"))
    moved = ee_correlation([src], [posed(task.target, "FL_thigh_joint", 0.4, yaw=1.2, offset=(3.0, -2.0))], task)
    for key in ("x", "z", "xyz", "gain"):                          # heading frame: root pose does not count
        assert moved[pair][key] == pytest.approx(same[pair][key], abs=1e-6), key
    flipped = ee_correlation([src], [posed(task.target, "FL_thigh_joint", 0.4, phase=math.pi)], task)
    assert same[pair]["xyz"] > 0.5 and flipped[pair]["xyz"] < -0.5   # the paw moving against the hand
    assert same[pair]["gain"] > 0
    other = next(k for k in same if k.startswith("right_hand"))
    assert same[pair]["source_rms"] > 0.05 and same[other]["source_rms"] < 1e-9   # only the left hand moves


def test_ee_correlation_still_target_and_bad_input(task):
    src = posed(task.source, "left_shoulder_pitch_joint", 0.5)
    still = ee_correlation([src], [posed(task.target, "FL_thigh_joint", 0.0)], task)
    row = next(v for k, v in still.items() if k.startswith("left_hand"))
    assert math.isnan(row["xyz"]) and row["gain"] < 1e-9
    with pytest.raises(XMorphError, match="end_effectors"):
        ee_correlation([src], [src], load_task("go2_locomotion"))
    with pytest.raises(XMorphError, match="matching"):
        ee_correlation([src], [], task)


def test_swing_ratio(task):
    go2 = task.target
    swinging = posed(go2, "FL_thigh_joint", 0.4)
    assert swing_ratio(swinging, swinging, go2, go2) == pytest.approx(1.0)
    turned = posed(go2, "FL_thigh_joint", 0.4, yaw=1.2, offset=(3.0, -2.0))   # heading frame: the root pose does not count
    assert swing_ratio(swinging, turned, go2, go2) == pytest.approx(1.0)
    half = posed(go2, "FL_thigh_joint", 0.2)
    assert 0.4 < swing_ratio(swinging, half, go2, go2) < 0.6
    still = posed(go2, "FL_thigh_joint", 0.0)
    assert swing_ratio(swinging, still, go2, go2) < 1e-9
    assert math.isnan(swing_ratio(still, swinging, go2, go2))                  # the source never steps


def test_benchmark_reports_ee_per_clip(tmp_path, capsys):
    """benchmarks/retarget_quality.py on a 2-step go2_locomanip run: pooled and per-clip EE correlations, one row
    per --ee-in clip, each the library function on that clip alone."""
    import json

    from retarget_helpers import clip_set, tiny_config
    from xmorph.retarget.infer import load_checkpoint, retarget_clips
    from xmorph.retarget.train import train

    lm = load_task("go2_locomanip")
    train(lm, tiny_config("go2_locomanip"), clip_set(lm.source), clip_set(lm.target), tmp_path / "run", progress=False)
    held = tmp_path / "held"
    held.mkdir()
    for i, clip in enumerate(clip_set(lm.source, count=2)):
        clip.name = f"clip{i}"
        clip.save(held / f"clip{i}.npz")
    bench = load_benchmark("retarget_quality")
    assert bench.main(["--checkpoint", str(tmp_path / "run"), "--in", str(held), "--ee-in", str(held), "--json"]) == 0
    ee = json.loads(capsys.readouterr().out)["ee_correlation"]
    assert sorted(ee["per_clip"]) == ["clip0", "clip1"] and set(ee["per_clip"]["clip0"]) == set(ee["pairs"])
    net, _ = load_checkpoint(tmp_path / "run")
    src = [MotionClip.load(held / "clip0.npz")]
    alone = ee_correlation(src, retarget_clips(net, src, batch_size=16), lm)
    pair = next(iter(alone))
    assert alone[pair]["z"] == pytest.approx(ee["per_clip"]["clip0"][pair]["z"], abs=1e-6, nan_ok=True)
