"""Procedural motion library (xmorph.motion.synth): errors, clamps, determinism, kinematic quality, any spec."""

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip
from xmorph.motion.synth import available_behaviours, synthesize
from xmorph.motion.synth.quality import measure
from xmorph.spec import load_robot

ROOT = Path(__file__).resolve().parents[1]
GAIT_OF = {"go2": "trot", "g1": "walk", "yuna": "tripod", "b2_z1": "trot"}


def _check_quality(res, spec, velocity=True):
    q = res.clip.joint_pos.numpy()
    assert np.isfinite(q).all()
    m = measure(res, spec)
    assert m["slip_cm_s"] <= 1.0, m
    assert m["penetration_p95_mm"] <= 5.0, m
    assert m["limit_violations"] == 0, m
    assert res.clip.limit_violations(spec) == {}
    if velocity:
        assert m["velocity_err"] <= 0.05, m
    return m


@pytest.mark.parametrize("robot", ["go2", "g1", "yuna", "b2_z1"])
def test_gait_quality(robot):
    spec = load_robot(robot)
    res = synthesize(spec, GAIT_OF[robot], seconds=4.0, params={"turn": 0.4}, seed=0)
    assert res.clip.meta["label"].startswith(GAIT_OF[robot]) and "turn left" in res.clip.meta["label"]
    assert res.clip.meta["commands"] and res.clip.meta["behaviour"] == GAIT_OF[robot]
    _check_quality(res, spec)
    moved = res.clip.root_pos[-1, :2].norm().item()
    assert moved > 0.2


@pytest.mark.parametrize("robot,behaviour", [("go2", "raise_limb"), ("g1", "wave_limb"), ("yuna", "raise_front_limbs"),
                                             ("b2_z1", "walk_reach"), ("g1", "squat"), ("yuna", "sway")])
def test_behaviours(robot, behaviour):
    spec = load_robot(robot)
    res = synthesize(spec, behaviour, seconds=4.0, seed=3)
    _check_quality(res, spec)
    assert res.clip.meta["label"]


def test_foot_limb_lifts_and_others_support():
    spec = load_robot("go2")
    res = synthesize(spec, "raise_limb", seconds=4.0, params={"limb": "FL_paw"})
    assert "three" in res.clip.meta["label"] or "3 legs" in res.clip.meta["label"]
    from xmorph.motion.synth.quality import foot_positions

    z = foot_positions(res.clip, spec)[:, 0, 2]   # FL foot
    assert z.max() > 0.08


def test_unknown_names_list_valid_ones():
    spec = load_robot("go2")
    with pytest.raises(XMorphError, match="trot"):
        synthesize(spec, "trott")
    with pytest.raises(XMorphError, match="speed"):
        synthesize(spec, "trot", params={"sped": 1})
    with pytest.raises(XMorphError, match="walk"):   # a biped cannot trot: the valid behaviours are listed
        synthesize(load_robot("g1"), "trot")
    with pytest.raises(XMorphError, match="FL_paw"):
        synthesize(spec, "raise_limb", params={"limb": "tail"})


def test_clamps_reported_never_nan():
    spec = load_robot("go2")
    res = synthesize(spec, "trot", seconds=3.0, params={"speed": 9.0, "height": 2.0})
    text = " ".join(res.clamps)
    assert "stride limit" in text and "height" in text
    assert res.clip.meta["label"].endswith("(clamped)")
    assert np.isfinite(res.clip.joint_pos.numpy()).all()
    _check_quality(res, spec)
    res = synthesize(spec, "squat", seconds=3.0, params={"depth": 5.0})
    assert any("clamped" in c for c in res.clamps)


def test_deterministic_by_seed():
    spec = load_robot("b2_z1")
    a = synthesize(spec, "reach", seconds=3.0, seed=7).clip
    b = synthesize(spec, "reach", seconds=3.0, seed=7).clip
    c = synthesize(spec, "reach", seconds=3.0, seed=8).clip
    assert torch.equal(a.joint_pos, b.joint_pos) and a.meta == b.meta
    assert not torch.equal(a.joint_pos, c.joint_pos)


