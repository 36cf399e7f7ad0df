"""Motion file formats: round trips on tiny synthetic G1 clips, every bad-input error, the CLI, the real samples."""

import json
import pickle
import re

import joblib
import numpy as np
import pytest
import torch

from xmorph.cli import main
from xmorph.motion.clip import MotionClip, MotionError
from xmorph.motion.formats import EXPORTERS, IMPORTERS, detect_format, export_motion, import_motion
from xmorph.spec import load_robot

T, FPS = 12, 30.0
WRISTS = [f"{s}_wrist_{a}_joint" for s in ("left", "right") for a in ("roll", "pitch", "yaw")]


@pytest.fixture(scope="module")
def g1():
    return load_robot("g1")


@pytest.fixture(scope="module")
def clip(g1):
    """A 12-frame G1 clip: joints inside their limits; the root walks forward, turns at 0.5 rad/s and rolls a little."""
    rng = np.random.default_rng(0)
    lo, hi = g1.joint_limits.T
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, size=(T, g1.num_joints))
    t = np.arange(T) / FPS
    root = np.stack([0.8 * t, 0.1 * np.sin(t), 0.78 + 0.01 * np.cos(5 * t)], axis=1)
    yaw, roll = 0.5 * t, 0.05 * np.sin(3 * t)
    quat = np.stack([np.cos(yaw / 2) * np.cos(roll / 2), np.cos(yaw / 2) * np.sin(roll / 2),
                     np.sin(yaw / 2) * np.sin(roll / 2), np.sin(yaw / 2) * np.cos(roll / 2)], axis=1)
    return MotionClip.from_arrays(q, root, quat, robot="g1", joint_names=g1.joint_names, fps=FPS, name="synthetic")


def xyzw(clip):
    q = clip.root_quat.numpy()
    return np.concatenate([q[:, 1:], q[:, :1]], axis=1)


def write_csv(path, clip, joints=None):
    joints = clip.joint_pos.numpy() if joints is None else joints
    np.savetxt(path, np.hstack([clip.root_pos.numpy(), xyzw(clip), joints]), delimiter=",", fmt="%.12f")
    return path


def gmr_dict(clip, **changes):
    data = {"fps": int(clip.fps), "root_pos": clip.root_pos.numpy(), "root_rot": xyzw(clip),
            "dof_pos": clip.joint_pos.numpy(), "local_body_pos": None, "link_body_list": None}
    data.update(changes)
    return data


def write_pickle(path, data):
    with open(path, "wb") as f:
        pickle.dump(data, f)
    return path


def asap_entry(clip, g1):
    keep = [i for i, j in enumerate(g1.joint_names) if j not in WRISTS]
    return {"root_trans_offset": clip.root_pos.numpy(), "root_rot": xyzw(clip),
            "dof": clip.joint_pos.numpy()[:, keep], "fps": int(clip.fps), "pose_aa": np.zeros((T, 27, 3))}


def assert_same(a, b, tol=1e-6):
    assert a.robot == b.robot and a.joint_names == b.joint_names and a.fps == pytest.approx(b.fps)
    assert a.num_frames == b.num_frames
    for key in ("joint_pos", "root_pos", "root_quat"):
        assert torch.allclose(a.data[key].double(), b.data[key].double(), atol=tol, rtol=0), key


def error_of(path, **options):
    with pytest.raises(MotionError) as info:
        import_motion(path, **options)
    message = str(info.value)
    assert str(path) in message, message
    return message


# ---------------------------------------------------------------- round trips
def test_g1_csv_round_trip(tmp_path, clip):
    path = write_csv(tmp_path / "walk.csv", clip)
    fmt, [got] = import_motion(path)
    assert fmt == "g1_csv" and got.name == "walk" and got.fps == 30
    assert any("assumed 30" in f for f in got.meta["flags"])
    assert_same(got, clip)
    assert import_motion(path, fps=60)[1][0].fps == 60


def test_gmr_round_trip(tmp_path, clip):
    fmt, [got] = import_motion(write_pickle(tmp_path / "m.pkl", gmr_dict(clip)))
    assert fmt == "gmr_pkl"
    assert_same(got, clip)
    export_motion(got, tmp_path / "out.pkl", "gmr_pkl")
    with open(tmp_path / "out.pkl", "rb") as f:
        raw = pickle.load(f)
    assert set(raw) == {"fps", "root_pos", "root_rot", "dof_pos", "local_body_pos", "link_body_list"}
    assert raw["fps"] == 30 and raw["local_body_pos"] is None
    np.testing.assert_allclose(raw["root_rot"], xyzw(clip), atol=1e-12)
    assert_same(import_motion(tmp_path / "out.pkl")[1][0], clip)


