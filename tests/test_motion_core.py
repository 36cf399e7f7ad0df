"""MotionClip, features ↔ root integration, resampling, windows, normalisation and the split by clip."""

import math

import numpy as np
import pytest
import torch

from xmorph.motion import FeatureLayout, MotionClip, MotionError, clip_to_features, features_to_clip, resample
from xmorph.motion.dataset import FeatureStats, split_by_clip, window_set, windows
from xmorph.motion.features import heading_yaw
from xmorph.motion.rotations import quat_from_euler_zyx, quat_to_euler_zyx, wrap_angle
from xmorph.spec import load_robot


def wandering_clip(seconds=60.0, fps=30.0, robot="go2", seed=0):
    """A root that wanders, turns through several full circles, bobs, rolls and pitches; joints sway."""
    spec = load_robot(robot)
    t = np.arange(int(seconds * fps)) / fps
    rng = np.random.default_rng(seed)
    yaw = 0.9 * t + 0.8 * np.sin(0.7 * t)  # passes ±π many times
    speed = 1.0 + 0.5 * np.sin(0.3 * t)
    pos = np.zeros((len(t), 3))
    pos[:, 0] = np.cumsum(speed * np.cos(yaw)) / fps
    pos[:, 1] = np.cumsum(speed * np.sin(yaw)) / fps
    pos[:, 2] = spec.nominal_base_height + 0.03 * np.sin(5 * t)
    euler = torch.tensor(np.stack([yaw, 0.1 * np.sin(1.3 * t), 0.08 * np.cos(0.9 * t)], 1))
    quat = quat_from_euler_zyx(euler).numpy()
    q = spec.default_pose + 0.2 * np.sin(t[:, None] * rng.uniform(1, 3, spec.num_joints))
    q = np.clip(q, *spec.joint_limits.T)
    return MotionClip.from_arrays(q, pos, quat, robot=robot, joint_names=spec.joint_names, fps=fps, name="wander")


@pytest.mark.parametrize("layout_kw", [{}, {"height": True, "tilt": True}])
def test_features_round_trip_60s(layout_kw):
    clip = wandering_clip()
    layout = FeatureLayout(clip.joint_pos.shape[1], **layout_kw)
    feats = clip_to_features(clip, layout)
    assert feats.shape == (1800, layout.size)
    back = features_to_clip(feats, robot="go2", joint_names=clip.joint_names, fps=clip.fps, layout=layout,
                            start_pos=clip.root_pos[0], start_yaw=float(heading_yaw(clip.root_quat[0])))
    assert (back.root_pos - clip.root_pos).abs().max() <= 1e-3  # ≤ 1 mm over 60 s
    yaw_err = wrap_angle(heading_yaw(back.root_quat) - heading_yaw(clip.root_quat)).abs().max()
    assert yaw_err <= 1e-3
    assert torch.equal(back.joint_pos, clip.joint_pos)
    if layout.tilt:
        tilt_err = (quat_to_euler_zyx(back.root_quat)[:, 1:] - quat_to_euler_zyx(clip.root_quat)[:, 1:]).abs().max()
        assert tilt_err <= 1e-6


def test_round_trip_in_float32_stays_under_a_millimetre():
    clip = wandering_clip().to(torch.float32)
    layout = FeatureLayout(12)
    feats = clip_to_features(clip, layout)
    assert feats.dtype == torch.float32
    back = features_to_clip(feats, robot="go2", joint_names=clip.joint_names, fps=30.0, layout=layout,
                            start_pos=clip.root_pos[0], start_yaw=float(heading_yaw(clip.root_quat[0])))
    assert (back.root_pos - clip.root_pos).abs().max() <= 1e-3


def test_local_velocity_is_in_the_heading_frame():
    clip = wandering_clip(seconds=5)
    feats = clip_to_features(clip, FeatureLayout(12))
    v = feats[:-1, 12:15]
    assert v[:, 0].min() > 0.4, "the root always moves forward in its own heading frame"
    assert v[:, 1].abs().max() < 0.05 * v[:, 0].max() + 0.06
    assert feats[:, 15].mean() == pytest.approx(0.9, abs=0.1)  # yaw rate ≈ 0.9 rad/s on average


def test_features_are_differentiable():
    clip = wandering_clip(seconds=2)
    layout = FeatureLayout(12)
    feats = clip_to_features(clip, layout).float().requires_grad_(True)
    pos, quat = features_to_clip.__globals__["integrate_root"](feats, 30.0, layout)
    (pos.sum() + quat.sum()).backward()
    assert torch.isfinite(feats.grad).all() and feats.grad[:, 12:16].abs().sum() > 0


def test_save_load_round_trip(tmp_path):
    clip = wandering_clip(seconds=2)
    clip.meta["label"] = "wander around"
    path = clip.save(tmp_path / "c.npz")
    back = MotionClip.load(path)
    assert back.joint_names == clip.joint_names and back.fps == 30.0 and back.meta["label"] == "wander around"
    assert torch.equal(back.joint_pos, clip.joint_pos) and torch.allclose(back.root_quat, clip.root_quat, atol=1e-15)
    assert not list(tmp_path.glob(".*")), "no temporary file left behind"