def test_tree_kinematics_matches_fk():
    from pytorch_kinematics.transforms import quaternion_to_matrix as quat_to_matrix

    from xmorph.kinematics.fk import ForwardKinematics
    from xmorph.motion.synth.kinematics import TreeKinematics

    spec = load_robot("b2_z1")
    kin = TreeKinematics(spec, spec.points)
    fk = ForwardKinematics(spec, frames=spec.points, dtype=torch.float64)
    g = torch.Generator().manual_seed(0)
    lo, hi = torch.tensor(spec.joint_limits).T
    q = lo + (hi - lo) * torch.rand(8, spec.num_joints, generator=g, dtype=torch.float64)
    rp = torch.randn(8, 3, generator=g, dtype=torch.float64)
    rq = torch.nn.functional.normalize(torch.randn(8, 4, generator=g, dtype=torch.float64), dim=-1)
    pts, jac = kin.forward(q, rp, quat_to_matrix(rq), jacobian=True)
    assert torch.allclose(pts, fk(q, rp, rq).pos, atol=1e-6)
    dq = torch.zeros_like(q)
    dq[:, 2] = 1e-6
    fd = (kin.forward(q + dq, rp, quat_to_matrix(rq)) - pts) / 1e-6
    assert torch.allclose(fd, jac[..., 2], atol=1e-5)


def test_unseen_robot_spec(tmp_path):
    from xmorph.spec.bootstrap import bootstrap_robot_yaml

    out = tmp_path / "robots" / "tiny_quad.yaml"
    out.parent.mkdir(parents=True)
    out.write_text(bootstrap_robot_yaml(str(ROOT / "docs/examples/tiny_quad/tiny_quad.xml"), "tiny_quad", out))
    spec = load_robot(out)
    res = synthesize(spec, "trot", seconds=4.0, params={"yaw_rate": 0.5})
    _check_quality(res, spec)
    assert any("sideways" in c for c in res.clamps)            # 2-DoF legs: no lateral reach → reported clamp
    avail = available_behaviours(spec)
    assert avail["stand"] is None and avail["side_step"] is not None and avail["raise_limb"] is not None


def test_library_build_resumes_and_cli(tmp_path):
    from xmorph.commands import library

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command", required=True)
    library.register(sub)
    library.add_synth_command(sub.add_parser("motion").add_subparsers(dest="mc", required=True))
    out = tmp_path / "lib"
    args = parser.parse_args(["library", "build", "--robot", "yuna", "--minutes", "0.3", "--out", str(out), "--json"])
    assert args.func(args) == 0
    index = json.loads((out / "index.json").read_text())
    assert index["complete"] and sum(c["seconds"] for c in index["clips"]) >= 17
    assert {c["category"] for c in index["clips"]} >= {"gait", "stand"}
    first = out / index["clips"][0]["file"]
    stamp = first.stat().st_mtime_ns
    (out / index["clips"][-1]["file"]).unlink()
    assert args.func(args) == 0                               # resumes: rewrites only the missing clip
    assert first.stat().st_mtime_ns == stamp and (out / index["clips"][-1]["file"]).exists()
    clip = MotionClip.load(first)
    assert clip.meta["label"] == index["clips"][0]["label"]
    args = parser.parse_args(["motion", "synth", "--robot", "go2", "--behaviour", "trot", "--param", "speed=0.5",
                              "--seconds", "2", "--out", str(tmp_path / "c.npz"), "--json"])
    assert args.func(args) == 0
    assert MotionClip.load(tmp_path / "c.npz").meta["params"]["speed"] == 0.5
    args = parser.parse_args(["motion", "synth", "--robot", "go2", "--list", "--json"])
    assert args.func(args) == 0


def test_default_library_cached(tmp_path, monkeypatch):
    from xmorph.motion.synth import library

    monkeypatch.setenv("XMORPH_CACHE", str(tmp_path))
    path = library.default_library("go2", minutes=0.1)
    assert path.parent == tmp_path / "library" and path.name.startswith("go2-")
    stamp = (path / "index.json").stat().st_mtime_ns
    assert library.default_library("go2", minutes=0.1) == path
    assert (path / "index.json").stat().st_mtime_ns == stamp