def test_asap_23dof_fills_wrists(tmp_path, clip, g1):
    other = clip.slice(0, 8)
    path = tmp_path / "two.pkl"
    joblib.dump({"a": asap_entry(clip, g1), "b": asap_entry(other, g1)}, path)
    fmt, clips = import_motion(path)
    assert fmt == "asap_pkl" and [c.name for c in clips] == ["a", "b"] and len(clips[1]) == 8
    got = clips[0]
    assert got.meta["filled_joints"] == WRISTS and any("wrist" in r for r in got.meta["repairs"])
    wrist = g1.joint_index(WRISTS)
    assert torch.all(got.joint_pos[:, wrist] == 0)
    expected = clip.joint_pos.clone()
    expected[:, wrist] = 0
    assert torch.allclose(got.joint_pos, expected, atol=1e-12)
    assert torch.allclose(got.root_quat, clip.root_quat, atol=1e-12)
    assert [c.name for c in import_motion(path, clip="b")[1]] == ["b"]
    assert "'c' is not in the file" in error_of(path, clip="c")


def test_mjlab_export_matches_fk_and_round_trips(tmp_path, clip, g1):
    from xmorph.kinematics.validate import mujoco_positions

    export_motion(clip, tmp_path / "m.npz", "mjlab_npz")
    f = np.load(tmp_path / "m.npz")
    names = list(f["body_names"])
    assert names[0] == "pelvis" and len(names) == g1.robot_model.nbody - 1
    assert f["body_pos_w"].shape == (T, len(names), 3) and f["body_quat_w"].shape == (T, len(names), 4)
    assert f["fps"].shape == (1,) and f["fps"][0] == FPS
    np.testing.assert_allclose(f["body_pos_w"][:, 0], clip.root_pos.numpy(), atol=1e-9)
    np.testing.assert_allclose(f["body_quat_w"][:, 0], clip.root_quat.numpy(), atol=1e-12)
    frames = [0, T - 1]  # MuJoCo's own kinematics, independent of the FK used to write the file
    expected = mujoco_positions(g1, names, clip.joint_pos.numpy()[frames], clip.root_pos.numpy()[frames],
                                clip.root_quat.numpy()[frames])
    np.testing.assert_allclose(f["body_pos_w"][frames], expected, atol=1e-6)
    np.testing.assert_allclose(f["joint_vel"], np.gradient(clip.joint_pos.numpy(), 1 / FPS, axis=0), atol=1e-9)
    assert np.allclose(np.linalg.norm(f["body_quat_w"], axis=-1), 1)
    fmt, [got] = import_motion(tmp_path / "m.npz")
    assert fmt == "mjlab_npz"
    assert_same(got, clip)


def test_mjlab_without_body_names_uses_body_0(tmp_path, clip):
    export_motion(clip, tmp_path / "m.npz", "mjlab_npz")
    f = dict(np.load(tmp_path / "m.npz"))
    for key in ("body_names", "joint_names", "robot"):
        del f[key]
    np.savez(tmp_path / "plain.npz", **{k: v.astype(np.float32) for k, v in f.items()})
    assert_same(import_motion(tmp_path / "plain.npz")[1][0], clip, tol=1e-5)


def test_xmorph_npz_round_trip(tmp_path, clip):
    export_motion(clip, tmp_path / "c.npz", "xmorph_npz")
    fmt, [got] = import_motion(tmp_path / "c.npz")
    assert fmt == "xmorph_npz" and got.name == "synthetic"
    assert_same(got, clip, tol=0)


def test_format_lists_match_the_cli():
    from xmorph.commands.motion import EXPORT_FORMATS, IMPORT_FORMATS

    assert sorted(IMPORTERS) == sorted(IMPORT_FORMATS) and sorted(EXPORTERS) == sorted(EXPORT_FORMATS)


# ---------------------------------------------------------------- bad input
def test_csv_wrong_column_count(tmp_path, clip):
    path = write_csv(tmp_path / "short.csv", clip, clip.joint_pos.numpy()[:, :28])
    message = error_of(path)
    assert "35 columns" in message and "36" in message


def test_csv_23dof_given_as_g1(tmp_path, clip, g1):
    keep = [i for i, j in enumerate(g1.joint_names) if j not in WRISTS]
    message = error_of(write_csv(tmp_path / "d23.csv", clip, clip.joint_pos.numpy()[:, keep]))
    assert "30 columns" in message and "23" in message and "asap_pkl" in message