def test_load_rejects_truncated_and_foreign_files(tmp_path):
    path = wandering_clip(seconds=1).save(tmp_path / "c.npz")
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(MotionError, match="truncated"):
        MotionClip.load(path)
    np.savez(tmp_path / "other.npz", joint_pos=np.zeros((3, 12)))
    with pytest.raises(MotionError, match="xmorph motion import"):
        MotionClip.load(tmp_path / "other.npz")


@pytest.mark.parametrize("case,match", [
    ("nan", "NaN/Inf at frame 3"), ("shape", r"joint_pos has shape \(10, 11\)"), ("quat", "not unit"),
    ("fps", "fps=0"), ("short", "at least 2 frames"),
])
def test_bad_arrays(case, match):
    spec = load_robot("go2")
    q, p, r, fps = np.zeros((10, 12)), np.zeros((10, 3)), np.tile([1.0, 0, 0, 0], (10, 1)), 30.0
    if case == "nan":
        p[3, 1] = np.nan
    elif case == "shape":
        q = np.zeros((10, 11))
    elif case == "quat":
        r = r * 1.5
    elif case == "fps":
        fps = 0
    elif case == "short":
        q, p, r = q[:1], p[:1], r[:1]
    with pytest.raises(MotionError, match=match):
        MotionClip.from_arrays(q, p, r, robot="go2", joint_names=spec.joint_names, fps=fps, source="x.csv")


def test_renormalise_is_reported():
    spec = load_robot("go2")
    clip = MotionClip.from_arrays(np.zeros((4, 12)), np.zeros((4, 3)), np.tile([2.0, 0, 0, 0], (4, 1)), robot="go2",
                                  joint_names=spec.joint_names, fps=30, renormalise=True)
    assert torch.allclose(clip.root_quat.norm(dim=-1), torch.ones(4, dtype=clip.root_quat.dtype))
    assert "renormalised" in clip.meta["repairs"][0]


def test_limit_violations_and_robot_mismatch():
    spec = load_robot("go2")
    q = np.tile(spec.default_pose, (5, 1))
    q[2, 2] = spec.joint_limits[2, 1] + 0.1
    clip = MotionClip.from_arrays(q, np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (5, 1)), robot="go2",
                                  joint_names=spec.joint_names, fps=30)
    assert clip.limit_violations(spec) == {"FL_calf_joint": pytest.approx(0.1)}
    with pytest.raises(MotionError, match="do not match robot 'g1'"):
        clip.check_robot(load_robot("g1"))


def test_resample_keeps_the_motion():
    clip = wandering_clip(seconds=4, fps=30)
    up = resample(clip, 60)
    assert up.fps == 60 and up.num_frames == 2 * clip.num_frames - 1
    assert torch.allclose(up.root_pos[::2], clip.root_pos, atol=1e-9)
    assert torch.allclose(up.root_quat[::2].abs(), clip.root_quat.abs(), atol=1e-9)
    mid = up.root_quat[1::2]
    assert torch.allclose(mid.norm(dim=-1), torch.ones(len(mid), dtype=mid.dtype))
    down = resample(up, 30)
    assert torch.allclose(down.joint_pos, clip.joint_pos, atol=1e-9)


def test_windows_and_window_set():
    f = torch.arange(100.0)[:, None].repeat(1, 3)
    w = windows(f, 64, 20)
    assert w.shape == (2, 64, 3) and w[1, 0, 0] == 20
    assert windows(f[:10], 64, 20).shape[0] == 0
    clips = [wandering_clip(seconds=s, seed=s) for s in (3, 4)]
    layout = FeatureLayout(12)
    stats = FeatureStats.fit([clip_to_features(c, layout) for c in clips], layout.channel_names(clips[0].joint_names))
    td = window_set(clips, layout, 64, 20, stats)
    assert td.batch_size == torch.Size([len(td), 64]) and td["features"].shape[-1] == 16
    assert set(td["clip"][:, 0].tolist()) == {0, 1}
    assert td["features"].mean().abs() < 0.5  # normalised


def test_feature_stats_save_load(tmp_path):
    feats = [torch.randn(50, 5, dtype=torch.float64), torch.zeros(20, 5, dtype=torch.float64)]
    stats = FeatureStats.fit(feats, list("abcde"))
    stats.save(tmp_path / "s.json")
    back = FeatureStats.load(tmp_path / "s.json")
    x = torch.randn(7, 5, dtype=torch.float64)
    assert torch.allclose(back.denormalize(stats.normalize(x)), x)


def test_split_is_by_clip_and_stable():
    names = [f"clip_{i}" for i in range(50)]
    train, val = split_by_clip(names, 0.2, seed=1)
    assert set(train).isdisjoint(val) and sorted(train + val) == sorted(names)
    assert 3 <= len(val) <= 18
    more_train, more_val = split_by_clip(names + ["new_clip"], 0.2, seed=1)
    assert set(val) <= set(more_val) and set(train) <= set(more_train)


def test_wrap_angle():
    a = torch.tensor([0.0, math.pi - 1e-6, -math.pi, 3 * math.pi + 0.1])
    assert torch.allclose(wrap_angle(a), torch.tensor([0.0, math.pi - 1e-6, -math.pi, -math.pi + 0.1]), atol=1e-6)