def test_gmr_23dof_given_as_g1(tmp_path, clip):
    path = write_pickle(tmp_path / "d23.pkl", gmr_dict(clip, dof_pos=clip.joint_pos.numpy()[:, :23]))
    message = error_of(path)
    assert "'dof_pos'" in message and "23 joint columns" in message and "asap_pkl" in message


def test_nan(tmp_path, clip):
    q = clip.joint_pos.numpy().copy()
    q[5, 3] = np.nan
    message = error_of(write_csv(tmp_path / "nan.csv", clip, q))
    assert "joint angles" in message and "NaN" in message and "frame 5" in message
    rot = xyzw(clip).copy()
    rot[2, 0] = np.inf
    message = error_of(write_pickle(tmp_path / "inf.pkl", gmr_dict(clip, root_rot=rot)))
    assert "'root_rot'" in message and "NaN/Inf" in message


def test_non_unit_quaternion_needs_renormalise(tmp_path, clip):
    path = write_pickle(tmp_path / "q.pkl", gmr_dict(clip, root_rot=xyzw(clip) * 1.1))
    message = error_of(path)
    assert "'root_rot'" in message and "--renormalise" in message
    [got] = import_motion(path, renormalise=True)[1]
    assert torch.allclose(got.root_quat, clip.root_quat, atol=1e-9)
    assert any("renormalised" in r for r in got.meta["repairs"])


def test_joint_limits_reported_or_clamped(tmp_path, clip, g1, capsys):
    q = clip.joint_pos.numpy().copy()
    knee = g1.joint_names.index("left_knee_joint")
    q[:3, knee] = g1.joint_limits[knee, 1] + 0.2
    path = write_pickle(tmp_path / "lim.pkl", gmr_dict(clip, dof_pos=q))
    [kept] = import_motion(path)[1]  # default: import as is, `info` lists the violation
    assert kept.joint_pos[0, knee] == pytest.approx(g1.joint_limits[knee, 1] + 0.2)
    assert main(["motion", "info", str(path), "--json"]) == 0
    [v] = json.loads(capsys.readouterr().out)["limit_violations"]
    assert v["joint"] == "left_knee_joint" and v["max_excess_rad"] == pytest.approx(0.2)
    assert v["fraction_of_frames"] == pytest.approx(3 / T)
    [clamped] = import_motion(path, clip_limits=True)[1]
    assert clamped.joint_pos[:, knee].max() == pytest.approx(g1.joint_limits[knee, 1])
    assert any("left_knee_joint" in r and "--clip-limits" in r for r in clamped.meta["repairs"])


def test_fps_missing_or_absurd(tmp_path, clip):
    data = gmr_dict(clip)
    del data["fps"]
    path = write_pickle(tmp_path / "nofps.pkl", data)
    message = error_of(path)
    assert "'fps'" in message and "--fps" in message
    assert import_motion(path, fps=50)[1][0].fps == 50
    message = error_of(write_pickle(tmp_path / "zero.pkl", gmr_dict(clip, fps=0)))
    assert "'fps'" in message and "plausible" in message
    assert "--fps" in error_of(write_csv(tmp_path / "a.csv", clip), fps=1e5)


def test_missing_field_and_frame_mismatch(tmp_path, clip):
    data = gmr_dict(clip)
    del data["root_rot"]
    assert "'root_rot'" in error_of(write_pickle(tmp_path / "norot.pkl", data), fmt="gmr_pkl")
    message = error_of(write_pickle(tmp_path / "frames.pkl", gmr_dict(clip, root_pos=clip.root_pos.numpy()[:-2])))
    assert "root_pos" in message and "frame counts" in message


@pytest.mark.parametrize("kind", ["pkl", "npz", "csv"])
def test_truncated_files(tmp_path, clip, kind):
    full = tmp_path / f"full.{kind}"
    if kind == "pkl":
        write_pickle(full, gmr_dict(clip))
    elif kind == "npz":
        export_motion(clip, full, "mjlab_npz")
    else:
        write_csv(full, clip)
    cut = tmp_path / f"cut.{kind}"
    blob = full.read_bytes()
    cut.write_bytes(blob[: len(blob) // 2] if kind != "csv" else blob[: len(blob) // 2 + 7])
    options = {"fmt": {"pkl": "gmr_pkl", "npz": "mjlab_npz", "csv": "g1_csv"}[kind]}
    message = error_of(cut, **options)
    assert re.search("truncated|corrupt", message)


def test_empty_file(tmp_path):
    for name in ("e.csv", "e.pkl", "e.npz"):
        (tmp_path / name).write_bytes(b"")
        assert "empty" in error_of(tmp_path / name)


def test_mjlab_wrong_joint_order(tmp_path, clip):
    export_motion(clip, tmp_path / "m.npz", "mjlab_npz")
    f = dict(np.load(tmp_path / "m.npz"))
    f["joint_pos"] = f["joint_pos"][:, ::-1].copy()
    np.savez(tmp_path / "swapped.npz", **f)
    message = error_of(tmp_path / "swapped.npz")
    assert "body_pos_w" in message and "joint order" in message


def test_human_motion_is_refused(tmp_path):
    np.savez(tmp_path / "smpl.npz", poses=np.zeros((4, 72)), trans=np.zeros((4, 3)), mocap_framerate=30)
    (tmp_path / "h.bvh").write_text("HIERARCHY\n")
    for name in ("smpl.npz", "h.bvh"):
        with pytest.raises(MotionError, match="human motion"):
            detect_format(tmp_path / name)


# ---------------------------------------------------------------- CLI
def test_cli_import_export_info(tmp_path, clip, g1, capsys):
    csv = write_csv(tmp_path / "walk.csv", clip)
    asap = tmp_path / "pair.pkl"
    joblib.dump({"a": asap_entry(clip, g1), "b": asap_entry(clip, g1)}, asap)
    assert main(["motion", "import", str(csv), str(asap), "--out", str(tmp_path / "out"), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["clips"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["pair__a.npz", "pair__b.npz", "walk.npz"]
    assert rows[0]["frames"] == T and rows[1]["repairs"]
    clip_file = tmp_path / "out" / "walk.npz"
    assert main(["motion", "export", str(clip_file), "--to", "gmr_pkl", "--out", str(tmp_path / "w.pkl")]) == 0
    assert "wrote" in capsys.readouterr().out
    assert main(["motion", "info", str(tmp_path / "w.pkl"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert (s["frames"], s["fps"], s["robot"]) == (T, FPS, "g1")
    assert s["duration_s"] == pytest.approx((T - 1) / FPS)
    speed = np.linalg.norm(np.diff(clip.root_pos.numpy()[:, :2], axis=0), axis=1) * FPS
    assert s["root_speed_xy_mps"]["max"] == pytest.approx(speed.max())
    assert s["root_height_m"]["min"] == pytest.approx(clip.root_pos[:, 2].min().item())
    assert s["yaw_rate_p95_radps"] == pytest.approx(0.5, abs=1e-6) and s["limit_violations"] == []


def test_cli_bad_input_writes_nothing(tmp_path, clip, capsys):
    good = write_csv(tmp_path / "good.csv", clip)
    (tmp_path / "bad.csv").write_text("1,2,3\n")
    assert main(["motion", "import", str(good), str(tmp_path / "bad.csv"), "--out", str(tmp_path / "out")]) == 1
    assert "bad.csv" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------- the real samples (../shared)
def _listed(reference_motions):
    rows = {}
    for line in (reference_motions / "FILES.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) >= 4 and cells[2].isdigit():
            rows[cells[0]] = (int(cells[2]), float(cells[3]))
    return rows


@pytest.mark.parametrize("name, fmt, options", [
    ("lafan1_g1_csv/walk1_subject1.csv", "g1_csv", {}),
    ("g1_moves_csv/B_HandsUp.csv", "g1_csv", {"fps": 60}),
    ("g1_moves_npz/B_HandsUp.npz", "mjlab_npz", {}),
    ("asap_g1_23dof_pkl/0-motions_raw_tairantestbed_smpl_video_walk_level1_filter_amass.pkl", "asap_pkl", {}),
])
def test_reference_samples(reference_motions, g1, name, fmt, options):
    frames, fps = _listed(reference_motions)[name]
    got_fmt, [c] = import_motion(reference_motions / name, **options)
    assert got_fmt == fmt and (c.num_frames, c.fps) == (frames, fps)
    assert c.limit_violations(g1) == {}
    assert 0.6 < c.root_pos[:, 2].median() < 0.95  # a standing G1's pelvis height
    w, x, y, z = c.root_quat.T
    assert (1 - 2 * (x * x + y * y)).median() > 0.8  # pelvis upright: the quaternion order was read right
